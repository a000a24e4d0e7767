// The production module (what init() loads) exports the solver and the robust estimator and
// nothing else; the evaluation module the generators, scorers and the PnP scenario. The lists
// are wasm/build.mjs's MODULES, the one place that names them.
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { describe, expect, it } from 'vitest';
import { root } from './helpers.js';

const { MODULES, RUNTIME_EXPORTS } = (await import(pathToFileURL(path.join(root, 'wasm', 'build.mjs')).href)) as {
  MODULES: Record<string, { files: [string, string, boolean][]; exports: string[] }>;
  RUNTIME_EXPORTS: string[];
};

const exportsOf = (file: string) =>
  WebAssembly.Module.exports(new WebAssembly.Module(readFileSync(path.join(root, 'dist', file))))
    .map((e) => e.name)
    .sort();

describe('wasm modules', () => {
  for (const [name, m] of Object.entries(MODULES)) {
    for (const [, file] of m.files) {
      it(`${file} (${name}) exports exactly its list`, () => {
        expect(exportsOf(file)).toEqual([...m.exports, ...RUNTIME_EXPORTS].sort());
      });
    }
  }

  it('the production module has no evaluation code, and the evaluation module no solver', () => {
    const production = MODULES.production.exports;
    for (const e of production) expect(e).not.toMatch(/generator|accuracy|fourth|pnp|sample/);
    for (const e of MODULES.eval.exports) expect(e).not.toMatch(/p3p|estimate|refine|solve/);
  });

  // The budget is the module's last measured size plus about 1 KB (docs/benchmarks.md, "wasm
  // modules: measurements"): the solver, the robust estimator, the square-marker solver, the
  // marker tracker and the camera calibration. The size is deterministic for a compiler, so this catches code pulled back in
  // (e.g. an export that drags in the dataset generator: +50 KB, the scalar solver: +11 KB, libc's
  // strtod through a getenv/atof: +15 KB) or a size-optimised file compiled at -O3 (the tracker's
  // Kalman filter at -O3 instead of -O2: +8.7 KB).
  it('the SIMD production module is at most 109,000 bytes', () => {
    expect(readFileSync(path.join(root, 'dist', 'lambdatwist-simd.wasm')).length).toBeLessThanOrEqual(109_000);
  });

  // loader.ts instantiates every module with these imports alone; any other (WASI's environment
  // through a getenv, its clock, its files) would make init() fail with a LinkError.
  it('every module imports only what loader.ts provides', () => {
    for (const m of Object.values(MODULES)) {
      for (const [, file] of m.files) {
        const imports = WebAssembly.Module.imports(new WebAssembly.Module(readFileSync(path.join(root, 'dist', file))));
        expect(imports.map((i) => `${i.module}.${i.name}`).sort(), file).toEqual([
          'env.emscripten_notify_memory_growth',
          'wasi_snapshot_preview1.proc_exit',
        ]);
      }
    }
  });
});

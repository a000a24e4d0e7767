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

  // The target: 60 % of 107,891 (the module before the evaluation code left it) = 64,734
  // bytes. Measured 64,149 bytes (28,136 gzipped) with emscripten 3.1.6, the square-marker solver
  // and its exports included, since p3p() runs on the batch solver's lanes there (77,170 before:
  // a scalar copy of the solver beside the batch's; docs/design.md, "Module size"). The size is
  // deterministic for a compiler, so this catches code pulled back in (e.g. an export that drags
  // in the dataset generator: +50 KB, the scalar solver: +11 KB) or a size-optimised file compiled
  // at -O3 again (+3 KB).
  it('the SIMD production module is at most 64,734 bytes', () => {
    expect(readFileSync(path.join(root, 'dist', 'lambdatwist-simd.wasm')).length).toBeLessThanOrEqual(64_734);
  });
});

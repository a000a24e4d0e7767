// Package hygiene: no runtime dependencies (three only an optional peer), the lockfile committed
// and holding dev packages only, npm audit of the production tree clean, and npm pack shipping
// only what users need: the built JS, its types, the two wasm modules, the bench's Python peer
// script, README, LICENSE (not docs/: the README links it in the repository); every relative
// import and entry point of the package inside it.
import { execFileSync, spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { root } from '../node/helpers.js';

const pkg = JSON.parse(readFileSync(path.join(root, 'package.json'), 'utf8'));
const lock = JSON.parse(readFileSync(path.join(root, 'package-lock.json'), 'utf8'));

describe('package hygiene', () => {
  it('has no runtime dependencies; three is an optional peer', () => {
    expect(pkg.dependencies ?? {}).toEqual({});
    expect(pkg.optionalDependencies ?? {}).toEqual({});
    expect(pkg.bundleDependencies ?? pkg.bundledDependencies ?? []).toEqual([]);
    expect(Object.keys(pkg.peerDependencies)).toEqual(['three']);
    expect(pkg.peerDependenciesMeta.three.optional).toBe(true);
  });

  it('commits a lockfile in step with package.json, with dev packages only', () => {
    const tracked = execFileSync('git', ['ls-files', '--', 'package-lock.json'], {
      cwd: root,
      encoding: 'utf8',
    }).trim();
    expect(tracked).toBe('package-lock.json');
    expect(lock.lockfileVersion).toBeGreaterThanOrEqual(2);
    expect(lock.packages[''].devDependencies).toEqual(pkg.devDependencies);
    expect(lock.packages[''].dependencies ?? {}).toEqual({});
    const runtime = Object.entries(lock.packages as Record<string, { dev?: boolean; devOptional?: boolean }>)
      .filter(([name, p]) => name !== '' && !p.dev && !p.devOptional)
      .map(([name]) => name);
    expect(runtime).toEqual([]);
  });

  it('npm audit --omit=dev finds no vulnerability (needs the npm registry)', () => {
    const r = spawnSync('npm', ['audit', '--omit=dev', '--json'], { cwd: root, encoding: 'utf8', timeout: 120_000 });
    const report = JSON.parse(r.stdout || '{}');
    if (!report.metadata)
      throw new Error(`npm audit gave no report (registry unreachable?):\n${r.stdout}\n${r.stderr}`);
    expect(report.metadata.vulnerabilities.total).toBe(0);
    expect(r.status).toBe(0);
  });

  it('npm pack ships only what users need, and everything the package refers to', () => {
    const out = execFileSync('npm', ['pack', '--dry-run', '--json', '--ignore-scripts'], {
      cwd: root,
      encoding: 'utf8',
    });
    const files: string[] = JSON.parse(out)[0].files.map((f: { path: string }) => f.path);
    const allowed = [
      /^dist\/((eval|cli|cli\/harness)\/)?[\w-]+\.(js|d\.ts)$/,
      /^dist\/lambdatwist-(simd|baseline|eval)\.wasm$/,
      /^(README\.md|LICENSE|package\.json)$/,
      /^bench\/(pnp_|calib_)?peers\.py$/,
    ]; // the bench CLI's Python peer rows
    expect(files.filter((f) => !allowed.some((re) => re.test(f)))).toEqual([]);
    // Entry points: main, types, every export condition, the CLI.
    const entries = [
      pkg.main,
      pkg.types,
      ...Object.values(pkg.exports as Record<string, string | Record<string, string>>).flatMap((e) =>
        typeof e === 'string' ? [e] : Object.values(e),
      ),
      ...Object.values(pkg.bin as Record<string, string>),
    ];
    for (const e of entries) expect(files, e).toContain(path.normalize(e));
    // Each shipped module's relative imports (static, and the two wasm URLs) are shipped too.
    let imports = 0;
    for (const f of files.filter((p) => /\.(js|d\.ts)$/.test(p))) {
      const text = readFileSync(path.join(root, f), 'utf8');
      for (const m of text.matchAll(/(?:from\s+|import\(\s*|new URL\(\s*)'(\.\.?\/[^']+)'/g)) {
        expect(files, `${f} imports ${m[1]}`).toContain(path.join(path.dirname(f), m[1]));
        ++imports;
      }
    }
    expect(imports).toBeGreaterThan(20); // the scan found the imports (index.js alone has 5)
    // Every shipped JS module has its types.
    for (const f of files.filter((p) => p.endsWith('.js'))) expect(files).toContain(f.replace(/\.js$/, '.d.ts'));
  });
});

// npm run bench: build what changed, then `lambdatwist bench` with its defaults (2*10^5 generic and
// 2*10^4 of each stress dataset; the slow peers on the first 5*10^3 / 2.5*10^3; then the PnP bench,
// 100 trials per case, the slow rows 5; then the square-marker bench, 2500 trials per sigma; then
// the marker-tracking bench, 100 sequences per sigma; then the calibration bench, 50 problems per
// case;
// `npm run bench -- --full` for the counts of docs/benchmarks.md), writing
// build/bench/report.html too, and the time of it all.
import { spawn, spawnSync } from 'node:child_process';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { buildWasm } from '../wasm/build.mjs';
import { buildNativeAsync, root } from './build-native.mjs';
import { buildJs } from './build.mjs';
import { ensureDeps, ensureNpmDeps } from './deps.mjs';

const args = process.argv.slice(2);
const s = (ms) => (ms / 1000).toFixed(1);
const started = performance.now();

// The Python peers' environment (made once: a venv and pip install, ~20 s) in a process of its
// own, beside the C++ builds; the bench later finds it ready, or waits on its lock. Not when the
// rows are chosen (--solvers): they may have no Python row.
function preparePeerVenv() {
  if (args.includes('--solvers')) return Promise.resolve();
  const python = pathToFileURL(path.join(root, 'dist', 'cli', 'harness', 'python.js')).href;
  const code = `const r = (await import(${JSON.stringify(python)})).peerPython(); if ('error' in r) console.error(r.error);`;
  return new Promise((resolve) => {
    const child = spawn(process.execPath, ['--input-type=module', '-e', code], {
      cwd: root,
      stdio: ['ignore', 'ignore', 'inherit'],
    });
    child.on('error', () => resolve());
    child.on('close', () => resolve());
  });
}

try {
  ensureDeps({ browser: false, npm: false });
  // What the steps need: the native tools (the native rows) only the compiler; the TypeScript
  // build node_modules; the wasm modules em++. On a fresh clone they overlap: the native build
  // runs from the start, the wasm build and the venv once the CLI is compiled. The native build
  // is the tools only (the GoogleTest program is npm test's: a minute of compiling).
  const native = buildNativeAsync({ target: 'lambdatwist-bench-tools' });
  native.catch(() => {}); // (awaited below; a failure is reported there)
  ensureNpmDeps();
  buildJs();
  const venv = preparePeerVenv();
  await buildWasm();
  console.log(`native tools built (${(await native).toFixed(1)} s)`);
  await venv;
} catch (e) {
  console.error(e.message);
  process.exit(1);
}
const out = args.includes('--out') ? [] : ['--out', path.join(root, 'build', 'bench')];
const built = performance.now();
const r = spawnSync(process.execPath, [path.join(root, 'dist', 'cli', 'cli.js'), 'bench', ...out, ...args], {
  stdio: 'inherit',
});
console.error(
  `npm run bench: ${s(performance.now() - started)} s in all (dependencies and build ${s(built - started)} s)`,
);
process.exit(r.status ?? 1);

// npm run bench: build what changed, then `lambdatwist bench` with its defaults (2*10^5 generic and
// 2*10^4 of each stress dataset; the slow peers on the first 10^4 / 5*10^3; then the PnP bench,
// 100 trials per case, the slow rows 5; then the square-marker bench, 5000 trials per sigma;
// `npm run bench -- --full` for the counts of docs/benchmarks.md), writing
// build/bench/report.html too, and the time of it all.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { buildNative, root } from './build-native.mjs';
import { build } from './build.mjs';
import { ensureDeps } from './deps.mjs';

const started = performance.now();
try {
  ensureDeps({ browser: false });
  // The native rows' tools only (the GoogleTest program is npm test's: a minute of compiling).
  buildNative({ target: 'lambdatwist-bench-tools' });
  await build();
} catch (e) {
  console.error(e.message);
  process.exit(1);
}
const args = process.argv.slice(2);
const out = args.includes('--out') ? [] : ['--out', path.join(root, 'build', 'bench')];
const built = performance.now();
const r = spawnSync(process.execPath, [path.join(root, 'dist', 'cli', 'cli.js'), 'bench', ...out, ...args], { stdio: 'inherit' });
const s = (ms) => (ms / 1000).toFixed(1);
console.error(`npm run bench: ${s(performance.now() - started)} s in all (dependencies and build ${s(built - started)} s)`);
process.exit(r.status ?? 1);

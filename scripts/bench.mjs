// npm run bench: the native accuracy (paper Table 1) on every dataset and the native timing
// (Tables 1-2) on generic. The JS bench against peers replaces this in a later issue.
import { spawnSync } from 'node:child_process';
import { buildNative, nativeTool, root } from './build-native.mjs';
import { build } from './build.mjs';
import { benchWasm, printWasmBench } from './bench-wasm.mjs';
import { ensureDeps } from './deps.mjs';

const datasets = [
  ['generic', 1_000_000],
  ['narrow', 100_000],
  ['near-degenerate', 100_000],
  ['wide-depth', 100_000],
];

function tool(args) {
  const r = spawnSync(nativeTool, args, { cwd: root, encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`lambdatwist-native ${args.join(' ')}: ${r.stderr}`);
  return JSON.parse(r.stdout);
}

try {
  ensureDeps({ browser: false });
  buildNative();
  build();
  const pad = (s, n) => String(s).padStart(n);
  console.log('\nlambdatwist native, Table 1 metrics (error = |t - t_gen|_1 + |R - R_gen|_1, success <= 1e-6)\n');
  console.log(`${'dataset'.padEnd(16)}${pad('samples', 10)}${pad('failures', 10)}${pad('mean sol', 10)}${pad('duplicates', 12)}${pad('invalid', 9)}${pad('err p50', 11)}${pad('err p99.9', 11)}`);
  for (const [name, n] of datasets) {
    const r = tool(['accuracy', '--dataset', name, '--samples', String(n), '--seed', '1', '--json']);
    const e = (v) => (v === null ? 'inf' : v.toExponential(1));
    console.log(`${name.padEnd(16)}${pad(r.samples, 10)}${pad(r.failures, 10)}${pad(r.mean_solutions.toFixed(3), 10)}${pad(r.duplicates, 12)}${pad(r.invalid, 9)}${pad(e(r.error_percentiles.p50), 11)}${pad(e(r.error_percentiles['p99.9']), 11)}`);
  }
  const b = tool(['bench', '--dataset', 'generic', '--samples', '1000000', '--seed', '1', '--repeat', '5', '--json']);
  console.log(`\ntiming, generic, ${b.samples} samples x ${b.repeat} passes (one timer per pass):`);
  console.log(`  mean ${b.mean_ns.toFixed(1)} ns/solve   median ${b.median_ns.toFixed(1)}   min ${b.min_ns.toFixed(1)}   max ${b.max_ns.toFixed(1)}`);
  printWasmBench(await benchWasm({ samples: 1_000_000, repeat: 3 }));
} catch (e) {
  console.error(e.message);
  process.exit(1);
}

// npm run bench: build everything, then `lambdatwist bench` with its defaults (10^6 generic and
// 10^5 of each stress dataset; the slow peers on the first 10^5 / 10^4; then the PnP bench,
// 500 trials per case), writing build/bench/report.html too.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { buildNative, root } from './build-native.mjs';
import { build } from './build.mjs';
import { ensureDeps } from './deps.mjs';

try {
  ensureDeps({ browser: false });
  buildNative();
  await build();
} catch (e) {
  console.error(e.message);
  process.exit(1);
}
const args = process.argv.slice(2);
const out = args.includes('--out') ? [] : ['--out', path.join(root, 'build', 'bench')];
const r = spawnSync(process.execPath, [path.join(root, 'dist', 'cli', 'cli.js'), 'bench', ...out, ...args], { stdio: 'inherit' });
process.exit(r.status ?? 1);

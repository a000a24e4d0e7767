// npm run demo: build the package, then serve the demo with Vite and print its URL.
// npm run build:demo: a static site in build/demo/ that works from any static server.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { build } from './build.mjs';
import { ensureDeps } from './deps.mjs';
import { root } from './build-native.mjs';

try {
  ensureDeps({ browser: false });
  await build();
} catch (e) {
  console.error(e.message);
  process.exit(1);
}
const vite = path.join(root, 'node_modules', 'vite', 'bin', 'vite.js');
const config = path.join(root, 'demo', 'vite.config.ts');
const args = process.argv.includes('--build')
  ? ['build', '--config', config]
  : ['--config', config, '--host', '127.0.0.1'];
const r = spawnSync(process.execPath, [vite, ...args], { cwd: path.join(root, 'demo'), stdio: 'inherit' });
if (process.argv.includes('--build') && r.status === 0)
  console.log(`static site: ${path.join(root, 'build', 'demo')}/index.html`);
process.exit(r.status ?? 1);

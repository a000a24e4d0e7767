// npm run build: the wasm modules from the C++ core, then the TypeScript API into dist/.
import { spawnSync } from 'node:child_process';
import { chmodSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { buildWasm } from '../wasm/build.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

export function buildJs() {
  const tsc = path.join(root, 'node_modules', 'typescript', 'bin', 'tsc');
  const r = spawnSync(process.execPath, [tsc, '-p', root], { cwd: root, stdio: 'inherit' });
  if (r.status !== 0) throw new Error('tsc failed');
  chmodSync(path.join(root, 'dist', 'cli', 'cli.js'), 0o755);
}

// force: every wasm object and module rebuilt (npm test), else only what changed (bench, demo).
export async function build({ force = false } = {}) {
  await buildWasm({ force });
  buildJs();
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  build().catch((e) => {
    console.error(e.message);
    process.exit(1);
  });
}

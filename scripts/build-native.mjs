// Configure and build the C++ core, its native tool and its tests (Release, portable flags).
import { spawnSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
export const nativeBuildDir = path.join(root, 'build', 'native');
export const nativeTool = path.join(nativeBuildDir, 'cpp', 'lambdatwist-native');

export function run(cmd, args, options = {}) {
  const result = spawnSync(cmd, args, { stdio: 'inherit', cwd: root, ...options });
  if (result.error) throw new Error(`${cmd}: ${result.error.message} (is it installed? see README)`);
  if (result.status !== 0) throw new Error(`${cmd} ${args.join(' ')} exited with ${result.status}`);
  return result;
}

function has(cmd) {
  return spawnSync('sh', ['-c', `command -v ${cmd}`], { stdio: 'ignore' }).status === 0;
}

/** Configures build/native if new and builds it: everything, or only `target` (a CMake target). */
export function buildNative({ target } = {}) {
  if (!has('cmake')) throw new Error('cmake not found: apt-get install -y cmake g++ libeigen3-dev libgtest-dev (see README)');
  const generator = has('ninja') ? ['-G', 'Ninja'] : [];
  if (!existsSync(path.join(nativeBuildDir, 'CMakeCache.txt'))) {
    run('cmake', ['-S', root, '-B', nativeBuildDir, ...generator, '-DCMAKE_BUILD_TYPE=Release']);
  }
  run('cmake', ['--build', nativeBuildDir, '--parallel', ...(target ? ['--target', target] : [])]);
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  try {
    buildNative();
  } catch (e) {
    console.error(e.message);
    process.exit(1);
  }
}

// Configure and build the C++ core, its native tool and its tests (Release, portable flags).
import { spawn, spawnSync } from 'node:child_process';
import { closeSync, existsSync, mkdirSync, openSync, readFileSync } from 'node:fs';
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

// The cmake commands that configure build/native if new and build it (all, or `target`).
function nativeCommands(target) {
  if (!has('cmake'))
    throw new Error('cmake not found: apt-get install -y cmake g++ libeigen3-dev libgtest-dev (see README)');
  const generator = has('ninja') ? ['-G', 'Ninja'] : [];
  const configure = existsSync(path.join(nativeBuildDir, 'CMakeCache.txt'))
    ? []
    : [['-S', root, '-B', nativeBuildDir, ...generator, '-DCMAKE_BUILD_TYPE=Release']];
  return [...configure, ['--build', nativeBuildDir, '--parallel', ...(target ? ['--target', target] : [])]];
}

/** Configures build/native if new and builds it: everything, or only `target` (a CMake target). */
export function buildNative({ target } = {}) {
  for (const args of nativeCommands(target)) run('cmake', args);
}

/**
 * buildNative in the background (npm run bench runs it beside the other build steps): its output
 * goes to build/native-build.log (a file, not a pipe: the other steps block this process's event
 * loop, and a full pipe would stall the build), shown only if it fails; resolves to the seconds
 * it took.
 */
export function buildNativeAsync({ target } = {}) {
  const commands = nativeCommands(target);
  const started = performance.now();
  mkdirSync(path.join(root, 'build'), { recursive: true });
  const logFile = path.join(root, 'build', 'native-build.log');
  const log = openSync(logFile, 'w');
  const tail = () => readFileSync(logFile, 'utf8').split('\n').slice(-60).join('\n');
  return commands
    .reduce(
      (previous, args) =>
        previous.then(
          () =>
            new Promise((resolve, reject) => {
              // In a process group of its own, so that stopping it stops ninja and the compilers too: when
              // this process exits first (another build step failed) or is interrupted.
              const child = spawn('cmake', args, { cwd: root, stdio: ['ignore', log, log], detached: true });
              const stop = () => {
                try {
                  process.kill(-child.pid, 'SIGTERM');
                } catch {} // (already gone)
              };
              const interrupted = (signal) => {
                stop();
                process.exit(signal === 'SIGINT' ? 130 : 143);
              };
              process.on('exit', stop);
              process.on('SIGINT', interrupted);
              process.on('SIGTERM', interrupted);
              child.on('error', (e) => reject(new Error(`cmake: ${e.message} (is it installed? see README)`)));
              child.on('close', (code) => {
                process.off('exit', stop);
                process.off('SIGINT', interrupted);
                process.off('SIGTERM', interrupted);
                if (code === 0) resolve();
                else reject(new Error(`${tail()}\ncmake ${args.join(' ')} exited with ${code} (log: ${logFile})`));
              });
            }),
        ),
      Promise.resolve(),
    )
    .then(
      () => {
        closeSync(log);
        return (performance.now() - started) / 1000;
      },
      (e) => {
        closeSync(log);
        throw e;
      },
    );
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  try {
    buildNative();
  } catch (e) {
    console.error(e.message);
    process.exit(1);
  }
}

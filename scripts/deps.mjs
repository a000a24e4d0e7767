// What `npm test` and `npm run build` need on a machine, installed when missing (apt as root,
// npm packages from the lockfile) or named exactly when it cannot be installed here.
import { existsSync, readFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

function has(cmd) {
  return spawnSync('sh', ['-c', `command -v ${cmd}`], { stdio: 'ignore' }).status === 0;
}

// [check, Debian package]
const APT = [
  [() => has('cmake'), 'cmake'],
  [() => has('ninja'), 'ninja-build'],
  [() => has('g++'), 'g++'],
  [() => existsSync('/usr/include/eigen3/Eigen/Core'), 'libeigen3-dev'],
  [() => existsSync('/usr/include/gtest/gtest.h'), 'libgtest-dev'],
  [() => has('em++'), 'emscripten'],
  [() => existsSync('/usr/share/nodejs/acorn'), 'node-acorn'],
  [() => has('python3'), 'python3'],
  [() => spawnSync('python3', ['-m', 'venv', '--help'], { stdio: 'ignore' }).status === 0, 'python3-venv'],
  [() => existsSync('/usr/bin/chromium'), 'chromium'],
  [() => has('clang++-14') && existsSync('/usr/lib/llvm-14/lib/clang'), 'clang-14'],
  [() => has('clang-format-14'), 'clang-format-14'],
];

export function ensureDeps({ browser = true, npm = true } = {}) {
  const missing = APT.filter(([ok, pkg]) => !(pkg === 'chromium' && !browser) && !ok()).map(([, pkg]) => pkg);
  if (missing.length > 0) {
    const isRoot = typeof process.getuid === 'function' && process.getuid() === 0;
    const command = `apt-get install -y ${missing.join(' ')}`;
    if (!isRoot || !has('apt-get')) {
      throw new Error(`missing system packages; install them with:\n  sudo apt-get update && sudo ${command}`);
    }
    console.log(`installing: ${missing.join(' ')}`);
    const env = { ...process.env, DEBIAN_FRONTEND: 'noninteractive' };
    for (const args of [
      ['update', '-qq'],
      ['install', '-y', '-qq', ...missing],
    ]) {
      const r = spawnSync('apt-get', args, { stdio: ['ignore', 'ignore', 'inherit'], env });
      if (r.status !== 0) throw new Error(`apt-get ${args.join(' ')} failed; run: ${command}`);
    }
  }
  if (npm) ensureNpmDeps();
}

// The npm dev dependencies from the lockfile, when node_modules lacks any of them.
export function ensureNpmDeps() {
  const { devDependencies } = JSON.parse(readFileSync(path.join(root, 'package.json'), 'utf8'));
  const missing = Object.keys(devDependencies).filter(
    (name) => !existsSync(path.join(root, 'node_modules', name, 'package.json')),
  );
  if (missing.length) {
    console.log(`installing npm dev dependencies (npm ci; missing: ${missing.join(', ')})`);
    const r = spawnSync('npm', ['ci', '--no-audit', '--no-fund'], { cwd: root, stdio: 'inherit' });
    if (r.status !== 0) throw new Error('npm ci failed');
  }
}

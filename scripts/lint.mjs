// npm run lint: the C++ sources against .clang-format (clang-format 14) and the TypeScript and
// JavaScript against biome.json (Biome: format and lint rules). Exits non-zero on any finding.
// Also that wasm/abi.hpp and js/src/abi.ts are what their table, wasm/abi.json, gives
// (scripts/gen-abi.mjs). npm run format (--fix): rewrites the files in place instead.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const fix = process.argv.includes('--fix');
const CLANG_FORMAT = 'clang-format-14';

/** The tracked C++ sources (git ls-files), so that build trees and peers' files are never touched. */
export function cppSources() {
  const r = spawnSync('git', ['ls-files', '*.cpp', '*.hpp', '*.h'], { cwd: root, encoding: 'utf8' });
  if (r.status !== 0) throw new Error(`git ls-files failed: ${r.stderr}`);
  return r.stdout.split('\n').filter((f) => f && !f.startsWith('tests/fuzz/corpus/'));
}

function run(cmd, args) {
  const r = spawnSync(cmd, args, { cwd: root, stdio: 'inherit' });
  if (r.error) throw new Error(`${cmd}: ${r.error.message}`);
  return r.status === 0;
}

export function lint({ fix: rewrite = false } = {}) {
  const files = cppSources();
  const cppArgs = rewrite ? ['-i', ...files] : ['--dry-run', '--Werror', ...files];
  const cppOk = run(CLANG_FORMAT, cppArgs);
  const biome = path.join(root, 'node_modules', '@biomejs', 'biome', 'bin', 'biome');
  const biomeOk = run(process.execPath, [biome, rewrite ? 'check' : 'ci', ...(rewrite ? ['--write'] : []), '.']);
  const abiOk = run(process.execPath, [path.join(root, 'scripts', 'gen-abi.mjs'), ...(rewrite ? [] : ['--check'])]);
  console.log(
    `lint: C++ (${files.length} files, ${CLANG_FORMAT}) ${cppOk ? 'clean' : 'FINDINGS'}, ` +
      `TS/JS (biome) ${biomeOk ? 'clean' : 'FINDINGS'}, ABI files ${abiOk ? 'current' : 'STALE'}`,
  );
  return cppOk && biomeOk && abiOk;
}

if (process.argv[1] === fileURLToPath(import.meta.url)) process.exit(lint({ fix }) ? 0 : 1);

// npm test: build everything from source, run every suite, end with "N passed, N failed".
import { spawnSync } from 'node:child_process';
import { buildNative, nativeBuildDir, root } from './build-native.mjs';

let passed = 0;
let failed = 0;

function nativeSuite() {
  buildNative();
  const result = spawnSync('ctest', ['--test-dir', nativeBuildDir, '--output-on-failure', '-j2'], {
    cwd: root,
    encoding: 'utf8',
  });
  process.stdout.write(result.stdout ?? '');
  process.stderr.write(result.stderr ?? '');
  const m = /(\d+)% tests passed, (\d+) tests? failed out of (\d+)/.exec(result.stdout ?? '');
  if (!m) throw new Error('ctest printed no summary');
  const total = Number(m[3]);
  const bad = Number(m[2]);
  if (total === 0) throw new Error('ctest ran no test');
  passed += total - bad;
  failed += bad;
}

try {
  nativeSuite();
} catch (e) {
  console.error(`native suite could not run: ${e.message}`);
  failed += 1;
}

console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 ? 0 : 1);

// npm test: install what is missing, build everything from source (C++ core, native tool, wasm
// modules, TypeScript), run every suite (lint, ctest, ctest under ASan + UBSan, the fuzz
// harnesses on fixed inputs, vitest incl. the packaging, bundler and browser tests, the type
// test), and end with "N passed, N failed".
// npm run test:fast (--fast): the edit loop. Lint, the native build and ctest (without the
// CMake-package consumers, which build their own copies), the wasm and TypeScript build (only
// what changed), and the Node suites of tests/node; no sanitizers, fuzzing, browser or packing.
import { spawnSync } from 'node:child_process';
import { existsSync, readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { buildNative, nativeBuildDir, root } from './build-native.mjs';
import { build } from './build.mjs';
import { ensureDeps } from './deps.mjs';
import { lint } from './lint.mjs';
import { runVitest } from './vitest-count.mjs';

const fast = process.argv.includes('--fast');

let passed = 0;
let failed = 0;

// Each suite's wall time is printed after it, so that a slow CI run shows where its time went.
const started = performance.now();
async function suite(name, fn) {
  console.log(`\n=== ${name}`);
  const t0 = performance.now();
  try {
    await fn();
  } catch (e) {
    console.error(`${name} could not run: ${e.message}`);
    failed += 1;
  }
  console.log(`(${name}: ${((performance.now() - t0) / 1000).toFixed(1)} s)`);
}

await suite('dependencies', () => ensureDeps({ browser: !fast }));

// One count: the C++ (clang-format) and TypeScript/JavaScript (Biome) style and lint rules.
await suite('lint (clang-format, Biome)', () => {
  if (lint()) passed += 1;
  else failed += 1;
});

// Runs ctest in `dir` and adds its counts.
function ctest(dir, args = [], env = process.env, quiet = false) {
  const r = spawnSync('ctest', ['--test-dir', dir, '--output-on-failure', '-j2', ...args], {
    cwd: root,
    encoding: 'utf8',
    env,
  });
  const out = r.stdout ?? '';
  const summary = out.split('\n').filter((l) => /tests passed|Failed|\*\*\*/.test(l));
  process.stdout.write(quiet ? `${summary.join('\n')}\n` : out);
  process.stderr.write(r.stderr ?? '');
  const m = /(\d+)% tests passed, (\d+) tests? failed out of (\d+)/.exec(out);
  if (!m || Number(m[3]) === 0) throw new Error('ctest ran no test');
  passed += Number(m[3]) - Number(m[2]);
  failed += Number(m[2]);
}

await suite('native (ctest)', () => {
  buildNative();
  ctest(nativeBuildDir, fast ? ['-E', 'cmake_package_consumers'] : []);
});

if (fast) {
  await suite('build (wasm + TypeScript, what changed)', () => build());
  // LAMBDATWIST_TEST_FAST: the few sweeps that scale with a sample count run a smaller one in
  // the edit loop (each names it); npm test runs them whole.
  await suite('vitest (tests/node)', () => {
    const c = runVitest({
      out: path.join(root, 'build', 'vitest-fast.json'),
      args: ['tests/node'],
      env: { LAMBDATWIST_TEST_FAST: '1' },
    });
    for (const p of c.problems) console.error(p);
    passed += c.passed;
    failed += c.failed;
  });
  finish();
}

// CMakePresets.json's "sanitize" tree (clang 14, ASan + UBSan, build/asan): the GoogleTest suite
// and the native tool here, and the libFuzzer harnesses from the same objects in the next suite.
await suite('native under ASan + UBSan (ctest)', () => {
  const dir = path.join(root, 'build', 'asan');
  // A tree from before the preset (gcc, no harnesses) cannot be reconfigured with clang in place.
  const cache = path.join(dir, 'CMakeCache.txt');
  if (existsSync(cache) && !readFileSync(cache, 'utf8').includes('LAMBDATWIST_BUILD_FUZZERS:BOOL=ON'))
    rmSync(dir, { recursive: true });
  for (const args of [
    ['--preset', 'sanitize', '-S', root, '-B', dir],
    ['--build', dir, '--parallel'],
  ]) {
    const r = spawnSync('cmake', args, { cwd: root, stdio: ['ignore', 'ignore', 'inherit'] });
    if (r.status !== 0) throw new Error(`cmake ${args.join(' ')} failed`);
  }
  // The package-consumer test builds its own unsanitised copies: it runs in the plain suite. So do
  // three statistical sweeps (400 calibrations; 6 x 10^5 solves; option comparisons over 2 x 10^4
  // samples each), whose code the other tests and the fuzzers run under the sanitizers: they were
  // a quarter of this suite's test time.
  const plainOnly = [
    'cmake_package_consumers',
    'Calibration.TheFocalDeviationIsHonest',
    'P3P.NeverNoSolutionOnExactInputOfAnyDataset',
    'P3POptionsEach.RefineIterationsZeroLosesAccuracyAndMoreThanNeededChangeNothing',
  ];
  ctest(
    dir,
    ['-E', `^(${plainOnly.join('|')})$`],
    { ...process.env, ASAN_OPTIONS: 'detect_leaks=1', UBSAN_OPTIONS: 'print_stacktrace=1' },
    true,
  );
});

// One count per harness (tests/fuzz/fuzz_<name>.cpp: p3p, batch (lt_p3p_batch), dataset (file
// reader), robust (estimator), tracker (lt_marker_tracker_*)), as run.sh --list names them.
await suite('fuzz (libFuzzer + ASan + UBSan, a fixed number of inputs per harness, fixed seed)', () => {
  const list = spawnSync('bash', [path.join(root, 'tests', 'fuzz', 'run.sh'), '--list'], { encoding: 'utf8' });
  const harnesses = (list.stdout ?? '').trim().split(/\s+/).filter(Boolean);
  if (list.status !== 0 || harnesses.length === 0) {
    failed += 1;
    console.error(`run.sh --list named no harness: ${list.stderr}`);
    return;
  }
  const r = spawnSync('bash', [path.join(root, 'tests', 'fuzz', 'run.sh'), '--runs', ...harnesses], {
    cwd: root,
    encoding: 'utf8',
  });
  process.stdout.write(r.stdout ?? '');
  process.stderr.write(r.stderr ?? '');
  for (const h of harnesses) {
    if (new RegExp(`^fuzz PASS ${h}$`, 'm').test(r.stdout ?? '')) passed += 1;
    else failed += 1;
  }
});

// The wasm modules and dist/ are rebuilt on every run, so no test sees a stale artifact.
let built = false;
await suite('build (wasm + TypeScript)', async () => {
  await build({ force: true });
  built = true;
});

await suite('vitest (Node API, CLI, packaging, Chromium)', () => {
  if (!built) throw new Error('the build failed');
  // Every sweep whole, whatever the caller's environment says (LAMBDATWIST_TEST_FAST: see --fast).
  const c = runVitest({ out: path.join(root, 'build', 'vitest.json'), env: { LAMBDATWIST_TEST_FAST: '' } });
  for (const p of c.problems) console.error(p);
  passed += c.passed;
  failed += c.failed;
});

// Two counts: a consumer's code against the shipped .d.ts, and the demo (app and vite.config.ts).
await suite('types (tsc against the shipped .d.ts, and the demo)', () => {
  if (!built) throw new Error('the build failed');
  const tsc = path.join(root, 'node_modules', 'typescript', 'bin', 'tsc');
  for (const project of [
    path.join(root, 'tests', 'types', 'tsconfig.json'),
    path.join(root, 'demo', 'tsconfig.json'),
  ]) {
    const r = spawnSync(process.execPath, [tsc, '-p', project], { stdio: 'inherit' });
    if (r.status === 0) passed += 1;
    else failed += 1;
  }
});

finish();

function finish() {
  console.log(
    `\nnpm ${fast ? 'run test:fast' : 'test'}: ${((performance.now() - started) / 1000).toFixed(1)} s in all`,
  );
  console.log(`\n${passed} passed, ${failed} failed`);
  process.exit(failed === 0 ? 0 : 1);
}

// Builds the wasm modules from the C++ core (the same sources as the native build; nothing is
// copied): the production module, dist/lambdatwist-simd.wasm (-msimd128) and
// dist/lambdatwist-baseline.wasm, and the evaluation module, dist/lambdatwist-eval.wasm.
// Standalone modules with no emscripten JS glue; js/src/loader.ts instantiates them.
import { spawn } from 'node:child_process';
import { availableParallelism } from 'node:os';
import { existsSync, mkdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const dist = path.join(root, 'dist');

// The modules and what each exports: the one list that the build and the export test read.
// The production module (init()) holds the solver and the robust estimator and nothing else; the
// evaluation module (initEval(), lambdatwist/eval) the generators, scorers and the PnP, marker,
// tracking and calibration scenarios, built once without SIMD (it is not on any timed path).
const SHARED = ['lt_alloc', 'lt_free', 'lt_pose_doubles'];
export const MODULES = {
  production: {
    files: [
      ['simd', 'lambdatwist-simd.wasm', true],
      ['baseline', 'lambdatwist-baseline.wasm', false],
    ],
    exports: [
      ...SHARED,
      'lt_p3p',
      'lt_p3p_batch',
      'lt_p3p_batch_scalar',
      'lt_estimate_absolute_pose',
      'lt_estimate_absolute_pose_bearings',
      'lt_refine_pose',
      'lt_solve_p4p',
      'lt_solve_square_marker',
      'lt_solve_planar_p4p',
      'lt_marker_tracker_check',
      'lt_marker_tracker_new',
      'lt_marker_tracker_update',
      'lt_marker_tracker_reset',
      'lt_marker_tracker_delete',
      'lt_calibrate_camera',
    ],
    sources: [
      'cpp/src/p3p/p3p.cpp',
      'cpp/src/p3p/p3p_batch.cpp',
      'cpp/src/pose.cpp',
      'cpp/src/robust/camera.cpp',
      'cpp/src/robust/pnp_problem.cpp',
      'cpp/src/robust/point_loops.cpp',
      'cpp/src/robust/robust_lm.cpp',
      'cpp/src/robust/ransac.cpp',
      'cpp/src/robust/pnp_status.cpp',
      'cpp/src/planar/plane_pose.cpp',
      'cpp/src/planar/p4p.cpp',
      'cpp/src/planar/marker.cpp',
      'cpp/src/tracking/pose_filter.cpp',
      'cpp/src/tracking/marker_tracker.cpp',
      'cpp/src/calibration/homography.cpp',
      'cpp/src/calibration/closed_form.cpp',
      'cpp/src/calibration/calib_fit.cpp',
      'cpp/src/calibration/calibration.cpp',
      'wasm/wasm_memory.cpp',
      'wasm/lambdatwist_wasm.cpp',
      'wasm/robust_wasm.cpp',
      'wasm/tracker_wasm.cpp',
      'wasm/calibration_wasm.cpp',
    ],
  },
  eval: {
    files: [['eval', 'lambdatwist-eval.wasm', false]],
    exports: [
      ...SHARED,
      'lt_sample_doubles',
      'lt_generator_new',
      'lt_generator_next',
      'lt_generator_delete',
      'lt_fourth_points',
      'lt_accuracy_new',
      'lt_accuracy_add_poses',
      'lt_accuracy_report',
      'lt_accuracy_count',
      'lt_accuracy_errors',
      'lt_accuracy_delete',
      'lt_pnp_case_count',
      'lt_pnp_case',
      'lt_pnp_camera',
      'lt_pnp_generate',
      'lt_pnp_score_new',
      'lt_pnp_score_add',
      'lt_pnp_score_report',
      'lt_pnp_score_delete',
      'lt_marker_scenario',
      'lt_marker_generate',
      'lt_marker_score',
      'lt_track_scenario',
      'lt_track_generate',
      'lt_track_score',
      'lt_calib_scenario',
      'lt_calib_problem_doubles',
      'lt_calib_generate',
      'lt_calib_score',
    ],
    // p3p.cpp for check_p3p_input (the generator's validity test) only: no solver is linked in.
    sources: [
      'cpp/src/p3p/p3p.cpp',
      'cpp/src/pose.cpp',
      'cpp/src/eval/dataset.cpp',
      'cpp/src/eval/scoring.cpp',
      'cpp/src/robust/camera.cpp',
      'cpp/src/eval/pnp_scenario.cpp',
      'cpp/src/eval/pnp_scoring.cpp',
      'cpp/src/eval/marker_scenario.cpp',
      'cpp/src/eval/track_scenario.cpp',
      'cpp/src/eval/calib_scenario.cpp',
      'wasm/wasm_memory.cpp',
      'wasm/lambdatwist_eval_wasm.cpp',
      'wasm/lambdatwist_pnp_bench_wasm.cpp',
      'wasm/lambdatwist_marker_bench_wasm.cpp',
      'wasm/lambdatwist_track_bench_wasm.cpp',
      'wasm/lambdatwist_calib_bench_wasm.cpp',
    ],
  },
};
// Compiled for size: what runs once per call: the robust estimator's C ABI (argument decoding,
// result copying), P4P and the square-marker solver, the camera model, and the marker tracker's
// C ABI and scoring (once a frame). Its Kalman filter (pose_filter.cpp) is at -O2 (BALANCED):
// its 12 x 12 loops at -O3 would be unrolled into a sizeable share of the module, at -Os they make
// a tracker update markedly slower. The per-hypothesis and
// per-iteration code (ransac.cpp, robust_lm.cpp, pnp_problem.cpp) stays at -O3, RANSAC's cold
// parts marked LAMBDATWIST_COLD, and the loops over all points are in point_loops.cpp, never
// inlined into size-optimised callers: at -Os those would make the robust estimator and
// solveSquareMarker markedly slower, and -Os on the P3P solver or the SIMD batch makes them
// larger with this LLVM, not smaller (docs/design.md, "Module size"; the figures in
// docs/benchmarks.md, "wasm modules: measurements").
const SIZE_OPTIMIZED = [
  'cpp/src/robust/camera.cpp',
  'cpp/src/planar/plane_pose.cpp',
  'cpp/src/planar/p4p.cpp',
  'cpp/src/planar/marker.cpp',
  'cpp/src/tracking/marker_tracker.cpp',
  'wasm/robust_wasm.cpp',
  'wasm/tracker_wasm.cpp',
  'wasm/calibration_wasm.cpp',
  'cpp/src/calibration/homography.cpp',
  'cpp/src/calibration/closed_form.cpp',
  'cpp/src/calibration/calib_fit.cpp',
  'cpp/src/calibration/calibration.cpp',
];
const BALANCED = ['cpp/src/tracking/pose_filter.cpp'];

// Parsed once per flag set instead of once per compile (cpp/src/precompiled.hpp).
const PRECOMPILED = 'cpp/src/precompiled.hpp';

// The link at -O3: at -Os the module would be a little smaller but p3p() and the robust
// estimator much slower (LTO optimises every function with the link's pipeline).
const LINK_OPT = '-O3';

// What emscripten's standalone runtime adds to every module beside our exports.
export const RUNTIME_EXPORTS = [
  'memory',
  '_initialize',
  '__indirect_function_table',
  '__errno_location',
  'stackSave',
  'stackRestore',
  'stackAlloc',
];

// The native build's floating-point semantics (wasm has no fused multiply-add in any case).
const FLAGS = [
  '-std=c++17',
  '-fno-exceptions',
  '-fno-rtti',
  '-ffp-contract=off',
  '-fno-math-errno',
  '-fno-trapping-math',
  '-DEIGEN_DONT_VECTORIZE',
  '-DNDEBUG',
  '-flto',
  '-I',
  'cpp/include',
  '-I',
  'cpp/src',
  '-I',
  '.', // wasm/abi.hpp, the ABI's layouts, for the eval code's encoders
  '-I',
  '/usr/include/eigen3',
];

// The SIMD build also uses three features that every engine with wasm SIMD has: saturating
// float-to-int and sign extension (shorter code), and bulk memory (memcpy and memset as single
// memory.copy / memory.fill instructions instead of calls to a byte loop; the core's scratch
// problems are plain statics in wasm for it, see LAMBDATWIST_SCRATCH). The baseline build, for
// engines without SIMD, keeps to the MVP.
const SIMD_FLAGS = ['-msimd128', '-mnontrapping-fptoint', '-msign-ext', '-mbulk-memory'];

const LINK = [
  '--no-entry',
  '-sSTANDALONE_WASM',
  '-sMALLOC=emmalloc',
  '-sALLOW_MEMORY_GROWTH=1',
  '-sINITIAL_MEMORY=2MB',
  '-sTOTAL_STACK=256KB',
];

function run(cmd, args, env) {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { cwd: root, env, stdio: ['ignore', 'ignore', 'pipe'] });
    let stderr = '';
    child.stderr.on('data', (d) => {
      stderr += d;
    });
    child.on('error', (e) =>
      reject(new Error(`${cmd} not found (apt-get install -y emscripten node-acorn): ${e.message}`)),
    );
    child.on('close', (code) =>
      code === 0 ? resolve(stderr) : reject(new Error(`${cmd} ${args.at(-1)} failed:\n${stderr}`)),
    );
  });
}

// em++ is a Python script whose start-up before it runs clang is a sizeable share of each
// compile (docs/benchmarks.md, "Build: measurements"). So the compiles (C++ to LLVM bitcode,
// -flto) run em++'s clang directly, with the flags em++ gives it for that flag set (-Os adds
// -fno-inline-functions, for one), read from `em++ -v` on an empty source, once per flag set and
// only when a compile is due (which also lets em++ set up its sysroot first). The links (wasm-ld,
// wasm-opt, the standalone runtime) stay with em++. The objects are the same bytes as em++'s
// (checked with cmp). Falls back to em++ itself if its output has no clang command line.
async function compilerOf(flags, env, probe) {
  writeFileSync(`${probe}.cpp`, '');
  const log = await run('em++', ['-v', ...flags, '-c', `${probe}.cpp`, '-o', `${probe}.o`], env);
  const line = log.split('\n').find((l) => /^\s*"[^"]*clang\+\+[^"]*"\s/.test(l));
  const tokens = line ? [...line.matchAll(/"([^"]*)"|(\S+)/g)].map((m) => m[1] ?? m[2]) : [];
  const v = tokens.indexOf('-v');
  return v > 1 ? { cmd: tokens[0], prefix: tokens.slice(1, v) } : { cmd: 'em++', prefix: [] };
}

// Runs the jobs (functions returning promises) at most `width` at a time.
async function pool(jobs, width) {
  const queue = [...jobs];
  await Promise.all(
    Array.from({ length: width }, async () => {
      while (queue.length) await queue.shift()();
    }),
  );
}

// Up to date: `out` exists, was made by the same command (its stamp file), and is newer than
// every input (for a compile, the source and the headers its depfile lists). So that
// `npm run bench` after a change rebuilds only what the change touches (the whole wasm build
// takes about a minute on two cores); `force` (npm test) rebuilds everything. A new em++ with the
// same command line is not noticed: npm test, or deleting build/wasm-objects, rebuilds then.
function upToDate(out, stamp, command, inputs) {
  if (!existsSync(out) || !existsSync(stamp) || readFileSync(stamp, 'utf8') !== command) return false;
  const made = statSync(out).mtimeMs;
  return inputs.every((f) => existsSync(f) && statSync(f).mtimeMs <= made);
}

// The files a compile read, from its depfile (-MMD -MF; make syntax: "target: a b \ c").
function depfileInputs(depfile) {
  if (!existsSync(depfile)) return null;
  const text = readFileSync(depfile, 'utf8').replace(/\\\r?\n/g, ' ');
  return text
    .slice(text.indexOf(':') + 1)
    .split(/\s+/)
    .filter(Boolean)
    .map((f) => path.resolve(root, f));
}

// Runs the build step (em++, or for a compile the clang of `compiler()`) unless its output is up to
// date, then records its command (em++'s arguments) in `stamp`.
async function step({ out, stamp, args, inputs, env, force, compiler }) {
  const command = JSON.stringify(args);
  if (!force && inputs && upToDate(out, stamp, command, inputs)) return;
  const { cmd, prefix } = compiler ? await compiler() : { cmd: 'em++', prefix: [] };
  await run(cmd, [...prefix, ...args], env);
  writeFileSync(stamp, command);
}

// Each source is compiled to LLVM bitcode on its own (-flto; in parallel), then each module is
// linked and optimised as a whole. SIZE_OPTIMIZED files get -Os: a function attribute that the
// link-time optimiser keeps, so those functions stay small while the solver stays at -O3.
export async function buildWasm({ quiet = false, force = false } = {}) {
  mkdirSync(dist, { recursive: true });
  const objects = path.join(root, 'build', 'wasm-objects');
  mkdirSync(objects, { recursive: true });
  const env = { ...process.env, NODE_PATH: process.env.NODE_PATH ?? '/usr/share/nodejs' };
  const variants = Object.values(MODULES).flatMap((m) =>
    m.files.map(([name, file, simd]) => ({ m, name, file, simd })),
  );
  const objectOf = (source, simd) => path.join(objects, `${source.replace(/[/.]/g, '_')}${simd ? '-simd' : ''}.o`);
  const width = Math.max(1, availableParallelism());
  // A flag set: the optimisation level and whether SIMD, named e.g. "-O3-simd".
  const flagSet = (opt, simd) => `${opt}${simd ? '-simd' : ''}`;
  const probes = new Map();
  // em++'s clang and its flags for a flag set, probed once when first needed.
  const compilerFor = (opt, simd) => () => {
    const key = flagSet(opt, simd);
    if (!probes.has(key))
      probes.set(key, compilerOf(['-flto', opt, ...(simd ? SIMD_FLAGS : [])], env, path.join(objects, `probe${key}`)));
    return probes.get(key);
  };
  // The precompiled headers first, one per flag set (a PCH must match its user's optimisation
  // level and target features): -O3 and -Os, SIMD or not.
  const optOf = (source) => (SIZE_OPTIMIZED.includes(source) ? '-Os' : BALANCED.includes(source) ? '-O2' : '-O3');
  const pchOf = (opt, simd) => path.join(objects, `precompiled${flagSet(opt, simd)}.pch`);
  const flagSets = new Map();
  for (const { m, simd } of variants)
    for (const source of m.sources) flagSets.set(pchOf(optOf(source), simd), [optOf(source), simd]);
  // One compile to `out` with a flag set: `before` ahead of the SIMD flags, `what` (the input
  // and its kind) after the depfile's; the step's inputs are those the depfile names.
  const compile = (out, opt, simd, before, what) =>
    step({
      out,
      stamp: `${out}.cmd`,
      args: [...FLAGS, opt, ...before, ...(simd ? SIMD_FLAGS : []), '-MMD', '-MF', `${out}.d`, ...what, '-o', out],
      inputs: depfileInputs(`${out}.d`),
      env,
      force,
      compiler: compilerFor(opt, simd),
    });
  const header = ([out, [opt, simd]]) => compile(out, opt, simd, [], ['-x', 'c++-header', PRECOMPILED]);
  await pool(
    [...flagSets].map((set) => () => header(set)),
    width,
  );
  const compiles = new Map();
  for (const { m, simd } of variants) {
    for (const source of m.sources) {
      const out = objectOf(source, simd);
      const opt = optOf(source);
      compiles.set(out, () => compile(out, opt, simd, ['-include-pch', pchOf(opt, simd)], ['-c', source]));
    }
  }
  await pool([...compiles.values()], width);
  const sizes = {};
  await pool(
    variants.map(({ m, file, simd }) => async () => {
      const out = path.join(dist, file);
      const exported = `-sEXPORTED_FUNCTIONS=${JSON.stringify(m.exports.map((e) => `_${e}`))}`;
      const inputs = m.sources.map((s) => objectOf(s, simd));
      // The link's stamp beside the objects, not in dist/ (which is what the package ships).
      const args = [LINK_OPT, '-flto', ...(simd ? SIMD_FLAGS : []), ...inputs, ...LINK, exported, '-o', out];
      await step({ out, stamp: path.join(objects, `${file}.cmd`), args, inputs, env, force });
      sizes[file] = { raw: statSync(out).size, gzip: gzipSync(readFileSync(out), { level: 9 }).length };
    }),
    width,
  );
  if (!quiet) {
    for (const { file } of variants) console.log(`dist/${file}: ${sizes[file].raw} bytes, ${sizes[file].gzip} gzipped`);
  }
  return sizes;
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  buildWasm().catch((e) => {
    console.error(e.message);
    process.exit(1);
  });
}

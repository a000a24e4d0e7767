// Builds the two wasm modules from the C++ core (no solver code is compiled twice or copied):
// dist/lambdatwist-simd.wasm (-msimd128) and dist/lambdatwist-baseline.wasm. Standalone modules
// with no emscripten JS glue; js/src/loader.ts instantiates them.
import { spawnSync } from 'node:child_process';
import { mkdirSync, statSync } from 'node:fs';
import { gzipSync } from 'node:zlib';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const dist = path.join(root, 'dist');

export const EXPORTS = [
  'lt_alloc', 'lt_free', 'lt_pose_doubles', 'lt_sample_doubles', 'lt_p3p', 'lt_p3p_batch', 'lt_p3p_batch_scalar',
  'lt_generator_new', 'lt_generator_next', 'lt_generator_delete',
  'lt_accuracy_new', 'lt_accuracy_add_samples', 'lt_accuracy_add_poses', 'lt_accuracy_report', 'lt_accuracy_delete',
  'lt_accuracy_count', 'lt_accuracy_errors', 'lt_fourth_points',
  'lt_pnp_case_count', 'lt_pnp_case', 'lt_pnp_camera', 'lt_pnp_generate',
  'lt_pnp_score_new', 'lt_pnp_score_add', 'lt_pnp_score_report', 'lt_pnp_score_delete',
  'lt_estimate_absolute_pose', 'lt_estimate_absolute_pose_bearings', 'lt_refine_pose', 'lt_solve_p4p',
];

const SOURCES = ['cpp/src/p3p/p3p.cpp', 'cpp/src/p3p/p3p_batch.cpp', 'cpp/src/p3p/quaternion.cpp', 'cpp/src/eval/dataset.cpp',
  'cpp/src/eval/scoring.cpp', 'cpp/src/robust/camera.cpp', 'cpp/src/robust/pnp_problem.cpp', 'cpp/src/robust/robust_lm.cpp',
  'cpp/src/robust/ransac.cpp', 'cpp/src/robust/p4p.cpp', 'cpp/src/eval/pnp_scenario.cpp', 'cpp/src/eval/pnp_scoring.cpp',
  'wasm/lambdatwist_wasm.cpp', 'wasm/lambdatwist_pnp_bench_wasm.cpp'];

// The native build's floating-point semantics (wasm has no fused multiply-add in any case).
const FLAGS = ['-O3', '-std=c++17', '-fno-exceptions', '-fno-rtti', '-ffp-contract=off', '-fno-math-errno', '-fno-trapping-math',
  '-DEIGEN_DONT_VECTORIZE', '-DNDEBUG', '-flto', '-I', 'cpp/include', '-I', 'cpp/src', '-I', '/usr/include/eigen3'];

const LINK = ['--no-entry', '-sSTANDALONE_WASM', '-sMALLOC=emmalloc', '-sALLOW_MEMORY_GROWTH=1',
  '-sINITIAL_MEMORY=2MB', '-sTOTAL_STACK=256KB', `-sEXPORTED_FUNCTIONS=${JSON.stringify(EXPORTS.map((e) => `_${e}`))}`];

export function buildWasm({ quiet = false } = {}) {
  mkdirSync(dist, { recursive: true });
  const env = { ...process.env, NODE_PATH: process.env.NODE_PATH ?? '/usr/share/nodejs' };
  const sizes = {};
  for (const [name, simd] of [['simd', true], ['baseline', false]]) {
    const out = path.join(dist, `lambdatwist-${name}.wasm`);
    const args = [...FLAGS, ...(simd ? ['-msimd128'] : []), ...SOURCES, ...LINK, '-o', out];
    const r = spawnSync('em++', args, { cwd: root, env, encoding: 'utf8' });
    if (r.error) throw new Error(`em++ not found (apt-get install -y emscripten node-acorn): ${r.error.message}`);
    if (r.status !== 0) throw new Error(`em++ failed for ${name}:\n${r.stderr}`);
    sizes[name] = { raw: statSync(out).size, gzip: gzipSync(readFileSync(out), { level: 9 }).length };
  }
  if (!quiet) {
    for (const [name, s] of Object.entries(sizes)) console.log(`dist/lambdatwist-${name}.wasm: ${s.raw} bytes, ${s.gzip} gzipped`);
  }
  return sizes;
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  try {
    buildWasm();
  } catch (e) {
    console.error(e.message);
    process.exit(1);
  }
}

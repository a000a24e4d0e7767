// lambdatwist bench-pnp: the issue-7 scenario (robust pose from noisy matches with outliers) for
// lambdatwist's robust estimator (wasm, native) and its peers (opencv.js solvePnPRansac; PyPI
// PoseLib and OpenCV), every estimate scored by the core's PnP scorer.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { loadavg, tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { LambdaTwistError } from '../errors.js';
import { loadOpenCv, machineInfo, nativeTool, peerPython, readF64, type OpenCv } from './bench.js';
import { createPnpScenario, trialView, writeEstimate, type PnpCase, type PnpReport, type PnpScenario } from '../eval/pnp-scenario.js';
import { init, type LambdaTwist } from '../solver.js';

const packageRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** A number with `digits` decimals; null (no finite value) is 'inf', undefined (not measured) '-'. */
export const num = (v: number | null | undefined, digits: number) => (v === null ? 'inf' : v === undefined ? '-' : v.toFixed(digits));

/** The issue's options for every estimator: 4 px threshold; the RANSAC loops 0.9999 / 10000. */
export const PNP_THRESHOLD = 4;
export const PNP_CONFIDENCE = 0.9999;
export const PNP_MAX_ITERATIONS = 10000;
// Untimed calls before the timed ones (JS rows), so that the module and the JIT are warm: up
// to this many, or until this long has been spent.
const WARMUP_CALLS = 20;
const WARMUP_MS = 500;

function warmUp(count: number, solve: (k: number) => void): void {
  const t0 = performance.now();
  for (let i = 0; i < WARMUP_CALLS && performance.now() - t0 < WARMUP_MS; ++i) solve(i % count);
}

export const PNP_SOLVERS = [
  'lt-wasm', 'lt-native', 'opencvjs-ap3p', 'opencvjs-epnp', 'opencvjs-usac',
  'poselib', 'poselib-min0', 'opencv-ap3p', 'opencv-sqpnp', 'opencv-usac',
] as const;
export type PnpSolverName = (typeof PNP_SOLVERS)[number];
const PYTHON_PEERS: readonly PnpSolverName[] = ['poselib', 'poselib-min0', 'opencv-ap3p', 'opencv-sqpnp', 'opencv-usac'];

export const PNP_LABELS: Record<PnpSolverName, string> = {
  'lt-wasm': 'lambdatwist wasm SIMD',
  'lt-native': 'lambdatwist native (C++)',
  'opencvjs-ap3p': 'opencv.js solvePnPRansac AP3P',
  'opencvjs-epnp': 'opencv.js solvePnPRansac EPnP',
  'opencvjs-usac': 'opencv.js solvePnPRansac USAC_DEFAULT',
  poselib: 'PoseLib estimate_absolute_pose (Python)',
  'poselib-min0': 'PoseLib, min_iterations = 0 (Python)',
  'opencv-ap3p': 'OpenCV solvePnPRansac AP3P (Python)',
  'opencv-sqpnp': 'OpenCV solvePnPRansac SQPnP (Python)',
  'opencv-usac': 'OpenCV solvePnPRansac UsacParams() (Python)',
};

export interface PnpRow extends Partial<PnpReport> {
  name: string;
  solver: PnpSolverName;
  trials: number;
  note: string;
}

export interface PnpCaseResult {
  name: string;
  points: number;
  outlier_fraction: number;
  planar: boolean;
  rows: PnpRow[];
}

export interface PnpBenchResult {
  seed: number;
  trials: number;
  threshold_px: number;
  machine: { node: string; platform: string; cpu: string; cores: number; loadavg_start: number[]; loadavg_end: number[] };
  versions: Record<string, string>;
  cases: PnpCaseResult[];
  targets: PnpTarget[];
}

/** One of the issue's "figures it must reach", checked on this run's rows. */
export interface PnpTarget {
  case: string;
  target: string;
  value: string;
  met: boolean | null;  // null: a row it needs did not run
}

export interface PnpBenchOptions {
  trials: number;
  seed: number;
  solvers: PnpSolverName[];
  progress?: (label: string, done: number, total: number) => void;
}

function emptyRow(solver: PnpSolverName, trials: number, note: string): PnpRow {
  return { name: PNP_LABELS[solver], solver, trials, note };
}

function scoredRow(scenario: PnpScenario, c: PnpCase, solver: PnpSolverName, trials: Float64Array, estimates: Float64Array,
  note: string): PnpRow {
  return { name: PNP_LABELS[solver], solver, ...scenario.score(c.index, trials, estimates), note };
}

function ltWasmRow(lt: LambdaTwist, scenario: PnpScenario, c: PnpCase, trials: Float64Array, count: number): PnpRow {
  const camera = { fx: scenario.camera.fx, fy: scenario.camera.fy, cx: scenario.camera.cx, cy: scenario.camera.cy };
  const options = { threshold: PNP_THRESHOLD };
  const estimates = new Float64Array(count * c.estimateDoubles);
  let noModel = 0;
  const solve = (k: number, keep: boolean) => {
    const t = trialView(c, trials, k);
    const t0 = performance.now();
    let result = null;
    try {
      result = lt.estimateAbsolutePose(t.pixels, t.points, camera, options);
    } catch (e) {
      if (!(e instanceof LambdaTwistError)) throw e;
    }
    const ms = performance.now() - t0;
    if (!keep) return;
    if (!result) ++noModel;
    writeEstimate(c, estimates, k, result ? result.pose : null, ms, result?.inliers);
  };
  warmUp(count, (k) => solve(k, false));
  for (let k = 0; k < count; ++k) solve(k, true);
  return scoredRow(scenario, c, 'lt-wasm', trials, estimates,
    `estimateAbsolutePose (threshold 4 px, defaults), timed around the call from JS${noModel ? `; ${noModel} calls threw` : ''}`);
}

function ltNativeRow(scenario: PnpScenario, c: PnpCase, trials: Float64Array, file: string, work: string, count: number): PnpRow {
  const tool = nativeTool();
  if (!tool) return emptyRow('lt-native', count, 'not built (npm run build:native)');
  const out = path.join(work, `native-${c.index}.estimates`);
  const r = spawnSync(tool, ['bench-pnp', '--case', String(c.index), '--input', file, '--output', out, '--json'], { encoding: 'utf8' });
  if (r.status !== 0) return emptyRow('lt-native', count, `lambdatwist-native bench-pnp failed: ${(r.stderr || String(r.error)).trim()}`);
  return scoredRow(scenario, c, 'lt-native', trials, readF64(out), 'lambdatwist-native bench-pnp on the same trial file, timed around the C++ call');
}

interface CvMat { delete(): void; data64F: Float64Array; data32S: Int32Array; rows: number; cols: number }

function opencvJsRow(cv: OpenCv, scenario: PnpScenario, c: PnpCase, solver: 'opencvjs-ap3p' | 'opencvjs-epnp' | 'opencvjs-usac',
  trials: Float64Array, count: number): PnpRow {
  const flag = { 'opencvjs-ap3p': cv.SOLVEPNP_AP3P, 'opencvjs-epnp': cv.SOLVEPNP_EPNP, 'opencvjs-usac': cv.USAC_DEFAULT }[solver];
  if (typeof flag !== 'number') return emptyRow(solver, count, 'this opencv.js build lacks the flag');
  const k = scenario.camera;
  const K = cv.matFromArray(3, 3, cv.CV_64F, [k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1]);
  const dist = cv.matFromArray(4, 1, cv.CV_64F, [0, 0, 0, 0]);
  const estimates = new Float64Array(count * c.estimateDoubles);
  const mask = new Uint8Array(c.points);
  let failed = 0;
  const solve = (i: number, keep: boolean) => {
    const t = trialView(c, trials, i);
    const obj = cv.matFromArray(c.points, 3, cv.CV_64F, t.points) as unknown as CvMat;
    const img = cv.matFromArray(c.points, 2, cv.CV_64F, t.pixels) as unknown as CvMat;
    const rvec = new cv.Mat() as unknown as CvMat;
    const tvec = new cv.Mat() as unknown as CvMat;
    const inliers = new cv.Mat() as unknown as CvMat;
    const R = new cv.Mat() as unknown as CvMat;
    let ok = false;
    const t0 = performance.now();
    try {
      ok = cv.solvePnPRansac(obj, img, K, dist, rvec, tvec, false, PNP_MAX_ITERATIONS, PNP_THRESHOLD, PNP_CONFIDENCE, inliers, flag);
    } catch {
      ok = false;
    }
    const ms = performance.now() - t0;
    if (keep) {
      if (ok && rvec.rows * rvec.cols === 3) {
        cv.Rodrigues(rvec, R);
        mask.fill(0);
        const idx = inliers.data32S;
        for (let j = 0; j < idx.length; ++j) if (idx[j] >= 0 && idx[j] < c.points) mask[idx[j]] = 1;
        writeEstimate(c, estimates, i, { R: R.data64F, t: tvec.data64F }, ms, mask);
      } else {
        ++failed;
        writeEstimate(c, estimates, i, null, ms);
      }
    }
    for (const m of [obj, img, rvec, tvec, inliers, R]) m.delete();
  };
  warmUp(count, (i) => solve(i, false));
  for (let i = 0; i < count; ++i) solve(i, true);
  K.delete();
  dist.delete();
  const how = solver === 'opencvjs-usac' ? 'flags = USAC_DEFAULT' : `flags = SOLVEPNP_${solver === 'opencvjs-ap3p' ? 'AP3P' : 'EPNP'}`;
  return scoredRow(scenario, c, solver, trials, estimates,
    `${how}, 10000 iterations, confidence 0.9999, 4 px; timed around the call (Mats built before)${failed ? `; ${failed} calls returned no pose` : ''}`);
}

function pythonRows(scenario: PnpScenario, c: PnpCase, peers: PnpSolverName[], trials: Float64Array, file: string, work: string,
  count: number, versions: Record<string, string>, progress: PnpBenchOptions['progress']): PnpRow[] {
  const env = peerPython(progress);
  if ('error' in env) throw new LambdaTwistError('INVALID_ARGUMENT', `the Python peers cannot run: ${env.error}`);
  const k = scenario.camera;
  const r = spawnSync(env.python, [path.join(packageRoot, 'bench', 'pnp_peers.py'), '--input', file, '--points', String(c.points),
    '--camera', [k.fx, k.fy, k.cx, k.cy, k.width, k.height].join(','), '--out-prefix', path.join(work, `peer-${c.index}`),
    '--solvers', peers.join(',')], { encoding: 'utf8', maxBuffer: 1 << 26 });
  if (r.status !== 0) return peers.map((p) => emptyRow(p, count, `pnp_peers.py failed: ${(r.stderr || String(r.error)).trim().split('\n').slice(-1)[0]}`));
  const out = JSON.parse(r.stdout) as { versions: Record<string, string>; peers: { name: PnpSolverName; error?: string; estimates?: string }[] };
  Object.assign(versions, out.versions);
  return out.peers.map((p) => {
    if (p.error || !p.estimates) return emptyRow(p.name, count, p.error ?? 'no output');
    const note = p.name.startsWith('poselib')
      ? `max_reproj_error 4 px${p.name === 'poselib-min0' ? ', min_iterations 0' : ''}, other RansacOptions defaults; timed around the call, binding included`
      : `${p.name === 'opencv-usac' ? 'UsacParams() with threshold 4, confidence 0.9999, maxIterations 10000' : '10000 iterations, confidence 0.9999, 4 px'}; timed around the call, binding included`;
    return scoredRow(scenario, c, p.name, trials, readF64(p.estimates), note);
  });
}

export async function runPnpBench(options: PnpBenchOptions): Promise<PnpBenchResult> {
  const want = (s: PnpSolverName) => options.solvers.includes(s);
  const scenario = await createPnpScenario();
  const lt = await init({ simd: true });
  const versions: Record<string, string> = { lambdatwist: JSON.parse(readFileSync(path.join(packageRoot, 'package.json'), 'utf8')).version };
  const machine = { ...machineInfo(), loadavg_start: loadavg(), loadavg_end: [] as number[] };
  const cvWanted = PNP_SOLVERS.some((s) => s.startsWith('opencvjs') && want(s));
  const cv = cvWanted ? await loadOpenCv() : 'not requested';
  if (typeof cv !== 'string') {
    try {
      versions['opencv.js'] = JSON.parse(readFileSync(createRequire(import.meta.url).resolve('@techstark/opencv-js/package.json'), 'utf8')).version;
    } catch {
      // the version is informative only
    }
  }
  const work = mkdtempSync(path.join(tmpdir(), 'lambdatwist-bench-pnp-'));
  const result: PnpBenchResult = { seed: options.seed, trials: options.trials, threshold_px: PNP_THRESHOLD, machine, versions, cases: [], targets: [] };
  try {
    for (const c of scenario.cases) {
      const count = options.trials;
      const trials = scenario.generate(c.index, options.seed, 0, count);
      const file = path.join(work, `case-${c.index}.trials`);
      writeFileSync(file, new Uint8Array(trials.buffer, trials.byteOffset, trials.byteLength));
      const rows: PnpRow[] = [];
      const step = (label: string) => options.progress?.(`${c.name}: ${label}`, rows.length, options.solvers.length);
      if (want('lt-wasm')) {
        step(PNP_LABELS['lt-wasm']);
        rows.push(ltWasmRow(lt, scenario, c, trials, count));
      }
      if (want('lt-native')) {
        step(PNP_LABELS['lt-native']);
        rows.push(ltNativeRow(scenario, c, trials, file, work, count));
      }
      for (const s of ['opencvjs-ap3p', 'opencvjs-epnp', 'opencvjs-usac'] as const) {
        if (!want(s)) continue;
        step(PNP_LABELS[s]);
        rows.push(typeof cv === 'string' ? emptyRow(s, count, cv) : opencvJsRow(cv, scenario, c, s, trials, count));
      }
      const py = PYTHON_PEERS.filter(want);
      if (py.length) {
        step('Python peers');
        rows.push(...pythonRows(scenario, c, [...py], trials, file, work, count, versions, options.progress));
      }
      result.cases.push({ name: c.name, points: c.points, outlier_fraction: c.outlierFraction, planar: c.planar, rows });
    }
  } finally {
    rmSync(work, { recursive: true, force: true });
    lt.dispose();
    scenario.dispose();
  }
  machine.loadavg_end = loadavg();
  result.targets = pnpTargets(result.cases);
  return result;
}

/**
 * The issue's targets for the wasm estimator: success at least PoseLib's (min_iterations = 0)
 * and median rotation error at most PoseLib's + 0.01 deg on every case; median ms no higher than
 * PoseLib's on every case and at least 10x below opencv.js AP3P at 50% and 75% outliers; planar
 * success at least 99%.
 */
export function pnpTargets(cases: PnpCaseResult[]): PnpTarget[] {
  const out: PnpTarget[] = [];
  for (const c of cases) {
    const row = (s: PnpSolverName) => c.rows.find((r) => r.solver === s && r.success !== undefined);
    const lt = row('lt-wasm');
    const pl = row('poselib-min0');
    const cvjs = row('opencvjs-ap3p');
    const add = (target: string, value: string, met: boolean | null) => out.push({ case: c.name, target, value, met });
    const have = lt && pl;
    add('success >= PoseLib (min_iterations 0)', `${num(lt?.success, 3)} vs ${num(pl?.success, 3)}`, have ? lt.success! >= pl.success! : null);
    const rot = (r: PnpRow | undefined) => (r?.median_rot_deg === null ? Infinity : r?.median_rot_deg);
    add('median rotation error <= PoseLib + 0.01 deg', `${num(lt?.median_rot_deg, 3)} vs ${num(pl?.median_rot_deg, 3)}`,
      have ? rot(lt)! <= rot(pl)! + 0.01 : null);
    add('median ms (wasm) <= PoseLib', `${num(lt?.median_ms, 3)} vs ${num(pl?.median_ms, 3)}`, have ? lt.median_ms! <= pl.median_ms! : null);
    if (!c.planar && (c.outlier_fraction === 0.5 || c.outlier_fraction === 0.75)) {
      add('median ms (wasm) >= 10x below opencv.js AP3P', `${num(lt?.median_ms, 3)} vs ${num(cvjs?.median_ms, 3)}`,
        lt && cvjs ? 10 * lt.median_ms! <= cvjs.median_ms! : null);
    }
    if (c.planar) add('planar success >= 99%', num(lt?.success, 3), lt ? lt.success! >= 0.99 : null);
  }
  return out;
}


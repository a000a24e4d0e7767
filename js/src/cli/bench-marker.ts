// lambdatwist bench-marker: the issue-16 square-marker scenario (one marker's four noisy corners,
// seen by an HD web-AR camera) for lambdatwist's solveSquareMarker, solveP4P and
// estimateAbsolutePose (wasm SIMD, from JS) and their peers (js-aruco2's POSIT; opencv.js and PyPI
// OpenCV solvePnP with IPPE_SQUARE, SQPNP and ITERATIVE), at sigma = 0, 0.3 and 1 px, every pose
// scored by the core's marker scorer.
import { mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { loadavg, tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { LambdaTwistError } from '../errors.js';
import {
  createMarkerScenario,
  markerTrialView,
  writeMarkerResult,
  MARKER_RESULT_DOUBLES,
  MARKER_SCORE_VALUES,
  MARKER_TRIAL_DOUBLES,
  type MarkerReport,
  type MarkerScenario,
} from '../eval/marker-scenario.js';
import { init, type LambdaTwist } from '../solver.js';
import type { PoseInput } from '../pose.js';
import { loadOpenCv, machineInfo, readF64, type OpenCv } from './bench-p3p.js';
import { closeBench, num, PythonPeers, warmUp, type BenchMachine, type BenchProgress } from './bench-pnp.js';

const packageRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** estimateAbsolutePose's inlier threshold on the four corners (px). */
export const MARKER_THRESHOLD = 4;
// Untimed calls per row before the timed ones (the calls take microseconds: the JIT wants more
// than the PnP rows' 20).
const WARMUP_CALLS = 2000;
// Rounds per sigma: each row's trials in fifths, interleaved across rows.
const ROUNDS = 5;

export const MARKER_SOLVERS = [
  'lt-square',
  'lt-p4p',
  'lt-ransac',
  'posit',
  'opencvjs-ippe-square',
  'opencvjs-sqpnp',
  'opencvjs-iterative',
  'opencv-ippe-square',
  'opencv-sqpnp',
  'opencv-iterative',
  'bound-truth-lm',
] as const;
export type MarkerSolverName = (typeof MARKER_SOLVERS)[number];
const PYTHON_PEERS: readonly MarkerSolverName[] = ['opencv-ippe-square', 'opencv-sqpnp', 'opencv-iterative'];
const OPENCVJS: readonly MarkerSolverName[] = ['opencvjs-ippe-square', 'opencvjs-sqpnp', 'opencvjs-iterative'];
/** The rows that are not lambdatwist's (the bound row is no estimator: it starts from the truth). */
export const MARKER_PEERS: readonly MarkerSolverName[] = MARKER_SOLVERS.filter(
  (s) => !s.startsWith('lt-') && s !== 'bound-truth-lm',
);

export const MARKER_LABELS: Record<MarkerSolverName, string> = {
  'lt-square': 'lambdatwist solveSquareMarker',
  'lt-p4p': 'lambdatwist solveP4P',
  'lt-ransac': 'lambdatwist estimateAbsolutePose (4 px)',
  posit: 'js-aruco2 POSIT',
  'opencvjs-ippe-square': 'opencv.js solvePnP IPPE_SQUARE',
  'opencvjs-sqpnp': 'opencv.js solvePnP SQPNP',
  'opencvjs-iterative': 'opencv.js solvePnP ITERATIVE',
  'opencv-ippe-square': 'OpenCV solvePnPGeneric IPPE_SQUARE (Python)',
  'opencv-sqpnp': 'OpenCV solvePnP SQPNP (Python)',
  'opencv-iterative': 'OpenCV solvePnP ITERATIVE (Python)',
  'bound-truth-lm': 'bound: least squares from the true pose',
};

export interface MarkerRow extends Partial<MarkerReport> {
  name: string;
  solver: MarkerSolverName;
  trials: number;
  note: string;
  /** lt-ransac: calls that threw NO_MODEL ... */
  no_model?: number;
  /** ... and those of them in which solveP4P's pose has all four corners within the threshold. */
  no_model_p4p_fits?: number;
}

export interface MarkerSigmaResult {
  sigma: number;
  rows: MarkerRow[];
}

/** One of the issue's figures, checked on this run's rows. */
export interface MarkerTarget {
  sigma: number;
  target: string;
  value: string;
  met: boolean | null; // null: a row it needs did not run
}

export interface MarkerBenchResult {
  seed: number;
  trials: number;
  threshold_px: number;
  scenario: {
    camera: MarkerScenario['camera'];
    size: number;
    min_distance: number;
    max_distance: number;
    max_tilt_deg: number;
    flip_deg: number;
  };
  machine: BenchMachine;
  versions: Record<string, string>;
  sigmas: MarkerSigmaResult[];
  targets: MarkerTarget[];
}

export interface MarkerBenchOptions {
  /** Trials per sigma (every row runs all of them). */
  trials: number;
  seed: number;
  solvers: MarkerSolverName[];
  progress?: BenchProgress;
  /** Called with each row as its sigma is finished. */
  onRow?: (sigma: number, row: MarkerRow) => void;
}

type PoseRt = { R: ArrayLike<number>; t: ArrayLike<number> };

/**
 * One row at one sigma, run in rounds so that the bench interleaves every row's calls: `run`
 * solves trials [from, to) into `results` (the scenario's result layout).
 */
interface MarkerJob {
  solver: MarkerSolverName;
  results: Float64Array;
  run(from: number, to: number): void | Promise<void>;
  /** Why the row has no figures ('' when it ran). */
  failure(): string;
  note(): string;
  /** lt-ransac: 1 where the call threw NO_MODEL. */
  noModel?: Uint8Array;
  dispose?(): void;
}

function failedJob(solver: MarkerSolverName, why: string): MarkerJob {
  return { solver, results: new Float64Array(0), run: () => undefined, failure: () => why, note: () => why };
}

/** One call: the poses (first = the estimator's choice), its time, and the error code if it threw. */
type Solve = (k: number) => { poses: PoseRt[]; us: number; error?: string };

// A row solved in this process: warm-up calls, then each trial once, timed inside `solve`.
function jsJob(solver: MarkerSolverName, count: number, solve: Solve, note: (errors: string) => string): MarkerJob {
  const results = new Float64Array(count * MARKER_RESULT_DOUBLES);
  const errors = new Map<string, number>();
  const noModel = solver === 'lt-ransac' ? new Uint8Array(count) : undefined;
  warmUp(count, solve, WARMUP_CALLS);
  return {
    solver,
    results,
    noModel,
    run(from, to) {
      for (let k = from; k < to; ++k) {
        const r = solve(k);
        writeMarkerResult(results, k, r.poses, r.us);
        if (r.error) errors.set(r.error, (errors.get(r.error) ?? 0) + 1);
        if (noModel && r.error === 'NO_MODEL') noModel[k] = 1;
      }
    },
    failure: () => '',
    note: () => note([...errors].map(([code, n]) => `${n} ${code}`).join(', ')),
  };
}

// Calls a lambdatwist method; its LambdaTwistError becomes the result's error code.
function ltCall(call: () => PoseRt[]): { poses: PoseRt[]; us: number; error?: string } {
  const t0 = performance.now();
  try {
    const poses = call();
    return { poses, us: (performance.now() - t0) * 1e3 };
  } catch (e) {
    const us = (performance.now() - t0) * 1e3;
    if (!(e instanceof LambdaTwistError)) throw e;
    return { poses: [], us, error: e.code };
  }
}

// The rows solved by this package's own calls (the bound row too: refinePose from the truth).
const LT_ROWS = ['lt-square', 'lt-p4p', 'lt-ransac', 'bound-truth-lm'] as const;

function ltJob(
  lt: LambdaTwist,
  scenario: MarkerScenario,
  solver: (typeof LT_ROWS)[number],
  trials: Float64Array,
  count: number,
): MarkerJob {
  const { fx, fy, cx, cy } = scenario.camera;
  const camera = { fx, fy, cx, cy };
  const size = scenario.size;
  const object = markerObjectPoints(size);
  const views = Array.from({ length: count }, (_, k) => markerTrialView(trials, k));
  const corners = views.map((v) => v.corners);
  const options = { threshold: MARKER_THRESHOLD };
  // The bound: the local least-squares minimum nearest the truth (refinePose from the true pose; a
  // truncated loss beyond every corner's error is plain least squares).
  const truth = solver === 'bound-truth-lm' ? views.map((v): PoseInput => ({ R: v.R, t: v.t })) : [];
  const plain = { threshold: 1e4 };
  const solve: Solve = {
    'lt-square': (k: number) => ltCall(() => lt.solveSquareMarker(corners[k], size, camera)),
    'lt-p4p': (k: number) => ltCall(() => [lt.solveP4P(corners[k], object, camera)]),
    'lt-ransac': (k: number) => ltCall(() => [lt.estimateAbsolutePose(corners[k], object, camera, options).pose]),
    'bound-truth-lm': (k: number) => ltCall(() => [lt.refinePose(corners[k], object, camera, truth[k], plain).pose]),
  }[solver];
  const how = {
    'lt-square': 'both poses, best first',
    'lt-p4p': 'one pose',
    'lt-ransac': `the 4 corners, threshold ${MARKER_THRESHOLD} px, other options default; one pose`,
    'bound-truth-lm':
      'refinePose from the true pose, plain least squares: no estimator, the best a least-squares fit can be; one pose',
  }[solver];
  return jsJob(
    solver,
    count,
    solve,
    (errors) => `wasm SIMD from JS, ${how}; timed around the call${errors ? `; threw ${errors}` : ''}`,
  );
}

/** The marker's corners in its frame, in solveSquareMarker's (and IPPE_SQUARE's) order. */
export function markerObjectPoints(size: number): Float64Array {
  const h = size / 2;
  return Float64Array.from([-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0]);
}

// js-aruco2's coplanar POSIT (src/posit1.js: Oberkampf, DeMenthon and Davis), a CommonJS script.
interface PositPose {
  bestError: number;
  bestRotation: number[][];
  bestTranslation: number[];
  alternativeError: number;
  alternativeRotation: number[][];
  alternativeTranslation: number[];
}
type PositCtor = new (
  modelSize: number,
  focalLength: number,
) => { pose(points: { x: number; y: number }[]): PositPose };

export function loadPosit(): PositCtor | string {
  try {
    return (createRequire(import.meta.url)('js-aruco2/src/posit1.js') as { POS: { Posit: PositCtor } }).POS.Posit;
  } catch (e) {
    return `not installed (npm install -D js-aruco2): ${(e as Error).message.split('\n')[0]}`;
  }
}

/**
 * Corner pixels (u0 v0 .. u3 v3) as js-aruco2's POSIT takes them: relative to the principal
 * point, y up (x = u - cx, y = cy - v), in the same corner order (POSIT's model is the same
 * square: (-s/2, s/2, 0), (s/2, s/2, 0), (s/2, -s/2, 0), (-s/2, -s/2, 0)).
 */
export function positImagePoints(corners: ArrayLike<number>, cx: number, cy: number): { x: number; y: number }[] {
  return [0, 1, 2, 3].map((i) => ({ x: corners[2 * i] - cx, y: cy - corners[2 * i + 1] }));
}

/**
 * A POSIT pose (R' as three rows, t') in our frame, or null if it is not a finite pose.
 *
 * POSIT's camera has x right, y up, z forward: a point at p in our camera (x right, y down, z
 * forward) is at p' = F p there, F = diag(1, -1, 1), and the model points are ours. So
 * p' = F R x + F t: t = F t'. F R has determinant -1, but POSIT returns a rotation (its third
 * row is the cross product of the first two); four coplanar points (z = 0) fix only the first
 * two columns of F R, and POSIT's third column is the negated one: R' = F R G with
 * G = diag(1, 1, -1), so R = F R' G (F and G are their own inverses): row 1 negated, column 2
 * negated (R'[1][2] keeps its sign).
 */
export function positPoseToOurs(R: number[][], t: number[]): { R: Float64Array; t: Float64Array } | null {
  if (!Array.isArray(R) || R.length !== 3 || !Array.isArray(t) || t.length !== 3) return null;
  const out = new Float64Array(9);
  for (let i = 0; i < 3; ++i) {
    if (!Array.isArray(R[i]) || R[i].length !== 3) return null;
    for (let j = 0; j < 3; ++j) out[3 * i + j] = (i === 1 ? -1 : 1) * (j === 2 ? -1 : 1) * R[i][j];
  }
  const tt = Float64Array.from([t[0], -t[1], t[2]]);
  return out.every(Number.isFinite) && tt.every(Number.isFinite) ? { R: out, t: tt } : null;
}

function positJob(Posit: PositCtor, scenario: MarkerScenario, trials: Float64Array, count: number): MarkerJob {
  const { fx, cx, cy } = scenario.camera; // fx = fy: POSIT takes one focal length
  const posit = new Posit(scenario.size, fx);
  let bestInvalid = 0;
  let counting = false;
  const solve: Solve = (k) => {
    const points = positImagePoints(markerTrialView(trials, k).corners, cx, cy);
    const t0 = performance.now();
    const p = posit.pose(points);
    const us = (performance.now() - t0) * 1e3;
    // POSIT puts a branch it found invalid (behind the camera) first when the other is valid:
    // such a "best" has no rotation; the valid poses are kept in POSIT's order.
    const best = positPoseToOurs(p.bestRotation, p.bestTranslation);
    const alternative = positPoseToOurs(p.alternativeRotation, p.alternativeTranslation);
    if (!best && counting) ++bestInvalid;
    return { poses: [best, alternative].filter((x): x is { R: Float64Array; t: Float64Array } => x !== null), us };
  };
  const job = jsJob(
    'posit',
    count,
    solve,
    () =>
      'posit1.js (coplanar POSIT), centred y-up corners, poses converted ' +
      "(R = diag(1,-1,1) R' diag(1,1,-1), t = diag(1,-1,1) t'); best then alternative; timed around pose()" +
      (bestInvalid ? `; its "best" was invalid in ${bestInvalid} calls (the alternative first then)` : ''),
  );
  counting = true;
  return job;
}

interface CvMat {
  delete(): void;
  data64F: Float64Array;
}

function opencvJsJob(
  cv: OpenCv,
  scenario: MarkerScenario,
  solver: MarkerSolverName,
  trials: Float64Array,
  count: number,
): MarkerJob {
  const c = cv as OpenCv & Record<string, number>;
  const name = {
    'opencvjs-ippe-square': 'SOLVEPNP_IPPE_SQUARE',
    'opencvjs-sqpnp': 'SOLVEPNP_SQPNP',
    'opencvjs-iterative': 'SOLVEPNP_ITERATIVE',
  }[solver as string]!;
  const flag = c[name];
  if (typeof flag !== 'number') return failedJob(solver, `this opencv.js build lacks ${name}`);
  const k = scenario.camera;
  const K = cv.matFromArray(3, 3, cv.CV_64F, [k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1]);
  const dist = cv.matFromArray(4, 1, cv.CV_64F, [0, 0, 0, 0]);
  const obj = cv.matFromArray(4, 3, cv.CV_64F, markerObjectPoints(scenario.size));
  const rvec = new cv.Mat() as CvMat;
  const tvec = new cv.Mat() as CvMat;
  const R = new cv.Mat() as CvMat;
  const solve: Solve = (i) => {
    const img = cv.matFromArray(4, 2, cv.CV_64F, markerTrialView(trials, i).corners);
    let ok = false;
    const t0 = performance.now();
    try {
      ok = cv.solvePnP(obj, img, K, dist, rvec, tvec, false, flag);
    } catch {
      ok = false;
    }
    const us = (performance.now() - t0) * 1e3;
    img.delete();
    if (!ok) return { poses: [], us, error: 'no pose' };
    cv.Rodrigues(rvec, R);
    return { poses: [{ R: R.data64F.slice(0, 9), t: tvec.data64F.slice(0, 3) }], us };
  };
  const job = jsJob(
    solver,
    count,
    solve,
    (errors) =>
      `flags = ${name}, one pose (this opencv.js has no solvePnPGeneric); ` +
      `timed around the call (Mats built before)${errors ? `; ${errors}` : ''}`,
  );
  job.dispose = () => {
    for (const m of [K, dist, obj, rvec, tvec, R]) m.delete();
  };
  return job;
}

// The Python peers of one sigma: one command per round runs all of them (the first job's run).
function pythonJobs(
  server: PythonPeers | string,
  scenario: MarkerScenario,
  peers: MarkerSolverName[],
  trials: Float64Array,
  work: string,
  count: number,
  sigmaIndex: number,
): MarkerJob[] {
  if (typeof server === 'string') return peers.map((p) => failedJob(p, `the Python peers cannot run: ${server}`));
  const results = new Map(peers.map((p) => [p, new Float64Array(count * MARKER_RESULT_DOUBLES)]));
  const errors = new Map<MarkerSolverName, string>();
  const k = scenario.camera;
  return peers.map(
    (p, i): MarkerJob => ({
      solver: p,
      results: results.get(p)!,
      async run(from, to) {
        if (i !== 0 || to <= from) return;
        const file = path.join(work, `marker-${sigmaIndex}.trials`);
        const part = trials.subarray(from * MARKER_TRIAL_DOUBLES, to * MARKER_TRIAL_DOUBLES);
        writeFileSync(file, new Uint8Array(part.buffer, part.byteOffset, part.byteLength));
        const out = await server.run<{ name: MarkerSolverName; error?: string; results?: string }>({
          mode: 'marker',
          input: file,
          camera: [k.fx, k.fy, k.cx, k.cy, k.width, k.height],
          size: scenario.size,
          out_prefix: path.join(work, `marker-${sigmaIndex}`),
          solvers: peers,
          warmup: WARMUP_CALLS,
        });
        for (const r of out) {
          if (r.error || !r.results) errors.set(r.name, r.error ?? 'no output');
          else results.get(r.name)?.set(readF64(r.results), from * MARKER_RESULT_DOUBLES);
        }
      },
      failure: () => errors.get(p) ?? '',
      note: () =>
        (p === 'opencv-ippe-square' ? 'both solutions, ordered by their reprojection error' : 'one pose') +
        '; timed around the call in Python, binding included',
    }),
  );
}

export async function runMarkerBench(options: MarkerBenchOptions): Promise<MarkerBenchResult> {
  const want = (s: MarkerSolverName) => options.solvers.includes(s);
  const scenario = await createMarkerScenario();
  const lt = await init({ simd: true });
  const req = createRequire(import.meta.url);
  const versionOf = (pkg: string) => {
    try {
      return JSON.parse(readFileSync(req.resolve(`${pkg}/package.json`), 'utf8')).version as string;
    } catch {
      return undefined; // informative only
    }
  };
  const versions: Record<string, string> = {
    lambdatwist: JSON.parse(readFileSync(path.join(packageRoot, 'package.json'), 'utf8')).version,
  };
  const machine = { ...machineInfo(), loadavg_start: loadavg(), loadavg_end: [] as number[] };
  const cv = OPENCVJS.some(want) ? await loadOpenCv() : 'not requested';
  if (typeof cv !== 'string') versions['opencv.js'] = versionOf('@techstark/opencv-js') ?? '?';
  const Posit = want('posit') ? loadPosit() : 'not requested';
  if (typeof Posit !== 'string') versions['js-aruco2'] = versionOf('js-aruco2') ?? '?';
  const py = PYTHON_PEERS.filter(want);
  let server: PythonPeers | string = 'not requested'; // started in the try: stopped by its finally
  const work = mkdtempSync(path.join(tmpdir(), 'lambdatwist-bench-marker-'));
  const result: MarkerBenchResult = {
    seed: options.seed,
    trials: options.trials,
    threshold_px: MARKER_THRESHOLD,
    scenario: {
      camera: scenario.camera,
      size: scenario.size,
      min_distance: scenario.minDistance,
      max_distance: scenario.maxDistance,
      max_tilt_deg: scenario.maxTiltDeg,
      flip_deg: scenario.flipDeg,
    },
    machine,
    versions,
    sigmas: [],
    targets: [],
  };
  try {
    if (py.length) server = await PythonPeers.open(options.progress);
    if (typeof server !== 'string')
      Object.assign(versions, { python: server.versions.python, opencv: server.versions.opencv });
    const count = options.trials;
    for (const [si, sigma] of scenario.sigmas.entries()) {
      const trials = scenario.generate(options.seed, sigma, 0, count);
      const jobs: MarkerJob[] = [];
      for (const s of LT_ROWS) if (want(s)) jobs.push(ltJob(lt, scenario, s, trials, count));
      if (want('posit'))
        jobs.push(typeof Posit === 'string' ? failedJob('posit', Posit) : positJob(Posit, scenario, trials, count));
      for (const s of OPENCVJS.filter(want))
        jobs.push(typeof cv === 'string' ? failedJob(s, cv) : opencvJsJob(cv, scenario, s, trials, count));
      if (py.length) jobs.push(...pythonJobs(server, scenario, py, trials, work, count, si));
      for (let r = 0; r < ROUNDS; ++r) {
        options.progress?.(
          `marker, sigma ${sigma} px: round ${r + 1} of ${ROUNDS}`,
          si * ROUNDS + r,
          scenario.sigmas.length * ROUNDS,
        );
        for (const j of jobs) await j.run(Math.floor((r * count) / ROUNDS), Math.floor(((r + 1) * count) / ROUNDS));
      }
      const scored = new Map<MarkerSolverName, Float64Array>();
      const rows = jobs.map((j): MarkerRow => {
        j.dispose?.();
        const why = j.failure();
        if (why) return { name: MARKER_LABELS[j.solver], solver: j.solver, trials: count, note: why };
        const { report, perTrial } = scenario.score(trials, j.results);
        scored.set(j.solver, perTrial);
        return { name: MARKER_LABELS[j.solver], solver: j.solver, ...report, note: j.note() };
      });
      // estimateAbsolutePose's NO_MODEL where solveP4P's pose fits all four corners.
      const ransac = jobs.find((j) => j.solver === 'lt-ransac' && scored.has('lt-ransac'));
      const p4p = scored.get('lt-p4p');
      const ransacRow = rows.find((row) => row.solver === 'lt-ransac' && row.flip_rate !== undefined);
      if (ransac?.noModel && ransacRow) {
        ransacRow.no_model = ransac.noModel.reduce((a, b) => a + b, 0);
        if (p4p) {
          let fits = 0;
          for (let k = 0; k < count; ++k)
            fits += ransac.noModel[k] && p4p[MARKER_SCORE_VALUES * k + 3] <= MARKER_THRESHOLD ? 1 : 0;
          ransacRow.no_model_p4p_fits = fits;
        }
      }
      rows.sort((a, b) => MARKER_SOLVERS.indexOf(a.solver) - MARKER_SOLVERS.indexOf(b.solver));
      for (const row of rows) options.onRow?.(sigma, row);
      result.sigmas.push({ sigma, rows });
    }
  } finally {
    closeBench(server, work, lt, scenario);
  }
  machine.loadavg_end = loadavg();
  result.targets = markerTargets(result.sigmas);
  return result;
}

const pct = (v: number | undefined) => (v === undefined ? '-' : `${(100 * v).toFixed(2)}%`);

/**
 * The issue's figures for lambdatwist, at every sigma: solveSquareMarker's flip rate no higher
 * than any peer's; estimateAbsolutePose never NO_MODEL where solveP4P's pose fits the four
 * corners within the threshold, and its median time at most 2x solveP4P's; solveSquareMarker at
 * most 10 us per call and at least 5x faster than js-aruco2's POSIT; and at sigma = 1 px one of
 * solveSquareMarker's two poses within 5 deg of the truth in at least 99.5 % of the trials.
 */
export function markerTargets(sigmas: MarkerSigmaResult[]): MarkerTarget[] {
  const out: MarkerTarget[] = [];
  for (const s of sigmas) {
    const row = (solver: MarkerSolverName) => s.rows.find((r) => r.solver === solver && r.flip_rate !== undefined);
    const add = (target: string, value: string, met: boolean | null) =>
      out.push({ sigma: s.sigma, target, value, met });
    const sq = row('lt-square');
    const p4p = row('lt-p4p');
    const ransac = row('lt-ransac');
    const posit = row('posit');
    const peers = MARKER_PEERS.map(row).filter((r): r is MarkerRow => r !== undefined);
    const lowest = peers.reduce<MarkerRow | undefined>(
      (a, r) => (!a || r.flip_rate! < a.flip_rate! ? r : a),
      undefined,
    );
    const ran = peers.length < MARKER_PEERS.length ? ` (${peers.length} of ${MARKER_PEERS.length} peers ran)` : '';
    add(
      "solveSquareMarker flip rate <= every peer's",
      `${pct(sq?.flip_rate)} vs lowest peer ${pct(lowest?.flip_rate)} (${lowest?.name ?? '-'})${ran}`,
      sq && lowest ? peers.every((r) => sq.flip_rate! <= r.flip_rate!) : null,
    );
    if (s.sigma === 1) {
      const bound = row('bound-truth-lm');
      const ceiling = bound ? `; least squares from the true pose: ${pct(bound.within_rate)} within 5°` : '';
      add(
        'solveSquareMarker: one of its poses within 5° in >= 99.5 %',
        `${pct(sq?.within_rate)}${ceiling}`,
        sq ? sq.within_rate! >= 0.995 : null,
      );
    }
    add(
      `estimateAbsolutePose: no NO_MODEL where solveP4P fits all 4 corners within ${MARKER_THRESHOLD} px`,
      `${ransac?.no_model_p4p_fits ?? '-'} (of ${ransac?.no_model ?? '-'} NO_MODEL)`,
      ransac?.no_model_p4p_fits === undefined ? null : ransac.no_model_p4p_fits === 0,
    );
    add(
      "estimateAbsolutePose median µs <= 2x solveP4P's",
      `${num(ransac?.median_us, 1)} vs ${num(p4p?.median_us, 1)}`,
      ransac && p4p ? ransac.median_us! <= 2 * p4p.median_us! : null,
    );
    add('solveSquareMarker median µs <= 10', num(sq?.median_us, 1), sq ? sq.median_us! <= 10 : null);
    add(
      'solveSquareMarker >= 5x faster than js-aruco2 POSIT (median µs)',
      `${num(sq?.median_us, 1)} vs ${num(posit?.median_us, 1)}`,
      sq && posit ? 5 * sq.median_us! <= posit.median_us! : null,
    );
  }
  return out;
}

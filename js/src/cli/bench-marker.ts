// lambdatwist bench-marker: the square-marker scenario (one marker's four noisy corners, seen by
// an HD web-AR camera) for lambdatwist's solveSquareMarker, solveP4P and estimateAbsolutePose
// (wasm SIMD, from JS) and their peers (js-aruco2's POSIT; opencv.js and PyPI OpenCV solvePnP
// with IPPE_SQUARE, SQPNP and ITERATIVE), at sigma = 0, 0.3 and 1 px, every pose scored by the
// core's marker scorer. A group of the harness is a sigma; a round solves a fifth of the trials.
import { createRequire } from 'node:module';
import path from 'node:path';
import {
  createMarkerScenario,
  markerTrialView,
  writeMarkerResult,
  type MarkerReport,
  type MarkerScenario,
} from '../eval/marker-scenario.js';
import { MARKER_RESULT, MARKER_SCORE, MARKER_TRIAL } from '../abi.js';
import type { PoseInput } from '../pose.js';
import type { LambdaTwist } from '../solver.js';
import { num, pct, ROT_P50, ROT_P90, timeColumns, type Column } from './harness/format.js';
import { callJob, errorCounts, noJob, timedCall, type Job } from './harness/harness.js';
import { cameraMats, deleteMats, type OpenCv } from './harness/opencvjs.js';
import { pythonTrialJob, type PythonPeers } from './harness/python.js';
import { BenchSession, packageVersion } from './harness/session.js';
import { runTrialGroups, trialBench, trialRow, type TrialBenchOptions, type TrialRow } from './harness/trial-bench.js';
import { groupComparisons, sigmaGroups, sigmaName, versus, type TrialResult } from './harness/trial-report.js';

/** estimateAbsolutePose's inlier threshold on the four corners (px). */
export const MARKER_THRESHOLD = 4;
// Untimed calls per row before the timed ones (the calls take microseconds: the JIT wants more
// than the PnP rows' 20).
const WARMUP_CALLS = 2000;
// Trials per sigma (every row runs all of them): by default, and with --full.
const TRIALS = { default: 2500, full: 50_000 };

/** The rows' estimators by solver name, in the order of the tables' rows. */
export const MARKER_LABELS = {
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
export type MarkerSolverName = keyof typeof MARKER_LABELS;

const PYTHON_PEERS: readonly MarkerSolverName[] = ['opencv-ippe-square', 'opencv-sqpnp', 'opencv-iterative'];
const OPENCVJS: readonly MarkerSolverName[] = ['opencvjs-ippe-square', 'opencvjs-sqpnp', 'opencvjs-iterative'];
/** The rows that are not lambdatwist's (the bound row is no estimator: it starts from the truth). */
export const MARKER_PEERS: readonly MarkerSolverName[] = (Object.keys(MARKER_LABELS) as MarkerSolverName[]).filter(
  (s) => !s.startsWith('lt-') && s !== 'bound-truth-lm',
);

export interface MarkerRow extends Partial<MarkerReport>, TrialRow<MarkerSolverName> {
  trials: number;
  /** lt-ransac: calls that threw NO_MODEL ... */
  no_model?: number;
  /** ... and those of them in which solveP4P's pose has all four corners within the threshold. */
  no_model_p4p_fits?: number;
}

export interface MarkerSigmaResult {
  sigma: number;
  rows: MarkerRow[];
}

/** Its comparisons: lambdatwist's figures against its peers' and the bound's, per sigma. */
export interface MarkerBenchResult extends TrialResult {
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
  sigmas: MarkerSigmaResult[];
}

type PoseRt = { R: ArrayLike<number>; t: ArrayLike<number> };

/** What every row of one sigma shares: the scenario, the sigma's trials and their count. */
interface Sigma {
  scenario: MarkerScenario;
  sigma: number;
  trials: Float64Array;
  count: number;
}

/** A row's job; those solved in this process keep their per-trial scores for the group's last look. */
interface MarkerJob extends Job<MarkerRow> {
  solver?: MarkerSolverName;
  perTrial?: Float64Array;
  /** lt-ransac: 1 where the call threw NO_MODEL. */
  noModel?: Uint8Array;
}

const label = (g: Sigma, what: string) => `${sigmaName(g)}: ${what}`;

const failedRow = (g: Sigma, solver: MarkerSolverName, why: string): MarkerRow =>
  trialRow(MARKER_LABELS, solver, { trials: g.count }, why);

// A row ran where it has a flip rate.
const ran = (row: MarkerRow) => row.flip_rate !== undefined;

const failedJob = (g: Sigma, solver: MarkerSolverName, why: string): MarkerJob =>
  noJob(label(g, MARKER_LABELS[solver]), () => [failedRow(g, solver, why)]);

// A row that ran: its results through the core's scorer.
function scored(
  g: Sigma,
  solver: MarkerSolverName,
  results: Float64Array,
  note: string,
): { row: MarkerRow; perTrial: Float64Array } {
  const { report, perTrial } = g.scenario.score(g.trials, results);
  return { row: trialRow(MARKER_LABELS, solver, report, note), perTrial };
}

/** One call: the poses (first = the estimator's choice), its time, and the error code if it threw. */
type Solve = (k: number) => { poses: PoseRt[]; us: number; error?: string };

// A row solved in this process: warm-up calls, then each trial once, timed inside `solve`.
function jsJob(
  g: Sigma,
  solver: MarkerSolverName,
  solve: Solve,
  note: (errors: string) => string,
  dispose?: () => void,
): MarkerJob {
  const results = new Float64Array(g.count * MARKER_RESULT.doubles);
  const errors = errorCounts();
  const noModel = solver === 'lt-ransac' ? new Uint8Array(g.count) : undefined;
  const call = (k: number) => {
    const r = solve(k);
    writeMarkerResult(results, k, r.poses, r.us);
    if (r.error) errors.add(r.error);
    if (noModel) noModel[k] = r.error === 'NO_MODEL' ? 1 : 0;
  };
  const job: MarkerJob = callJob({
    label: label(g, MARKER_LABELS[solver]),
    count: g.count,
    warmup: WARMUP_CALLS,
    call,
    reset: errors.clear,
    finish: () => {
      dispose?.();
      const { row, perTrial } = scored(g, solver, results, note(errors.text()));
      job.perTrial = perTrial;
      return [row];
    },
  });
  job.solver = solver;
  job.noModel = noModel;
  return job;
}

// Calls a lambdatwist method; its LambdaTwistError becomes the result's error code.
function ltCall(call: () => PoseRt[]): { poses: PoseRt[]; us: number; error?: string } {
  const r = timedCall(call);
  return { poses: r.value ?? [], us: r.ms * 1e3, error: r.error };
}

// The rows solved by this package's own calls (the bound row too: refinePose from the truth).
const LT_ROWS = ['lt-square', 'lt-p4p', 'lt-ransac', 'bound-truth-lm'] as const;

function ltJob(lt: LambdaTwist, g: Sigma, solver: (typeof LT_ROWS)[number]): MarkerJob {
  const { fx, fy, cx, cy } = g.scenario.camera;
  const camera = { fx, fy, cx, cy };
  const size = g.scenario.size;
  const object = markerObjectPoints(size);
  const views = Array.from({ length: g.count }, (_, k) => markerTrialView(g.trials, k));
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
    g,
    solver,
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

function positJob(Posit: PositCtor, g: Sigma): MarkerJob {
  const { fx, cx, cy } = g.scenario.camera; // fx = fy: POSIT takes one focal length
  const posit = new Posit(g.scenario.size, fx);
  let bestInvalid = 0;
  let counting = false;
  const solve: Solve = (k) => {
    const points = positImagePoints(markerTrialView(g.trials, k).corners, cx, cy);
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
    g,
    'posit',
    solve,
    () =>
      'posit1.js (coplanar POSIT), centred y-up corners, poses converted ' +
      "(R = diag(1,-1,1) R' diag(1,1,-1), t = diag(1,-1,1) t'); best then alternative; timed around pose()" +
      (bestInvalid ? `; its "best" was invalid in ${bestInvalid} calls (the alternative first then)` : ''),
  );
  counting = true; // from here on, the timed calls
  return job;
}

function opencvJsJob(cv: OpenCv, g: Sigma, solver: MarkerSolverName): MarkerJob {
  const c = cv as OpenCv & Record<string, number>;
  const name = {
    'opencvjs-ippe-square': 'SOLVEPNP_IPPE_SQUARE',
    'opencvjs-sqpnp': 'SOLVEPNP_SQPNP',
    'opencvjs-iterative': 'SOLVEPNP_ITERATIVE',
  }[solver as string]!;
  const flag = c[name];
  if (typeof flag !== 'number') return failedJob(g, solver, `this opencv.js build lacks ${name}`);
  const k = g.scenario.camera;
  const mats = [
    ...cameraMats(cv, k.fx, k.fy, k.cx, k.cy),
    cv.matFromArray(4, 3, cv.CV_64F, markerObjectPoints(g.scenario.size)),
    new cv.Mat(),
    new cv.Mat(),
    new cv.Mat(),
  ];
  const [K, dist, obj, rvec, tvec, R] = mats;
  const solve: Solve = (i) => {
    const img = cv.matFromArray(4, 2, cv.CV_64F, markerTrialView(g.trials, i).corners);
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
  return jsJob(
    g,
    solver,
    solve,
    (errors) =>
      `flags = ${name}, one pose (this opencv.js has no solvePnPGeneric); ` +
      `timed around the call (Mats built before)${errors ? `; ${errors}` : ''}`,
    () => deleteMats(mats),
  );
}

/**
 * bench/pnp_peers.py's marker mode as a pythonTrialJob runs it (trials in the marker_trial layout,
 * results in marker_result's), for a camera, a marker size and the untimed calls per peer.
 */
export function markerPeersSpec(k: MarkerScenario['camera'], size: number, warmup: number) {
  return {
    trialDoubles: MARKER_TRIAL.doubles,
    outputDoubles: MARKER_RESULT.doubles,
    output: 'results' as const,
    command: (input: string, outPrefix: string) => ({
      mode: 'marker',
      input,
      camera: [k.fx, k.fy, k.cx, k.cy, k.width, k.height],
      size,
      out_prefix: outPrefix,
      warmup,
    }),
  };
}

// The Python peers of one sigma: one command per round runs all of them.
function pythonJob(server: PythonPeers | string, g: Sigma, peers: MarkerSolverName[], file: string): MarkerJob {
  return pythonTrialJob({
    label: label(g, 'Python peers'),
    server,
    peers,
    count: g.count,
    trials: g.trials,
    file,
    ...markerPeersSpec(g.scenario.camera, g.scenario.size, WARMUP_CALLS),
    row: (peer, out) => {
      const note =
        (peer === 'opencv-ippe-square' ? 'both solutions, ordered by their reprojection error' : 'one pose') +
        '; timed around the call in Python, binding included';
      return scored(g, peer, out, note).row;
    },
    failed: (peer, why) => failedRow(g, peer, why),
  });
}

// estimateAbsolutePose's NO_MODEL calls, and those where solveP4P's pose fits all four corners.
function countNoModel(rows: MarkerRow[], jobs: MarkerJob[], count: number): void {
  const ransac = jobs.find((j) => j.solver === 'lt-ransac' && j.perTrial);
  const p4p = jobs.find((j) => j.solver === 'lt-p4p')?.perTrial;
  const ransacRow = rows.find((row) => row.solver === 'lt-ransac' && ran(row));
  if (!ransac?.noModel || !ransacRow) return;
  ransacRow.no_model = ransac.noModel.reduce((a, b) => a + b, 0);
  if (!p4p) return;
  let fits = 0;
  for (let k = 0; k < count; ++k)
    fits += ransac.noModel[k] && p4p[MARKER_SCORE.doubles * k + 3] <= MARKER_THRESHOLD ? 1 : 0;
  ransacRow.no_model_p4p_fits = fits;
}

export async function runMarkerBench(o: TrialBenchOptions<MarkerSolverName, MarkerRow>): Promise<MarkerBenchResult> {
  return BenchSession.trials('bench-marker', o, createMarkerScenario, async ({ session, scenario, lt, want }) => {
    const cv = await session.opencvIf(OPENCVJS.some(want));
    const Posit = want('posit') ? loadPosit() : 'not requested';
    if (typeof Posit !== 'string') session.versions['js-aruco2'] = packageVersion('js-aruco2') ?? '?';
    const py = PYTHON_PEERS.filter(want);
    const server = await session.pythonPeersIf(py.length > 0);
    const count = o.trials;
    const sigmas = scenario.sigmas.map((sigma) => ({ sigma, count, scenario }));
    const groups = await runTrialGroups(sigmas, o, {
      order: Object.keys(MARKER_LABELS),
      name: sigmaName,
      jobs: (s, si) => {
        const g: Sigma = { ...s, trials: scenario.generate(o.seed, s.sigma, 0, count) };
        const jobs: MarkerJob[] = [];
        for (const solver of LT_ROWS) if (want(solver)) jobs.push(ltJob(lt, g, solver));
        if (want('posit')) jobs.push(typeof Posit === 'string' ? failedJob(g, 'posit', Posit) : positJob(Posit, g));
        for (const solver of OPENCVJS.filter(want))
          jobs.push(typeof cv === 'string' ? failedJob(g, solver, cv) : opencvJsJob(cv, g, solver));
        if (py.length) jobs.push(pythonJob(server, g, py, path.join(session.work, `marker-${si}`)));
        return jobs;
      },
      finished: (_, rows, jobs) => countNoModel(rows, jobs, count),
    });
    const head = {
      seed: o.seed,
      trials: o.trials,
      threshold_px: MARKER_THRESHOLD,
      scenario: {
        camera: scenario.camera,
        size: scenario.size,
        min_distance: scenario.minDistance,
        max_distance: scenario.maxDistance,
        max_tilt_deg: scenario.maxTiltDeg,
        flip_deg: scenario.flipDeg,
      },
    };
    const results = sigmas.map((s, i) => ({ sigma: s.sigma, rows: groups[i] }));
    return session.result(head, { sigmas: results }, (r) => markerComparisons(r.sigmas));
  });
}

/**
 * lambdatwist against its peers and the bound at every sigma: solveSquareMarker's flip rate
 * against the lowest of the peers'; how often one of its poses is within 5 deg against least
 * squares from the true pose (what any least-squares estimator can reach); its median time
 * against js-aruco2's POSIT (the marker pose a web page has besides this one);
 * estimateAbsolutePose's median time against solveP4P's on the same four corners, and its
 * NO_MODEL calls (with those where solveP4P's pose fits all four corners).
 */
export function markerComparisons(sigmas: MarkerSigmaResult[]) {
  return groupComparisons(sigmas, sigmaName, ran, (add, row) => {
    const sq = row('lt-square');
    const p4p = row('lt-p4p');
    const ransac = row('lt-ransac');
    const peers = MARKER_PEERS.map(row).filter((r): r is MarkerRow => r !== undefined);
    const lowest = peers.reduce<MarkerRow | undefined>(
      (a, r) => (!a || r.flip_rate! < a.flip_rate! ? r : a),
      undefined,
    );
    const peersRan = peers.length < MARKER_PEERS.length ? `, ${peers.length} of ${MARKER_PEERS.length} peers ran` : '';
    const rate = (v: number | null) => pct(v, 2);
    const us = (v: number | null) => num(v, 1);
    const flips = versus(sq?.flip_rate, lowest?.flip_rate, rate);
    add("solveSquareMarker's flip rate vs the lowest peer's", flips && `${flips} (${lowest!.name}${peersRan})`);
    add(
      'one of its poses within 5° vs least squares from the true pose',
      versus(sq?.within_rate, row('bound-truth-lm')?.within_rate, rate),
    );
    add('solveSquareMarker median µs vs js-aruco2 POSIT', versus(sq?.median_us, row('posit')?.median_us, us, '', true));
    add('estimateAbsolutePose median µs vs solveP4P', versus(ransac?.median_us, p4p?.median_us, us, '', true));
    if (ransac?.no_model !== undefined)
      add(
        'estimateAbsolutePose NO_MODEL calls',
        `${ransac.no_model} (where solveP4P's pose fits all 4 corners within ${MARKER_THRESHOLD} px: ${ransac.no_model_p4p_fits ?? '-'})`,
      );
  });
}

const COLUMNS: Column<MarkerRow>[] = [
  ['flip', (r) => pct(r.flip_rate, 2)],
  ['1 of 2 ≤5°', (r) => pct(r.within_rate, 2)],
  ['no pose', (r) => pct(r.failure_rate, 2)],
  ROT_P50,
  ROT_P90,
  ['pos p50', (r) => pct(r.median_pos_rel, 3)],
  ...timeColumns('us', 1),
];

function header(r: MarkerBenchResult): string {
  const s = r.scenario;
  return (
    `Square-marker bench: ${r.trials} trials per sigma, seed ${r.seed}; camera ${s.camera.width}x${s.camera.height}, ` +
    `fx = fy = ${s.camera.fx.toFixed(1)} (60° horizontal FOV); marker ${s.size} m at ${s.min_distance}-${s.max_distance} m, tilt 0-${s.max_tilt_deg}°, ` +
    `anywhere in the image; flip: first pose > ${s.flip_deg}° off in rotation; 1 of 2: either returned pose within ${s.flip_deg}°; ` +
    "rot: first pose; pos: first pose's position error / distance; µs per call, timed around the call (failures count as infinite errors)"
  );
}

/** lambdatwist bench-marker, and the third table of lambdatwist bench. */
export const markerBench = trialBench({
  command: 'bench-marker',
  key: 'marker',
  title: 'marker',
  usage:
    "one square marker's four corners at sigma 0, 0.3 and 1 px, N trials each " +
    `(default ${TRIALS.default};\n--full ${TRIALS.full}; seed 1)`,
  labels: MARKER_LABELS,
  trials: TRIALS,
  run: runMarkerBench,
  // The text and the report section: a table per sigma, the comparisons, the rows' notes, a bar
  // chart of the flip rate per sigma (one bar per estimator).
  report: (r) => ({
    title: 'Square-marker bench',
    header: header(r),
    groups: sigmaGroups(r.sigmas),
    columns: COLUMNS,
    minWidth: 9,
    width: 10,
    comparisons: 'lambdatwist against its peers and the bound (its figure first)',
    notes: true,
    charts: [
      {
        id: 'markerFlip',
        caption: `flip rate (first pose &gt; ${r.scenario.flip_deg}° off) per sigma, ${r.trials} trials each`,
        axis: 'flip rate',
        value: (row) => row.flip_rate,
      },
    ],
  }),
  ran,
  summary: (row) =>
    `flip ${(100 * row.flip_rate!).toFixed(2)}%, 1 of 2 within 5° ${(100 * row.within_rate!).toFixed(2)}%, ${row.median_us!.toFixed(1)} µs`,
});

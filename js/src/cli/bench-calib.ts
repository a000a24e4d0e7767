// lambdatwist bench-calib: the calibration scenario's problems (webcam-like cameras with radial
// distortion, a square marker's corners or a 9 x 6 chessboard seen in several tilted views, sigma
// 0.3 and 1 px) for lt.calibrateCamera, cv2.calibrateCamera with three models (Python) and
// opencv.js calibrateCameraExtended, every camera scored by the core's calibration scorer. A group
// of the harness is a case; a round runs a fifth of its problems.
import path from 'node:path';
import {
  calibProblemView,
  createCalibScenario,
  writeCalibEstimate,
  type CalibCase,
  type CalibProblemView,
  type CalibReport,
  type CalibScenario,
} from '../eval/calib-scenario.js';
import { CALIB_ESTIMATE } from '../abi.js';
import type { LambdaTwist } from '../solver.js';
import { num, pct, type Column } from './harness/format.js';
import { callJob, errorCounts, noJob, timedCall, type Job } from './harness/harness.js';
import { deleteMats, type CvMat, type OpenCv } from './harness/opencvjs.js';
import { pythonTrialJob, type PythonPeers } from './harness/python.js';
import { BenchSession } from './harness/session.js';
import { runTrialGroups, trialBench, trialRow, type TrialBenchOptions, type TrialRow } from './harness/trial-bench.js';
import { groupComparisons, versus, type TrialResult } from './harness/trial-report.js';

// Untimed calibrations per row before the timed ones (at most 0.5 s).
const WARMUP_CALLS = 5;
// Problems per case: by default, and with --full.
const PROBLEMS = { default: 50, full: 500 };
// float64 per problem of the Python peers' estimates (calib-score's layout: ok, camera, ms).
const PYTHON_ESTIMATE_DOUBLES = 11;

/** The rows' estimators by solver name, in the order of the tables' rows. */
export const CALIB_LABELS = {
  'lt-calibrate': 'lambdatwist calibrateCamera',
  'opencv-default': 'OpenCV calibrateCamera default (Python)',
  'opencv-k1k2': 'OpenCV calibrateCamera square px, k1 k2 (Python)',
  'opencv-centre': 'OpenCV calibrateCamera k1 k2, centre fixed (Python)',
  'opencvjs-k1k2': 'opencv.js calibrateCameraExtended square px, k1 k2',
};
export type CalibSolverName = keyof typeof CALIB_LABELS;

const PYTHON_PEERS: readonly CalibSolverName[] = ['opencv-default', 'opencv-k1k2', 'opencv-centre'];
const OPENCV_ROWS: readonly CalibSolverName[] = [...PYTHON_PEERS, 'opencvjs-k1k2'];

export interface CalibRow extends Partial<CalibReport>, TrialRow<CalibSolverName> {}

export interface CalibCaseResult extends CalibCase {
  rows: CalibRow[];
}

/** Its comparisons: lambdatwist's figures against the best OpenCV row's, per case. */
export interface CalibBenchResult extends TrialResult {
  /** Problems per case. */
  problems: number;
  scenario: { width: number; height: number; fail_px: number };
  cases: CalibCaseResult[];
}

/** What every row of one case shares: the scenario, the case and its problems. */
interface Group {
  scenario: CalibScenario;
  c: CalibCase;
  count: number;
  doubles: number;
  problems: Float64Array;
}

type CalibJob = Job<CalibRow>;

export const caseName = (c: CalibCase) =>
  `${c.target === 'marker' ? 'marker (4 corners)' : 'chessboard 9x6'}, ${c.views} views, sigma ${c.sigma} px`;

const label = (g: Group, what: string) => `${caseName(g.c)}: ${what}`;

const failedRow = (solver: CalibSolverName, why: string): CalibRow => trialRow(CALIB_LABELS, solver, {}, why);

// A row ran where it has a ray error.
const ran = (row: CalibRow) => row.median_ray_px !== undefined;

// A row that ran: its estimates through the core's scorer; within_2sd only where the estimator
// states the focal's deviation.
function scored(g: Group, solver: CalibSolverName, estimates: Float64Array, note: string, sd: boolean): CalibRow {
  const { report } = g.scenario.score(g.c, g.problems, estimates);
  const row: CalibRow = trialRow(CALIB_LABELS, solver, report, note);
  if (!sd) delete row.within_2sd;
  return row;
}

// lt.calibrateCamera (wasm SIMD, from JS), default options, timed around the call.
function ltJob(lt: LambdaTwist, g: Group): CalibJob {
  const est = new Float64Array(g.count * CALIB_ESTIMATE.doubles);
  const errors = errorCounts();
  const views = Array.from({ length: g.count }, (_, k) => calibProblemView(g.problems, k, g.doubles));
  const call = (k: number) => {
    const p = views[k];
    const r = timedCall(() => lt.calibrateCamera(p.views, { width: p.width, height: p.height }));
    if (r.error) errors.add(r.error);
    const c = r.value?.camera;
    const camera = c ? [c.fx, c.fy, c.cx, c.cy, c.k1, c.k2, c.p1, c.p2, c.k3] : null;
    writeCalibEstimate(est, k, camera, r.ms, r.value?.stddev.fx);
  };
  return callJob({
    label: label(g, 'lambdatwist'),
    count: g.count,
    warmup: WARMUP_CALLS,
    call,
    reset: errors.clear,
    finish: () => {
      const threw = errors.text();
      const note = `lt.calibrateCamera (wasm SIMD, from JS), default options (square pixels, free principal point with its prior, k1 k2); timed around the call${threw ? `; threw ${threw}` : ''}`;
      return [scored(g, 'lt-calibrate', est, note, true)];
    },
  });
}

/** opencv.js's calibrateCameraExtended with cv2's k1k2 flags on one problem: the camera (9) and fx's deviation, or null. */
export function opencvJsCalibrate(cv: OpenCv, p: CalibProblemView): { camera: number[]; focalSd: number } | null {
  const mats: { delete(): void }[] = [];
  const keep = <T extends { delete(): void }>(m: T) => {
    mats.push(m);
    return m;
  };
  try {
    const objects = keep(new cv.MatVector());
    const images = keep(new cv.MatVector());
    for (const v of p.views) {
      const n = v.points.length / 3;
      // MatVector.push_back copies: the Mats are deleted with the rest.
      objects.push_back(keep(cv.matFromArray(n, 1, cv.CV_32FC3, v.points)));
      images.push_back(keep(cv.matFromArray(n, 1, cv.CV_32FC2, v.pixels)));
    }
    const K = keep(cv.matFromArray(3, 3, cv.CV_64F, [1, 0, 0, 0, 1, 0, 0, 0, 1]));
    const D = keep(cv.matFromArray(5, 1, cv.CV_64F, [0, 0, 0, 0, 0]));
    const out: CvMat[] = [new cv.Mat(), new cv.Mat(), new cv.Mat()].map(keep);
    const [rvecs, tvecs] = [keep(new cv.MatVector()), keep(new cv.MatVector())];
    const flags = cv.CALIB_FIX_ASPECT_RATIO | cv.CALIB_ZERO_TANGENT_DIST | cv.CALIB_FIX_K3;
    // OpenCV's default criteria (30 iterations, epsilon DBL_EPSILON), as cv2's call gets.
    const criteria = new cv.TermCriteria(cv.TermCriteria_COUNT + cv.TermCriteria_EPS, 30, Number.EPSILON);
    const size = new cv.Size(p.width, p.height);
    cv.calibrateCameraExtended(objects, images, size, K, D, rvecs, tvecs, out[0], out[1], out[2], flags, criteria);
    const k = K.data64F;
    const d = D.data64F;
    // With the aspect ratio fixed OpenCV states fy's deviation and 0 for fx (= fy times the ratio).
    const sd = out[0].data64F;
    return { camera: [k[0], k[4], k[2], k[5], d[0], d[1], d[2], d[3], d[4] ?? 0], focalSd: Math.max(sd[0], sd[1]) };
  } catch {
    return null;
  } finally {
    deleteMats(mats as CvMat[]);
  }
}

// opencv.js on every problem, timed around calibrateCameraExtended with its Mats' setup.
function opencvJsJob(cv: OpenCv | string, g: Group): CalibJob {
  const solver: CalibSolverName = 'opencvjs-k1k2';
  if (typeof cv === 'string') return noJob(label(g, 'opencv.js'), () => [failedRow(solver, `opencv.js ${cv}`)]);
  const est = new Float64Array(g.count * CALIB_ESTIMATE.doubles);
  const views = Array.from({ length: g.count }, (_, k) => calibProblemView(g.problems, k, g.doubles));
  let failed = 0;
  const call = (k: number) => {
    const t0 = performance.now();
    const r = opencvJsCalibrate(cv, views[k]);
    const ms = performance.now() - t0;
    if (!r) ++failed;
    writeCalibEstimate(est, k, r?.camera ?? null, ms, r?.focalSd);
  };
  return callJob({
    label: label(g, 'opencv.js'),
    count: g.count,
    warmup: WARMUP_CALLS,
    call,
    reset: () => {
      failed = 0;
    },
    finish: () => [
      scored(
        g,
        solver,
        est,
        'the same flags as cv2 k1k2 (CALIB_FIX_ASPECT_RATIO | CALIB_ZERO_TANGENT_DIST | CALIB_FIX_K3), float32 points; ' +
          `timed around the call with its Mats' setup${failed ? `; threw on ${failed}` : ''}`,
        true,
      ),
    ],
  });
}

// The Python peers of one case: cv2.calibrateCamera with each model, one bench/pnp_peers.py
// --serve command per round on the problems as calib-generate writes them.
function pythonJob(server: PythonPeers | string, g: Group, peers: CalibSolverName[], file: string): CalibJob {
  return pythonTrialJob({
    label: label(g, 'Python peers'),
    server,
    peers,
    count: g.count,
    trials: g.problems,
    trialDoubles: g.doubles,
    outputDoubles: PYTHON_ESTIMATE_DOUBLES,
    file,
    output: 'estimates',
    command: (input, outPrefix) => ({ mode: 'calib', input, out_prefix: outPrefix, warmup: WARMUP_CALLS }),
    row: (peer, out) => {
      const est = new Float64Array(g.count * CALIB_ESTIMATE.doubles);
      for (let k = 0; k < g.count; ++k) {
        const e = out.subarray(k * PYTHON_ESTIMATE_DOUBLES, (k + 1) * PYTHON_ESTIMATE_DOUBLES);
        writeCalibEstimate(est, k, e[0] ? e.subarray(1, 10) : null, e[10]);
      }
      return scored(
        g,
        peer,
        est,
        'bench/calib_peers.py: float32 points, the identity as the initial camera; timed around the call in Python, binding included',
        false,
      );
    },
    failed: failedRow,
  });
}

export async function runCalibBench(o: TrialBenchOptions<CalibSolverName, CalibRow>): Promise<CalibBenchResult> {
  return BenchSession.trials('bench-calib', o, createCalibScenario, async ({ session, scenario, lt, want }) => {
    const python = PYTHON_PEERS.filter(want);
    const server = await session.pythonPeersIf(python.length > 0);
    const cv = await session.opencvIf(want('opencvjs-k1k2'));
    const count = o.trials;
    const groups = await runTrialGroups(scenario.cases, o, {
      order: Object.keys(CALIB_LABELS),
      name: caseName,
      jobs: (c, ci) => {
        const g: Group = {
          scenario,
          c,
          count,
          doubles: scenario.problemDoubles(c),
          problems: scenario.generate(c, o.seed, 0, count),
        };
        const jobs: CalibJob[] = [];
        if (want('lt-calibrate')) jobs.push(ltJob(lt, g));
        if (python.length) jobs.push(pythonJob(server, g, python, path.join(session.work, `calib-${ci}`)));
        if (want('opencvjs-k1k2')) jobs.push(opencvJsJob(cv, g));
        return jobs;
      },
    });
    const head = {
      seed: o.seed,
      problems: count,
      scenario: { width: scenario.width, height: scenario.height, fail_px: scenario.failPx },
    };
    const cases = scenario.cases.map((c, i) => ({ ...c, rows: groups[i] }));
    return session.result(head, { cases }, (r) => calibComparisons(r.cases));
  });
}

/**
 * lambdatwist against the OpenCV rows of every case: its median ray error against the best
 * OpenCV row's (the lowest median ray error), its failures against the fewest of any OpenCV row,
 * its median ms against the best row's.
 */
export function calibComparisons(cases: CalibCaseResult[]) {
  return groupComparisons(cases, caseName, ran, (add, row) => {
    const lt = row('lt-calibrate');
    const cv = OPENCV_ROWS.map(row).filter((r): r is CalibRow => r !== undefined);
    if (!lt || !cv.length) return;
    const ray = (r: CalibRow) => r.median_ray_px ?? Number.POSITIVE_INFINITY;
    const best = cv.reduce((a, b) => (ray(b) < ray(a) ? b : a));
    const fewest = cv.reduce((a, b) => (b.failures! < a.failures! ? b : a));
    add(
      `median ray error vs the best OpenCV row (${best.name})`,
      versus(lt.median_ray_px, best.median_ray_px, (v) => num(v, 2), ' px'),
    );
    add(
      `failures vs the fewest of an OpenCV row (${fewest.name})`,
      versus(lt.failures, fewest.failures, (v) => num(v, 0)),
    );
    add(
      `median ms per calibration vs the best OpenCV row (${best.name})`,
      versus(lt.median_ms, best.median_ms, (v) => num(v, 2), ' ms', true),
    );
  });
}

const COLUMNS: Column<CalibRow>[] = [
  ['focal p50', (r) => pct(r.median_focal_rel, 2)],
  ['focal p90', (r) => pct(r.p90_focal_rel, 2)],
  ['ray p50 px', (r) => num(r.median_ray_px, 2)],
  ['ray p90 px', (r) => num(r.p90_ray_px, 2)],
  ['failures', (r) => (r.failures === undefined ? '-' : `${r.failures}/${r.trials}`)],
  ['ms p50', (r) => num(r.median_ms, 2)],
  ['|df|<=2sd', (r) => (r.within_2sd === undefined ? '-' : `${r.within_2sd}/${r.trials}`)],
];

function header(r: CalibBenchResult): string {
  const s = r.scenario;
  return (
    `Calibration bench: ${r.problems} problems per case, seed ${r.seed}; cameras ${s.width}x${s.height}, ` +
    'f 550-1500 px, the principal point within 25 px of the centre, radial k1 k2; views tilted 15-60 deg ' +
    'at 0.25-0.9 m. focal: |f_est - f| / f; ray: the mean angle between the true and the estimated ' +
    "camera's rays through a 16x9 grid over the central 80 % of the image, after the best-aligning " +
    `rotation, times f (px); failures: no camera or a ray error above ${s.fail_px} px; ms: per calibration; ` +
    '|df|<=2sd: problems whose focal error is within twice the stated deviation (rows that state one)'
  );
}

/** lambdatwist bench-calib, and the fifth table of lambdatwist bench. */
export const calibBench = trialBench({
  command: 'bench-calib',
  key: 'calib',
  title: 'calibration',
  unit: 'problems',
  usage:
    'camera calibration from a marker (12 views) or a 9x6 chessboard (10 views) at sigma 0.3 and 1 px,\n' +
    `N problems per case (default ${PROBLEMS.default}; --full ${PROBLEMS.full}; seed 1)`,
  labels: CALIB_LABELS,
  trials: PROBLEMS,
  run: runCalibBench,
  // The text and the report section: a table per case, the comparisons, the rows' notes, a bar
  // chart of the median ray error per case.
  report: (r) => ({
    title: 'Calibration bench',
    header: header(r),
    groups: r.cases.map((c) => ({ heading: caseName(c), label: caseName(c), rows: c.rows })),
    columns: COLUMNS,
    minWidth: 9,
    width: 10,
    comparisons: 'lambdatwist against the OpenCV rows (its figure first)',
    notes: true,
    charts: [
      {
        id: 'calibRay',
        caption: `median ray error (px) per case, ${r.problems} problems each`,
        axis: 'median ray error, px',
        value: (row) => row.median_ray_px,
      },
    ],
  }),
  ran,
  summary: (row) => `ray ${num(row.median_ray_px, 2)} px, ${row.failures} failures, ${row.median_ms!.toFixed(2)} ms`,
});

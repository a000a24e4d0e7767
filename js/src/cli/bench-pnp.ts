// lambdatwist bench-pnp: the robust-pose scenario (pose from noisy matches with outliers) for
// lambdatwist's robust estimator (wasm, native) and its peers (opencv.js solvePnPRansac; PyPI
// PoseLib and OpenCV), every estimate scored by the core's PnP scorer. A group of the harness is
// a case; a round solves a fifth of every row's trials.
import path from 'node:path';
import {
  createPnpScenario,
  trialView,
  writeEstimate,
  type PnpCase,
  type PnpReport,
  type PnpScenario,
} from '../eval/pnp-scenario.js';
import type { LambdaTwist } from '../solver.js';
import { num, pct, ROT_P50, ROT_P90, timeColumns, type Column } from './harness/format.js';
import { callJob, noJob, timedCall, trialJob, type Job } from './harness/harness.js';
import { NATIVE_ABSENT, nativeTool, readF64, runTool, writeF64 } from './harness/native.js';
import { cameraMats, deleteMats, type CvMat, type OpenCv } from './harness/opencvjs.js';
import { pythonTrialJob, type PythonPeers } from './harness/python.js';
import { BenchSession } from './harness/session.js';
import { runTrialGroups, trialBench, trialRow, type TrialBenchOptions, type TrialRow } from './harness/trial-bench.js';
import { groupComparisons, versus, type TrialResult } from './harness/trial-report.js';

/** The options of every estimator: 4 px threshold; the RANSAC loops 0.9999 / 10000. */
export const PNP_THRESHOLD = 4;
export const PNP_CONFIDENCE = 0.9999;
export const PNP_MAX_ITERATIONS = 10000;
// Untimed calls per row before the timed ones (the calls take up to a second).
const WARMUP_CALLS = 20;
// Trials per case: by default, and with --full; the slow rows (SLOW_PNP_SOLVERS) by default.
const TRIALS = { default: 100, full: 500 };
const SLOW_PNP_TRIALS = 5;

const OPENCVJS = ['opencvjs-ap3p', 'opencvjs-epnp', 'opencvjs-usac'] as const;
const PYTHON_PEERS: readonly PnpSolverName[] = [
  'poselib',
  'poselib-min0',
  'opencv-ap3p',
  'opencv-sqpnp',
  'opencv-usac',
];

/** The rows' estimators by solver name, in the order of the tables' rows. */
export const PNP_LABELS = {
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
export type PnpSolverName = keyof typeof PNP_LABELS;

/** Rows at hundreds of ms per call on the 75 % case: by default they run fewer trials. */
export const SLOW_PNP_SOLVERS: readonly PnpSolverName[] = [
  'opencvjs-ap3p',
  'opencvjs-epnp',
  'opencv-ap3p',
  'opencv-sqpnp',
];

export interface PnpRow extends Partial<PnpReport>, TrialRow<PnpSolverName> {
  trials: number;
}

export interface PnpCaseResult {
  name: string;
  points: number;
  outlier_fraction: number;
  planar: boolean;
  rows: PnpRow[];
}

/** Its comparisons: lambdatwist wasm's figures against its peers', per case. */
export interface PnpBenchResult extends TrialResult {
  trials: number;
  /** Trials per case of the slow rows (SLOW_PNP_SOLVERS): the first ones. */
  slow_trials: number;
  threshold_px: number;
  cases: PnpCaseResult[];
}

const emptyRow = (solver: PnpSolverName, trials: number, note: string): PnpRow =>
  trialRow(PNP_LABELS, solver, { trials }, note);

// A row ran where it has a success rate.
const ran = (row: PnpRow) => row.success !== undefined;

/** What every row of one case shares: its trials (as many as the most any row runs). */
interface Case {
  scenario: PnpScenario;
  c: PnpCase;
  trials: Float64Array;
}

// A row that ran: its `count` estimates through the core's scorer.
function scoredRow(k: Case, solver: PnpSolverName, count: number, estimates: Float64Array, note: string): PnpRow {
  const trials = k.trials.subarray(0, count * k.c.trialDoubles);
  return trialRow(PNP_LABELS, solver, k.scenario.score(k.c.index, trials, estimates), note);
}

const label = (k: Case, solver: string) => `${k.c.name}: ${solver}`;

function ltWasmJob(lt: LambdaTwist, k: Case, count: number): Job<PnpRow> {
  const { c, scenario } = k;
  const camera = { fx: scenario.camera.fx, fy: scenario.camera.fy, cx: scenario.camera.cx, cy: scenario.camera.cy };
  const options = { threshold: PNP_THRESHOLD };
  const estimates = new Float64Array(count * c.estimateDoubles);
  let noModel = 0;
  const call = (i: number) => {
    const t = trialView(c, k.trials, i);
    const r = timedCall(() => lt.estimateAbsolutePose(t.pixels, t.points, camera, options));
    if (!r.value) ++noModel;
    writeEstimate(c, estimates, i, r.value ? r.value.pose : null, r.ms, r.value?.inliers);
  };
  return callJob({
    label: label(k, PNP_LABELS['lt-wasm']),
    count,
    warmup: WARMUP_CALLS,
    call,
    reset: () => {
      noModel = 0;
    },
    finish: () => [
      scoredRow(
        k,
        'lt-wasm',
        count,
        estimates,
        `estimateAbsolutePose (threshold 4 px, defaults), timed around the call from JS${noModel ? `; ${noModel} calls threw` : ''}`,
      ),
    ],
  });
}

// lambdatwist-native bench-pnp on each round's trials (a trial file per round).
function ltNativeJob(k: Case, work: string, count: number): Job<PnpRow> {
  const { c } = k;
  const tool = nativeTool();
  const estimates = new Float64Array(count * c.estimateDoubles);
  let failure = tool ? '' : NATIVE_ABSENT;
  const run = (from: number, to: number) => {
    if (failure || to <= from) return;
    const file = path.join(work, `native-${c.index}.trials`);
    const out = path.join(work, `native-${c.index}.estimates`);
    writeF64(file, k.trials.subarray(from * c.trialDoubles, to * c.trialDoubles));
    const r = runTool(tool!, ['bench-pnp', '--case', String(c.index), '--input', file, '--output', out, '--json']);
    if ('error' in r) failure = `lambdatwist-native bench-pnp failed: ${r.error}`;
    else estimates.set(readF64(out), from * c.estimateDoubles);
  };
  return trialJob(label(k, PNP_LABELS['lt-native']), count, run, () => [
    failure
      ? emptyRow('lt-native', count, failure)
      : scoredRow(
          k,
          'lt-native',
          count,
          estimates,
          'lambdatwist-native bench-pnp on the same trials (one file per round), timed around the C++ call',
        ),
  ]);
}

function opencvJsJob(cv: OpenCv, k: Case, solver: (typeof OPENCVJS)[number], count: number, note: string): Job<PnpRow> {
  const { c, scenario } = k;
  const flag = {
    'opencvjs-ap3p': cv.SOLVEPNP_AP3P,
    'opencvjs-epnp': cv.SOLVEPNP_EPNP,
    'opencvjs-usac': cv.USAC_DEFAULT,
  }[solver];
  if (typeof flag !== 'number') return emptyJob(k, solver, count, 'this opencv.js build lacks the flag');
  const cam = scenario.camera;
  const [K, dist] = cameraMats(cv, cam.fx, cam.fy, cam.cx, cam.cy);
  const estimates = new Float64Array(count * c.estimateDoubles);
  const mask = new Uint8Array(c.points);
  let failed = 0;
  const call = (i: number) => {
    const t = trialView(c, k.trials, i);
    const obj = cv.matFromArray(c.points, 3, cv.CV_64F, t.points);
    const img = cv.matFromArray(c.points, 2, cv.CV_64F, t.pixels);
    const [rvec, tvec, inliers, R]: CvMat[] = [new cv.Mat(), new cv.Mat(), new cv.Mat(), new cv.Mat()];
    let ok = false;
    const t0 = performance.now();
    try {
      ok = cv.solvePnPRansac(
        obj,
        img,
        K,
        dist,
        rvec,
        tvec,
        false,
        PNP_MAX_ITERATIONS,
        PNP_THRESHOLD,
        PNP_CONFIDENCE,
        inliers,
        flag,
      );
    } catch {
      ok = false;
    }
    const ms = performance.now() - t0;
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
    deleteMats([obj, img, rvec, tvec, inliers, R]);
  };
  const how =
    solver === 'opencvjs-usac'
      ? 'flags = USAC_DEFAULT'
      : `flags = SOLVEPNP_${solver === 'opencvjs-ap3p' ? 'AP3P' : 'EPNP'}`;
  return callJob({
    label: label(k, PNP_LABELS[solver]),
    count,
    warmup: WARMUP_CALLS,
    call,
    reset: () => {
      failed = 0;
    },
    finish: () => {
      deleteMats([K, dist]);
      return [
        scoredRow(
          k,
          solver,
          count,
          estimates,
          `${how}, 10000 iterations, confidence 0.9999, 4 px; timed around the call (Mats built before)${failed ? `; ${failed} calls returned no pose` : ''}${note}`,
        ),
      ];
    },
  });
}

const emptyJob = (k: Case, solver: PnpSolverName, count: number, note: string) =>
  noJob(label(k, PNP_LABELS[solver]), () => [emptyRow(solver, count, note)]);

// The Python peers of a case whose rows run `count` trials: one command per round.
function pythonJob(
  server: PythonPeers | string,
  k: Case,
  peers: PnpSolverName[],
  work: string,
  count: number,
  note: string,
): Job<PnpRow> {
  const { c, scenario } = k;
  const cam = scenario.camera;
  return pythonTrialJob({
    label: label(k, 'Python peers'),
    server,
    peers,
    count,
    trials: k.trials,
    trialDoubles: c.trialDoubles,
    outputDoubles: c.estimateDoubles,
    file: path.join(work, `peer-${c.index}-${count}`),
    output: 'estimates',
    command: (input, outPrefix) => ({
      input,
      points: c.points,
      camera: [cam.fx, cam.fy, cam.cx, cam.cy, cam.width, cam.height],
      out_prefix: outPrefix,
    }),
    row: (p, out) => {
      const how = p.startsWith('poselib')
        ? `max_reproj_error 4 px${p === 'poselib-min0' ? ', min_iterations 0' : ''}, other RansacOptions defaults; timed around the call, binding included`
        : `${p === 'opencv-usac' ? 'UsacParams() with threshold 4, confidence 0.9999, maxIterations 10000' : '10000 iterations, confidence 0.9999, 4 px'}; timed around the call, binding included`;
      return scoredRow(k, p, count, out, how + note);
    },
    failed: (p, why) => emptyRow(p, count, why),
  });
}

export async function runPnpBench(o: TrialBenchOptions<PnpSolverName, PnpRow>): Promise<PnpBenchResult> {
  // --slow-trials, checked before anything is loaded.
  const slowTrials = o.option('slow-trials', o.full ? o.trials : Math.min(o.trials, SLOW_PNP_TRIALS));
  return BenchSession.trials('bench-pnp', o, createPnpScenario, async ({ session, scenario, lt, want }) => {
    const cv = await session.opencvIf(OPENCVJS.some(want));
    const py = PYTHON_PEERS.filter(want);
    const server = await session.pythonPeersIf(py.length > 0, 'all');
    const count = o.trials;
    const slow = Math.min(count, slowTrials);
    const countOf = (s: PnpSolverName) => (SLOW_PNP_SOLVERS.includes(s) ? slow : count);
    const noteOf = (s: PnpSolverName) =>
      countOf(s) < count ? `; the first ${countOf(s)} of the ${count} trials (a slow row; --full runs all)` : '';
    const groups = await runTrialGroups(scenario.cases, o, {
      order: Object.keys(PNP_LABELS),
      name: (c) => c.name,
      jobs: (c) => {
        const k: Case = { scenario, c, trials: scenario.generate(c.index, o.seed, 0, count) };
        const jobs: Job<PnpRow>[] = [];
        if (want('lt-wasm')) jobs.push(ltWasmJob(lt, k, count));
        if (want('lt-native')) jobs.push(ltNativeJob(k, session.work, count));
        for (const s of OPENCVJS.filter(want))
          jobs.push(
            typeof cv === 'string' ? emptyJob(k, s, countOf(s), cv) : opencvJsJob(cv, k, s, countOf(s), noteOf(s)),
          );
        for (const group of [
          py.filter((s) => !SLOW_PNP_SOLVERS.includes(s)),
          py.filter((s) => SLOW_PNP_SOLVERS.includes(s)),
        ]) {
          if (group.length) jobs.push(pythonJob(server, k, group, session.work, countOf(group[0]), noteOf(group[0])));
        }
        return jobs;
      },
    });
    const cases = scenario.cases.map(
      (c, i): PnpCaseResult => ({
        name: c.name,
        points: c.points,
        outlier_fraction: c.outlierFraction,
        planar: c.planar,
        rows: groups[i],
      }),
    );
    const head = { seed: o.seed, trials: count, slow_trials: slowTrials, threshold_px: PNP_THRESHOLD };
    return session.result(head, { cases }, (r) => pnpComparisons(r.cases));
  });
}

/**
 * lambdatwist wasm against its peers on every case: success, median rotation error and median
 * time against PoseLib's with min_iterations = 0 (the peer with the same stopping rule), median
 * time against opencv.js AP3P's (the RANSAC a web page has besides this one).
 */
export function pnpComparisons(cases: PnpCaseResult[]) {
  return groupComparisons(
    cases,
    (c) => c.name,
    ran,
    (add, row) => {
      const lt = row('lt-wasm');
      const pl = row('poselib-min0');
      const cvjs = row('opencvjs-ap3p');
      const ms = (v: number | null) => num(v, 3);
      add(
        'success vs PoseLib (min_iterations 0)',
        versus(lt?.success, pl?.success, (v) => pct(v, 1)),
      );
      add(
        'median rotation error vs PoseLib (min_iterations 0)',
        versus(lt?.median_rot_deg, pl?.median_rot_deg, (v) => num(v, 3), '°'),
      );
      add('median ms vs PoseLib (min_iterations 0)', versus(lt?.median_ms, pl?.median_ms, ms, '', true));
      add('median ms vs opencv.js AP3P', versus(lt?.median_ms, cvjs?.median_ms, ms, '', true));
    },
  );
}

const COLUMNS: Column<PnpRow>[] = [
  ['success', (r) => pct(r.success, 1)],
  ROT_P50,
  ROT_P90,
  ['pos p50', (r) => num(r.median_pos_rel, 4)],
  ['pos p90', (r) => num(r.p90_pos_rel, 4)],
  ['recall', (r) => num(r.recall, 3)],
  ['precision', (r) => num(r.precision, 3)],
  ...timeColumns('ms', 3),
];

function header(r: PnpBenchResult): string {
  return (
    `PnP bench: ${r.trials} trials per case, seed ${r.seed}, threshold ${r.threshold_px} px; success: rotation < 5° and ` +
    `camera centre < 5% of the distance; pos = centre error / distance; recall, precision: mean per trial of the inlier mask vs the ` +
    'true one; ms per call, timed around the call'
  );
}

/** lambdatwist bench-pnp, and the second table of lambdatwist bench. */
export const pnpBench = trialBench({
  command: 'bench-pnp',
  key: 'pnp',
  title: 'PnP',
  usage:
    `robust pose from noisy matches with outliers: 5 cases, N trials each (default ${TRIALS.default}, the slow\n` +
    `rows ${SLOW_PNP_SOLVERS.join(', ')} ${SLOW_PNP_TRIALS}, --slow-trials N;\n` +
    `--full ${TRIALS.full} for every row; seed 1)`,
  labels: PNP_LABELS,
  trials: TRIALS,
  options: ['slow-trials'],
  run: runPnpBench,
  // The text and the report section: a table per case, the comparisons, two bar charts (success
  // and median ms per case, one bar per estimator).
  report: (r) => ({
    title: 'Robust pose (PnP) bench',
    header: header(r),
    groups: r.cases.map((c) => ({ heading: c.name, label: c.name, rows: c.rows })),
    columns: COLUMNS,
    minWidth: 6,
    width: 9,
    comparisons: 'lambdatwist wasm against its peers (its figure first)',
    notes: false,
    charts: [
      {
        id: 'pnpSuccess',
        caption: `success per case (fraction of ${r.trials} trials)`,
        axis: 'success',
        value: (row) => row.success,
      },
      {
        id: 'pnpMs',
        caption: 'median ms per call per case (log scale)',
        axis: 'median ms',
        value: (row) => row.median_ms,
        log: true,
      },
    ],
  }),
  ran,
  summary: (row) => `success ${row.success!.toFixed(3)}, ${row.median_ms!.toFixed(3)} ms`,
});

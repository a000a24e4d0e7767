// lambdatwist bench-track: the marker-tracking scenario (seeded 10-second sequences of one square
// marker moving in front of an HD camera, with missed frames) for per-frame choices among
// solveSquareMarker's two poses, an oracle that takes the one nearest the truth, the core's
// MarkerTracker (its pose and its smoothed pose) and PyPI OpenCV's solvePnPGeneric IPPE_SQUARE,
// at sigma = 0.5 and 1 px, every frame's rotation scored by the core's tracking scorer. A group of
// the harness is a sigma; a round runs a fifth of the sequences.
import path from 'node:path';
import {
  createTrackScenario,
  trackFrameView,
  writeTrackEstimate,
  type TrackReport,
  type TrackScenario,
} from '../eval/track-scenario.js';
import { MARKER_RESULT, MARKER_TRIAL, TRACK_ESTIMATE, TRACK_FRAME } from '../abi.js';
import { markerPeersSpec } from './bench-marker.js';
import type { LambdaTwist } from '../solver.js';
import { num, pct, ROT_P50, timeColumns, type Column } from './harness/format.js';
import { errorCounts, timedCall, trialJob, warmUp, type Job } from './harness/harness.js';
import { pythonTrialJob, type PythonPeers } from './harness/python.js';
import { BenchSession } from './harness/session.js';
import { runTrialGroups, trialBench, trialRow, type TrialBenchOptions, type TrialRow } from './harness/trial-bench.js';
import { groupComparisons, sigmaGroups, sigmaName, versus, type TrialResult } from './harness/trial-report.js';

// Untimed calls (solveSquareMarker calls, tracker updates) per row before the timed ones.
const WARMUP_CALLS = 2000;
// Sequences per sigma (every row runs all of them; 300 frames each): by default, and with --full.
const SEQUENCES = { default: 100, full: 1000 };

/** The rows' estimators by solver name, in the order of the tables' rows. */
export const TRACK_LABELS = {
  'lt-lower-rms': 'per frame: lower rms',
  'lt-nearest-previous': 'per frame: nearest previous',
  oracle: 'oracle: branch nearest the truth',
  'lt-tracker-pose': 'lambdatwist MarkerTracker pose',
  'lt-tracker-smoothed': 'lambdatwist MarkerTracker smoothed',
  'opencv-ippe-square': 'OpenCV solvePnPGeneric IPPE_SQUARE per frame (Python)',
};
export type TrackSolverName = keyof typeof TRACK_LABELS;

// The rows one job makes: the per-frame choices share their solveSquareMarker calls, the tracker
// rows their updates.
const PER_FRAME: readonly TrackSolverName[] = ['lt-lower-rms', 'lt-nearest-previous', 'oracle'];
const TRACKER: readonly TrackSolverName[] = ['lt-tracker-pose', 'lt-tracker-smoothed'];

export interface TrackRow extends Partial<TrackReport>, TrialRow<TrackSolverName> {}

export interface TrackSigmaResult {
  sigma: number;
  rows: TrackRow[];
}

/** Its comparisons: the tracker's figures against the per-frame choices' and the oracle's, per sigma. */
export interface TrackBenchResult extends TrialResult {
  /** Sequences per sigma. */
  sequences: number;
  frames_per_sequence: number;
  scenario: { camera: TrackScenario['camera']; size: number; frame_ms: number };
  sigmas: TrackSigmaResult[];
}

/** What the tracker rows run: one tracker per sequence, fed every frame in order. */
export interface RowTracker {
  /** A frame's corners (8 pixels) or null; the chosen branch's pose and the smoothed pose (R row-major), or null. */
  update(
    corners: Float64Array | null,
    timeMs: number,
  ): { pose: ArrayLike<number> | null; smoothed: ArrayLike<number> | null };
  dispose(): void;
}

/** Makes the tracker rows' trackers, and says in the rows' notes what they are. */
export interface TrackerSource {
  create(): RowTracker;
  note: string;
}

// lt.createMarkerTracker (wasm SIMD, from JS) on the scenario's camera and marker, default
// options. Its smoothed pose counts only where it is no prediction, as natively.
export function apiTrackers(lt: LambdaTwist, scenario: TrackScenario): TrackerSource {
  const { fx, fy, cx, cy } = scenario.camera;
  const options = { size: scenario.size, camera: { fx, fy, cx, cy } };
  return {
    create() {
      const t = lt.createMarkerTracker(options);
      return {
        update(corners, timeMs) {
          const r = t.update(corners, timeMs);
          return { pose: r.pose?.R ?? null, smoothed: r.predicted ? null : (r.smoothed?.R ?? null) };
        },
        dispose: () => t.dispose(),
      };
    },
    note: 'lt.createMarkerTracker (wasm SIMD, from JS), default options',
  };
}

/** What every row of one sigma shares: the scenario, the sigma's sequences and the frames with corners. */
interface Sigma {
  scenario: TrackScenario;
  sigma: number;
  sequences: number;
  frames: Float64Array;
  /** Indices (over all the sigma's frames) of the frames with corners. */
  detected: Int32Array;
}

type TrackJob = Job<TrackRow>;

const label = (g: Sigma, what: string) => `${sigmaName(g)}: ${what}`;

// A row ran where it has a rate of frames beyond 15 deg.
const ran = (row: TrackRow) => row.over15_rate !== undefined;

// A row that ran: its estimates through the core's scorer.
function scored(g: Sigma, solver: TrackSolverName, estimates: Float64Array, note: string): TrackRow {
  return trialRow(TRACK_LABELS, solver, g.scenario.score(g.frames, estimates), note);
}

// 3 - trace(A B^T): a monotonic function of the angle between two rotations (row-major).
function rotationDistance(A: ArrayLike<number>, B: ArrayLike<number>): number {
  let s = 0;
  for (let i = 0; i < 9; ++i) s += A[i] * B[i];
  return 3 - s;
}

// The per-frame rows: solveSquareMarker (wasm SIMD, from JS) on every frame with corners, timed
// around the call; its first pose (the lower rms error), the pose nearest the previous frame's
// choice (within the sequence), and the pose nearest the truth (the oracle).
function perFrameJob(lt: LambdaTwist, g: Sigma, want: (s: TrackSolverName) => boolean): TrackJob {
  const { fx, fy, cx, cy } = g.scenario.camera;
  const camera = { fx, fy, cx, cy };
  const size = g.scenario.size;
  const perSequence = g.scenario.frames;
  const n = g.sequences * perSequence;
  const out = {
    lower: new Float64Array(n * TRACK_ESTIMATE.doubles),
    previous: new Float64Array(n * TRACK_ESTIMATE.doubles),
    oracle: new Float64Array(n * TRACK_ESTIMATE.doubles),
  };
  const errors = errorCounts();
  const call = (k: number) => {
    const corners = trackFrameView(g.frames, k).corners;
    const r = timedCall(() => lt.solveSquareMarker(corners, size, camera));
    if (r.error) errors.add(r.error);
    return { poses: r.value ?? [], us: r.ms * 1e3 };
  };
  if (g.detected.length) warmUp(g.detected.length, (i) => call(g.detected[i]), WARMUP_CALLS);
  errors.clear();
  const run = (from: number, to: number) => {
    for (let s = from; s < to; ++s) {
      let previous: ArrayLike<number> | null = null;
      for (let k = s * perSequence; k < (s + 1) * perSequence; ++k) {
        const f = trackFrameView(g.frames, k);
        for (const a of Object.values(out)) writeTrackEstimate(a, k, null, 0);
        if (!f.detected) continue;
        const { poses, us } = call(k);
        if (poses.length === 0) {
          for (const a of Object.values(out)) writeTrackEstimate(a, k, null, us);
          continue;
        }
        const second: ArrayLike<number> | null = poses.length === 2 ? poses[1].R : null;
        writeTrackEstimate(out.lower, k, poses[0].R, us);
        const near: ArrayLike<number> =
          second && previous && rotationDistance(second, previous) < rotationDistance(poses[0].R, previous)
            ? second
            : poses[0].R;
        writeTrackEstimate(out.previous, k, near, us);
        previous = near;
        const best = second && rotationDistance(second, f.R) < rotationDistance(poses[0].R, f.R) ? second : poses[0].R;
        writeTrackEstimate(out.oracle, k, best, us);
      }
    }
  };
  return trialJob(label(g, 'solveSquareMarker per frame'), g.sequences, run, () => {
    const threw = errors.text();
    const how = `solveSquareMarker (wasm SIMD, from JS) on every frame with corners; timed around the call${threw ? `; threw ${threw}` : ''}`;
    const rows: [TrackSolverName, Float64Array, string][] = [
      ['lt-lower-rms', out.lower, `its first pose (the lower rms error); ${how}`],
      [
        'lt-nearest-previous',
        out.previous,
        `of its poses the one nearest the previous frame's choice in rotation; ${how}`,
      ],
      ['oracle', out.oracle, `no estimator: of its poses the one nearest the true rotation; ${how}`],
    ];
    return rows.filter(([s]) => want(s)).map(([s, est, note]) => scored(g, s, est, note));
  });
}

// The tracker rows: a tracker per sequence fed every frame (null where the corners are missing),
// each update timed around the call.
function trackerJob(source: TrackerSource, g: Sigma, want: (s: TrackSolverName) => boolean): TrackJob {
  const perSequence = g.scenario.frames;
  const n = g.sequences * perSequence;
  const pose = new Float64Array(n * TRACK_ESTIMATE.doubles);
  const smoothed = new Float64Array(n * TRACK_ESTIMATE.doubles);
  const errors = errorCounts();
  // Untimed: the first sequences' updates in order, a tracker each.
  let warm: RowTracker | null = null;
  warmUp(
    n,
    (k) => {
      if (k % perSequence === 0) {
        warm?.dispose();
        warm = source.create();
      }
      const f = trackFrameView(g.frames, k);
      warm!.update(f.detected ? f.corners : null, f.timeMs);
    },
    WARMUP_CALLS,
  );
  (warm as RowTracker | null)?.dispose();
  const run = (from: number, to: number) => {
    for (let s = from; s < to; ++s) {
      const tracker = source.create();
      try {
        for (let k = s * perSequence; k < (s + 1) * perSequence; ++k) {
          const f = trackFrameView(g.frames, k);
          const corners = f.detected ? f.corners : null;
          const r = timedCall(() => tracker.update(corners, f.timeMs));
          if (r.error) errors.add(r.error);
          const us = r.ms * 1e3;
          writeTrackEstimate(pose, k, r.value?.pose ?? null, us);
          writeTrackEstimate(smoothed, k, r.value?.smoothed ?? null, us);
        }
      } finally {
        tracker.dispose();
      }
    }
  };
  return trialJob(label(g, 'MarkerTracker'), g.sequences, run, () => {
    const threw = errors.text();
    const how = `${source.note}; a tracker per sequence, every frame; timed around each update${threw ? `; threw ${threw}` : ''}`;
    const rows: [TrackSolverName, Float64Array, string][] = [
      ['lt-tracker-pose', pose, `its pose: the frame's pose on the chosen branch; ${how}`],
      [
        'lt-tracker-smoothed',
        smoothed,
        `its smoothed pose: the chosen branch's filtered pose (none where it is a prediction); ${how}`,
      ],
    ];
    return rows.filter(([s]) => want(s)).map(([s, est, note]) => scored(g, s, est, note));
  });
}

// The Python peer of one sigma: the frames with corners as square-marker trials (R, t, corners) of
// the tracking camera, one bench/pnp_peers.py --serve command per round.
function pythonJob(server: PythonPeers | string, g: Sigma, file: string): TrackJob {
  const peer: TrackSolverName = 'opencv-ippe-square';
  const trials = new Float64Array(g.detected.length * MARKER_TRIAL.doubles);
  for (const [i, frame] of g.detected.entries()) {
    const f = trackFrameView(g.frames, frame);
    const o = i * MARKER_TRIAL.doubles;
    trials.set(f.R, o + MARKER_TRIAL.R);
    trials.set(f.t, o + MARKER_TRIAL.t);
    trials.set(f.corners, o + MARKER_TRIAL.corners);
  }
  return pythonTrialJob({
    label: label(g, 'Python peers'),
    server,
    peers: [peer],
    count: g.detected.length,
    trials,
    file,
    ...markerPeersSpec(g.scenario.camera, g.scenario.size, WARMUP_CALLS),
    row: (_, out) => {
      const M = MARKER_RESULT;
      const est = new Float64Array((g.frames.length / TRACK_FRAME.doubles) * TRACK_ESTIMATE.doubles);
      for (const [i, frame] of g.detected.entries()) {
        const o = i * MARKER_RESULT.doubles;
        const R = out[o + M.count] > 0 ? out.subarray(o + M.R0, o + M.R0 + 9) : null;
        writeTrackEstimate(est, frame, R, out[o + M.us]);
      }
      return scored(
        g,
        peer,
        est,
        'per frame, the solution with the lower reprojection error; timed around the call in Python, binding included',
      );
    },
    failed: (_, why) => trialRow(TRACK_LABELS, peer, {}, why),
  });
}

export async function runTrackBench(o: TrialBenchOptions<TrackSolverName, TrackRow>): Promise<TrackBenchResult> {
  return BenchSession.trials('bench-track', o, createTrackScenario, async ({ session, scenario, lt, want }) => {
    const source = apiTrackers(lt, scenario);
    const server = await session.pythonPeersIf(want('opencv-ippe-square'));
    const sequences = o.trials;
    const groups = await runTrialGroups(
      scenario.sigmas.map((sigma) => ({ sigma })),
      o,
      {
        order: Object.keys(TRACK_LABELS),
        name: sigmaName,
        jobs: (s, si) => {
          const frames = scenario.generate(o.seed, s.sigma, 0, sequences);
          const detected: number[] = [];
          for (let k = 0; k < sequences * scenario.frames; ++k)
            if (trackFrameView(frames, k).detected) detected.push(k);
          const g: Sigma = { scenario, sigma: s.sigma, sequences, frames, detected: Int32Array.from(detected) };
          const jobs: TrackJob[] = [];
          if (PER_FRAME.some(want)) jobs.push(perFrameJob(lt, g, want));
          if (TRACKER.some(want)) jobs.push(trackerJob(source, g, want));
          if (want('opencv-ippe-square')) jobs.push(pythonJob(server, g, path.join(session.work, `track-${si}`)));
          return jobs;
        },
      },
    );
    const head = {
      seed: o.seed,
      sequences,
      frames_per_sequence: scenario.frames,
      scenario: { camera: scenario.camera, size: scenario.size, frame_ms: scenario.frameMs },
    };
    const sigmas = scenario.sigmas.map((sigma, i) => ({ sigma, rows: groups[i] }));
    return session.result(head, { sigmas }, (r) => trackComparisons(r.sigmas));
  });
}

// "a / b = r (a vs b)": a ratio of two figures with both, or null where either is missing.
function ratio(a: number | null | undefined, b: number | null | undefined, digits: number, unit: string) {
  if (a === undefined || b === undefined) return null;
  const r = a !== null && b !== null && b > 0 ? `${(a / b).toFixed(2)}x` : '-';
  return `${r} (${num(a, digits)}${unit} vs ${num(b, digits)}${unit})`;
}

/**
 * The tracker against the per-frame choices and the oracle at every sigma: its pose's rate of
 * frames beyond 15 deg against the lower-rms choice's and the oracle's; its pose's median error
 * and jitter, and its smoothed pose's jitter, as ratios to the oracle's; its median time per
 * update against solveSquareMarker's per call.
 */
export function trackComparisons(sigmas: TrackSigmaResult[]) {
  return groupComparisons(sigmas, sigmaName, ran, (add, row) => {
    const pose = row('lt-tracker-pose');
    const smoothed = row('lt-tracker-smoothed');
    const lower = row('lt-lower-rms');
    const oracle = row('oracle');
    const rate = (v: number | null) => pct(v, 2);
    add('MarkerTracker pose > 15° vs per frame: lower rms', versus(pose?.over15_rate, lower?.over15_rate, rate));
    add('MarkerTracker pose > 15° vs the oracle', versus(pose?.over15_rate, oracle?.over15_rate, rate));
    add("MarkerTracker pose median error / the oracle's", ratio(pose?.median_rot_deg, oracle?.median_rot_deg, 3, '°'));
    add("MarkerTracker pose jitter / the oracle's", ratio(pose?.jitter_deg, oracle?.jitter_deg, 3, '°'));
    add("MarkerTracker smoothed jitter / the oracle's", ratio(smoothed?.jitter_deg, oracle?.jitter_deg, 3, '°'));
    add(
      'MarkerTracker median µs per update vs solveSquareMarker per call',
      versus(pose?.median_us, lower?.median_us, (v) => num(v, 1), '', true),
    );
  });
}

const COLUMNS: Column<TrackRow>[] = [
  ['>5°', (r) => pct(r.over5_rate, 2)],
  ['>15°', (r) => pct(r.over15_rate, 2)],
  ROT_P50,
  ['rot p95°', (r) => num(r.p95_rot_deg, 2)],
  ['jitter°', (r) => num(r.jitter_deg, 3)],
  ['missing', (r) => (r.missing === undefined ? '-' : String(r.missing))],
  ...timeColumns('us', 1),
];

function header(r: TrackBenchResult): string {
  const s = r.scenario;
  const frames = r.sigmas[0]?.rows.find((row) => row.frames !== undefined)?.frames;
  return (
    `Marker-tracking bench: ${r.sequences} sequences per sigma of ${r.frames_per_sequence} frames ` +
    `(${((r.frames_per_sequence * s.frame_ms) / 1000).toFixed(0)} s at ${(1000 / s.frame_ms).toFixed(0)} fps` +
    `${frames === undefined ? '' : `; ${frames} frames with corners`}), seed ${r.seed}; ` +
    `camera ${s.camera.width}x${s.camera.height}, fx = fy = ${s.camera.fx}; a marker of ${s.size} m moving in front of it, ` +
    'with missed frames and bursts; scored over the frames with corners (no pose: an infinite error): ' +
    '>5°, >15°: frames whose rotation error exceeds it; rot: rotation error; jitter: rms angle between the ' +
    "estimate's frame-to-frame rotation and the truth's; missing: frames with corners but no pose, " +
    "beyond each sequence's first; µs: per solveSquareMarker call (per-frame rows), per update (tracker rows)"
  );
}

/** lambdatwist bench-track, and the fourth table of lambdatwist bench. */
export const trackBench = trialBench({
  command: 'bench-track',
  key: 'track',
  title: 'tracking',
  unit: 'sequences',
  usage:
    'one moving square marker over 10-second sequences at sigma 0.5 and 1 px, N sequences each ' +
    `(default ${SEQUENCES.default};\n--full ${SEQUENCES.full}; seed 1)`,
  labels: TRACK_LABELS,
  trials: SEQUENCES,
  run: runTrackBench,
  // The text and the report section: a table per sigma, the comparisons, the rows' notes, a bar
  // chart of the > 15° rate per sigma (one bar per row).
  report: (r) => ({
    title: 'Marker-tracking bench',
    header: header(r),
    groups: sigmaGroups(r.sigmas),
    columns: COLUMNS,
    minWidth: 9,
    width: 9,
    comparisons: 'the tracker against the per-frame choices and the oracle (its figure first)',
    notes: true,
    charts: [
      {
        id: 'trackOver15',
        caption: `frames more than 15° off in rotation, per sigma, ${r.sequences} sequences each`,
        axis: 'frames > 15°',
        value: (row) => row.over15_rate,
      },
    ],
  }),
  ran,
  summary: (row) =>
    `>15° ${(100 * row.over15_rate!).toFixed(2)}%, jitter ${row.jitter_deg!.toFixed(3)}°, ${row.median_us!.toFixed(1)} µs`,
});

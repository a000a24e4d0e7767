// The marker-tracking bench scenario and scorer of the C++ core
// (cpp/include/lambdatwist/eval/track_scenario.hpp), through their C ABI in the evaluation wasm
// module: sequences are generated and every estimator's per-frame rotations are scored by the same
// code as in lambdatwist-native bench-track.
import { TRACK_ESTIMATE, TRACK_FRAME, TRACK_SCENARIO } from '../abi.js';
import type { EvalExports } from './evaluation.js';
import {
  checkScoreInputs,
  clearedRecord,
  markerScenarioModule,
  scoreInModule,
  type ScenarioCamera,
} from './scenario-module.js';

interface TrackExports extends EvalExports {
  lt_track_scenario(out: number): number;
  lt_track_score(frames: number, estimates: number, sequences: number, out: number, cap: number): number;
}

/** The core's TrackReport; null where a value is infinite. Rates are fractions of the frames with corners. */
export interface TrackReport {
  sequences: number;
  /** Frames with corners (the only ones scored). */
  frames: number;
  /** Frames with corners but no pose, beyond the first of each sequence. */
  missing: number;
  over5_rate: number;
  over15_rate: number;
  median_rot_deg: number | null;
  p95_rot_deg: number | null;
  /** rms over consecutive scored frames of the angle between the estimate's rotation change and the truth's. */
  jitter_deg: number;
  median_us: number;
  mean_us: number;
}

/** A frame's parts, as views into the frames array (time and detection as numbers). */
export interface TrackFrameView {
  timeMs: number;
  detected: boolean;
  R: Float64Array;
  t: Float64Array;
  corners: Float64Array;
}

export interface TrackScenario {
  readonly camera: ScenarioCamera;
  /** The marker's side, metres. */
  readonly size: number;
  /** Frames per sequence (300). */
  readonly frames: number;
  /** The nominal time between frames, ms (1000 / 30). */
  readonly frameMs: number;
  /** The bench's noise levels, px: 0.5, 1. */
  readonly sigmas: readonly number[];
  /** Sequences first .. first + count - 1 at noise sigma (sequence file layout), bit-identical to lambdatwist-native track-generate. */
  generate(seed: number, sigma: number, first: number, count: number): Float64Array;
  /** Scores estimates (one per frame, TRACK_ESTIMATE.doubles each) against the whole sequences they were made from. */
  score(frames: Float64Array, estimates: Float64Array): TrackReport;
  dispose(): void;
}

/** Frame k's parts (k counts over all sequences of the array). */
export function trackFrameView(frames: Float64Array, k: number): TrackFrameView {
  const o = k * TRACK_FRAME.doubles;
  const F = TRACK_FRAME;
  return {
    timeMs: frames[o + F.time_ms],
    detected: frames[o + F.detected] === 1,
    R: frames.subarray(o + F.R, o + F.t),
    t: frames.subarray(o + F.t, o + F.corners),
    corners: frames.subarray(o + F.corners, o + F.doubles),
  };
}

/** Writes frame k's estimate: the rotation (row-major), or null for no pose, and the µs it took. */
export function writeTrackEstimate(out: Float64Array, k: number, R: ArrayLike<number> | null, us: number): void {
  const e = clearedRecord(out, k, TRACK_ESTIMATE.doubles);
  const E = TRACK_ESTIMATE;
  if (R) {
    e[E.has_pose] = 1;
    for (let i = 0; i < 9; ++i) e[E.R + i] = R[i];
  }
  e[E.us] = us;
}

export async function createTrackScenario(): Promise<TrackScenario> {
  const S = TRACK_SCENARIO;
  const { m, w, v, base, generator } = await markerScenarioModule<TrackExports>('tracking scenario', 'track', S);
  const frames = v[S.frames];
  return {
    ...base,
    frames,
    frameMs: v[S.frame_ms],
    generate: generator('sequence', frames * TRACK_FRAME.doubles),
    score(seqFrames, estimates) {
      m.live();
      const n = seqFrames.length / TRACK_FRAME.doubles;
      const sequences = n / frames;
      checkScoreInputs(
        seqFrames,
        estimates,
        sequences,
        n * TRACK_ESTIMATE.doubles,
        () =>
          `frames (${seqFrames?.length} values: ${frames} frames of ${TRACK_FRAME.doubles} per sequence) and ` +
          `estimates (${estimates?.length}: ${TRACK_ESTIMATE.doubles} per frame) do not match`,
      );
      const scored = scoreInModule<TrackReport>(m, [seqFrames, estimates], 0, ([f, e], _, out, cap) =>
        w.lt_track_score(f, e, sequences, out, cap),
      );
      return scored.report;
    },
  };
}

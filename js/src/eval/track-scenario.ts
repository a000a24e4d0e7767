// The marker-tracking bench scenario and scorer of the C++ core
// (cpp/include/lambdatwist/eval/track_scenario.hpp), through their C ABI in the evaluation wasm
// module: sequences are generated and every estimator's per-frame rotations are scored by the same
// code as in lambdatwist-native bench-track.
import { TRACK_ESTIMATE, TRACK_FRAME, TRACK_SCENARIO } from '../abi.js';
import { LambdaTwistError } from '../errors.js';
import type { EvalExports } from './evaluation.js';
import {
  reportAt,
  scenarioCamera,
  scenarioConstants,
  scenarioModule,
  sigmaGenerator,
  type ScenarioCamera,
} from './scenario-module.js';

interface TrackExports extends EvalExports {
  lt_track_scenario(out: number): number;
  lt_track_generate(seedLo: number, seedHi: number, sigma: number, first: number, count: number, out: number): number;
  lt_track_score(frames: number, estimates: number, sequences: number, out: number, cap: number): number;
}

/** float64 per frame in a sequence file: time (ms), corners present (0 or 1), R (9), t (3), corners (8). */
export const TRACK_FRAME_DOUBLES: number = TRACK_FRAME.doubles;
/** float64 per frame of an estimator's estimates: has a pose (0 or 1), R (9, row-major), µs. */
export const TRACK_ESTIMATE_DOUBLES: number = TRACK_ESTIMATE.doubles;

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
  /** Scores estimates (one per frame, TRACK_ESTIMATE_DOUBLES each) against the whole sequences they were made from. */
  score(frames: Float64Array, estimates: Float64Array): TrackReport;
  dispose(): void;
}

/** Frame k's parts (k counts over all sequences of the array). */
export function trackFrameView(frames: Float64Array, k: number): TrackFrameView {
  const o = k * TRACK_FRAME_DOUBLES;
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
  const o = k * TRACK_ESTIMATE_DOUBLES;
  const E = TRACK_ESTIMATE;
  out.fill(0, o, o + TRACK_ESTIMATE_DOUBLES);
  if (R) {
    out[o + E.has_pose] = 1;
    for (let i = 0; i < 9; ++i) out[o + E.R + i] = R[i];
  }
  out[o + E.us] = us;
}

export async function createTrackScenario(): Promise<TrackScenario> {
  const m = await scenarioModule<TrackExports>(['lt_track_generate'], 'tracking scenario');
  const w = m.wasm;
  const v = scenarioConstants(m, TRACK_SCENARIO.doubles, (out) => w.lt_track_scenario(out));
  const S = TRACK_SCENARIO;
  const frames = v[S.frames];
  return {
    ...scenarioCamera(v, S),
    size: v[S.marker_size],
    frames,
    frameMs: v[S.frame_ms],
    generate: sigmaGenerator(m, 'sequence', frames * TRACK_FRAME_DOUBLES, w.lt_track_generate),
    score(seqFrames, estimates) {
      m.live();
      const n = seqFrames.length / TRACK_FRAME_DOUBLES;
      const sequences = n / frames;
      if (
        !(seqFrames instanceof Float64Array) ||
        !(estimates instanceof Float64Array) ||
        !Number.isInteger(sequences) ||
        estimates.length !== n * TRACK_ESTIMATE_DOUBLES
      ) {
        throw new LambdaTwistError(
          'WRONG_LENGTH',
          `frames (${seqFrames?.length} values: ${frames} frames of ${TRACK_FRAME_DOUBLES} per sequence) and ` +
            `estimates (${estimates?.length}: ${TRACK_ESTIMATE_DOUBLES} per frame) do not match`,
        );
      }
      const cap = 4096;
      const doubles = seqFrames.length + estimates.length;
      const p = m.alloc(8 * doubles + cap);
      try {
        m.f64.set(seqFrames, p / 8);
        m.f64.set(estimates, p / 8 + seqFrames.length);
        const out = p + 8 * doubles;
        const len = w.lt_track_score(p, p + 8 * seqFrames.length, sequences, out, cap);
        m.live();
        return reportAt<TrackReport>(m, out, len, cap);
      } finally {
        w.lt_free(p);
      }
    },
    dispose() {
      m.disposed = true;
    },
  };
}

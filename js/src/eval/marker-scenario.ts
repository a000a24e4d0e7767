// The square-marker bench scenario and scorer of the C++ core
// (cpp/include/lambdatwist/eval/marker_scenario.hpp), through their C ABI in the evaluation wasm
// module: trials are generated and every estimator's poses are scored by the same code as in
// lambdatwist-native.
import { MARKER_RESULT, MARKER_SCENARIO, MARKER_SCORE, MARKER_TRIAL } from '../abi.js';
import { LambdaTwistError } from '../errors.js';
import type { EvalExports } from './evaluation.js';
import { clearedRecord, markerScenarioModule, scoreInModule, type ScenarioCamera } from './scenario-module.js';

interface MarkerExports extends EvalExports {
  lt_marker_scenario(out: number): number;
  lt_marker_score(trials: number, results: number, count: number, perTrial: number, out: number, cap: number): number;
}

/** The core's MarkerReport; null where a value is infinite. Rates are fractions of all trials. */
export interface MarkerReport {
  trials: number;
  failures: number;
  /** Trials whose first pose is more than flipDeg off in rotation. */
  flips: number;
  /** Trials with one of the returned poses within flipDeg of the truth. */
  within: number;
  failure_rate: number;
  flip_rate: number;
  within_rate: number;
  median_rot_deg: number | null;
  p90_rot_deg: number | null;
  /** |t_est - t_true| / |t_true| of the first pose. */
  median_pos_rel: number | null;
  median_us: number;
  mean_us: number;
}

export interface MarkerScores {
  report: MarkerReport;
  /**
   * Per trial (MARKER_SCORE.doubles each): the first pose's rotation error (deg), the better
   * returned pose's, the first pose's relative position error, and its largest reprojection
   * error over the four corners (px, against the noisy corners); +Infinity without a pose.
   */
  perTrial: Float64Array;
}

export interface MarkerScenario {
  readonly camera: ScenarioCamera;
  /** The marker's side, metres. */
  readonly size: number;
  readonly minDistance: number;
  readonly maxDistance: number;
  readonly maxTiltDeg: number;
  /** A first pose more than this far off in rotation is a flip (5 deg). */
  readonly flipDeg: number;
  /** The bench's noise levels, px: 0, 0.3, 1. */
  readonly sigmas: readonly number[];
  /** Trials first .. first + count - 1 at noise sigma (trial file layout), bit-identical to lambdatwist-native marker-generate. */
  generate(seed: number, sigma: number, first: number, count: number): Float64Array;
  /** Scores results (result file layout) against the trials they were made from. */
  score(trials: Float64Array, results: Float64Array): MarkerScores;
  dispose(): void;
}

/** Trial k's parts, as views into the trial array. */
export function markerTrialView(
  trials: Float64Array,
  k: number,
): { R: Float64Array; t: Float64Array; corners: Float64Array } {
  const o = k * MARKER_TRIAL.doubles;
  const T = MARKER_TRIAL;
  return {
    R: trials.subarray(o + T.R, o + T.t),
    t: trials.subarray(o + T.t, o + T.corners),
    corners: trials.subarray(o + T.corners, o + T.doubles),
  };
}

/** Writes trial k's result: up to two poses (R row-major, t), the first the estimator's choice, and the call's µs. */
export function writeMarkerResult(
  out: Float64Array,
  k: number,
  poses: readonly { R: ArrayLike<number>; t: ArrayLike<number> }[],
  us: number,
): void {
  const e = clearedRecord(out, k, MARKER_RESULT.doubles);
  const n = Math.min(2, poses.length);
  const M = MARKER_RESULT;
  e[M.count] = n;
  for (let p = 0; p < n; ++p) {
    const [r, t] = p === 0 ? [M.R0, M.t0] : [M.R1, M.t1];
    for (let i = 0; i < 9; ++i) e[r + i] = poses[p].R[i];
    for (let i = 0; i < 3; ++i) e[t + i] = poses[p].t[i];
  }
  e[M.us] = us;
}

export async function createMarkerScenario(): Promise<MarkerScenario> {
  const S = MARKER_SCENARIO;
  const { m, w, v, base, generator } = await markerScenarioModule<MarkerExports>('marker scenario', 'marker', S);
  return {
    ...base,
    minDistance: v[S.min_distance],
    maxDistance: v[S.max_distance],
    maxTiltDeg: v[S.max_tilt_deg],
    flipDeg: v[S.flip_deg],
    generate: generator('trial', MARKER_TRIAL.doubles),
    score(trials, results) {
      m.live();
      const n = trials.length / MARKER_TRIAL.doubles;
      if (!Number.isInteger(n) || results.length !== n * MARKER_RESULT.doubles) {
        throw new LambdaTwistError(
          'WRONG_LENGTH',
          `trials (${trials.length} values) and results (${results.length}) do not match`,
        );
      }
      return scoreInModule<MarkerReport>(m, [trials, results], MARKER_SCORE.doubles * n, ([t, r], per, out, cap) =>
        w.lt_marker_score(t, r, n, per, out, cap),
      );
    },
  };
}

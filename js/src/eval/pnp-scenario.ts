// The PnP bench scenario and scorer of the C++ core (cpp/include/lambdatwist/eval/pnp_scenario.hpp,
// pnp_scoring.hpp), through their C ABI in the evaluation wasm module: trials are generated and
// every estimator's output is scored by the same code as in lambdatwist-native.
import { LambdaTwistError } from '../errors.js';
import type { EvalExports } from './evaluation.js';
import { clearedRecord, generated, scenarioModule, scoreInModule, type ScenarioCamera } from './scenario-module.js';

interface PnpExports extends EvalExports {
  lt_pnp_case_count(): number;
  lt_pnp_case(c: number, out: number): number;
  lt_pnp_camera(out: number): void;
  lt_pnp_generate(c: number, seedLo: number, seedHi: number, first: number, count: number, out: number): number;
  lt_pnp_score_new(c: number): number;
  lt_pnp_score_add(run: number, trials: number, estimates: number, count: number): void;
  lt_pnp_score_report(run: number, out: number, cap: number): number;
  lt_pnp_score_delete(run: number): void;
}

export interface PnpCase {
  index: number;
  name: string;
  points: number;
  outlierFraction: number;
  /** Exactly this many outliers per trial: round(fraction * points). */
  outliers: number;
  planar: boolean;
  /** float64 per trial in the trial file: 12 + 6 n (R, t, pixels, points, inlier mask). */
  trialDoubles: number;
  /** float64 per trial in the estimate file: 14 + n (has_pose, R, t, ms, inlier mask). */
  estimateDoubles: number;
}

/** The core's PnPReport (pnp_scoring.hpp); null where a value is infinite. */
export interface PnpReport {
  trials: number;
  successes: number;
  no_pose: number;
  success: number;
  median_rot_deg: number | null;
  p90_rot_deg: number | null;
  median_pos_rel: number | null;
  p90_pos_rel: number | null;
  recall: number;
  precision: number;
  median_ms: number;
  mean_ms: number;
}

export interface PnpCamera extends ScenarioCamera {
  noise: number;
}

/** One trial's parts, as views into the trial array. */
export interface PnpTrialView {
  R: Float64Array;
  t: Float64Array;
  pixels: Float64Array;
  points: Float64Array;
  inliers: Float64Array;
}

export interface PnpScenario {
  readonly cases: readonly PnpCase[];
  readonly camera: PnpCamera;
  /** Trials first .. first + count - 1 of a case (trial file layout), bit-identical to lambdatwist-native pnp-generate. */
  generate(caseIndex: number, seed: number, first: number, count: number): Float64Array;
  /** Scores estimates (estimate file layout) against the trials they were made from. */
  score(caseIndex: number, trials: Float64Array, estimates: Float64Array): PnpReport;
  dispose(): void;
}

export function trialView(c: PnpCase, trials: Float64Array, k: number): PnpTrialView {
  const n = c.points;
  const o = k * c.trialDoubles;
  return {
    R: trials.subarray(o, o + 9),
    t: trials.subarray(o + 9, o + 12),
    pixels: trials.subarray(o + 12, o + 12 + 2 * n),
    points: trials.subarray(o + 12 + 2 * n, o + 12 + 5 * n),
    inliers: trials.subarray(o + 12 + 5 * n, o + 12 + 6 * n),
  };
}

/**
 * Writes one estimate (estimate file layout) at trial k: R row-major and t of the pose (null: no
 * pose), the call's time and the inlier mask (any array of n truthy/falsy values).
 */
export function writeEstimate(
  c: PnpCase,
  out: Float64Array,
  k: number,
  pose: { R: ArrayLike<number>; t: ArrayLike<number> } | null,
  ms: number,
  inliers?: ArrayLike<number>,
): void {
  const e = clearedRecord(out, k, c.estimateDoubles);
  e[0] = pose ? 1 : 0;
  if (pose) {
    for (let i = 0; i < 9; ++i) e[1 + i] = pose.R[i];
    for (let i = 0; i < 3; ++i) e[10 + i] = pose.t[i];
  }
  e[13] = ms;
  if (pose && inliers) for (let i = 0; i < c.points; ++i) e[14 + i] = inliers[i] ? 1 : 0;
}

export async function createPnpScenario(): Promise<PnpScenario> {
  const m = await scenarioModule<PnpExports>(['lt_pnp_generate'], 'scenario');
  const w = m.wasm;
  if (typeof w.lt_pnp_generate !== 'function')
    throw new LambdaTwistError('WASM_LOAD_FAILED', 'the wasm module has no PnP scenario');
  const alloc = (bytes: number) => m.alloc(Math.max(8, bytes));
  const cstring = (p: number) => {
    let end = p;
    while (m.u8[end] !== 0) ++end;
    return new TextDecoder().decode(m.u8.subarray(p, end));
  };
  const tmp = alloc(8 * 8);
  const cases: PnpCase[] = [];
  for (let c = 0; c < w.lt_pnp_case_count(); ++c) {
    const name = w.lt_pnp_case(c, tmp);
    m.live();
    const v = m.f64.subarray(tmp / 8, tmp / 8 + 4);
    cases.push({
      index: c,
      name: cstring(name),
      points: v[0],
      outlierFraction: v[1],
      outliers: v[2],
      planar: v[3] !== 0,
      trialDoubles: 12 + 6 * v[0],
      estimateDoubles: 14 + v[0],
    });
  }
  w.lt_pnp_camera(tmp);
  m.live();
  const k = m.f64.slice(tmp / 8, tmp / 8 + 7);
  w.lt_free(tmp);
  const camera: PnpCamera = { fx: k[0], fy: k[1], cx: k[2], cy: k[3], width: k[4], height: k[5], noise: k[6] };
  const caseOf = (i: number) => {
    const c = cases[i];
    if (!c) throw new LambdaTwistError('INVALID_ARGUMENT', `no PnP case ${i} (0..${cases.length - 1})`);
    return c;
  };
  return {
    cases,
    camera,
    generate(caseIndex, seed, first, count) {
      m.live();
      const c = caseOf(caseIndex);
      for (const [v, what] of [
        [seed, 'seed'],
        [first, 'first'],
        [count, 'count'],
      ] as const) {
        if (!Number.isSafeInteger(v) || v < 0)
          throw new LambdaTwistError('INVALID_ARGUMENT', `${what} must be a non-negative integer, got ${v}`);
      }
      if (first + count > 2 ** 32) throw new LambdaTwistError('INVALID_ARGUMENT', 'trial indices must stay below 2^32');
      return generated(m, seed, count * c.trialDoubles, (lo, hi, out) =>
        w.lt_pnp_generate(caseIndex, lo, hi, first, count, out),
      );
    },
    score(caseIndex, trials, estimates) {
      m.live();
      const c = caseOf(caseIndex);
      const count = trials.length / c.trialDoubles;
      if (!Number.isInteger(count) || estimates.length !== count * c.estimateDoubles) {
        throw new LambdaTwistError(
          'WRONG_LENGTH',
          `trials (${trials.length}) and estimates (${estimates.length}) do not match case ${c.name}`,
        );
      }
      const run = w.lt_pnp_score_new(caseIndex);
      try {
        const scored = scoreInModule<PnpReport>(m, [trials, estimates], 0, ([t, e], _, out, cap) => {
          w.lt_pnp_score_add(run, t, e, count);
          return w.lt_pnp_score_report(run, out, cap);
        });
        return scored.report;
      } finally {
        w.lt_pnp_score_delete(run);
      }
    },
    dispose() {
      m.disposed = true;
    },
  };
}

// The camera-calibration bench scenario and scorer of the C++ core
// (cpp/include/lambdatwist/eval/calib_scenario.hpp), through their C ABI in the evaluation wasm
// module: problems are generated and every estimator's cameras are scored by the same code as in
// lambdatwist-native bench-calib. A problem is laid out as lambdatwist-native calib-generate
// writes it (docs/formats.md), so the same bytes go to the Python peers.
import { CALIB_CASE, CALIB_ESTIMATE, CALIB_SCENARIO, CALIB_SCORE, CAMERA } from '../abi.js';
import { describe, LambdaTwistError } from '../errors.js';
import type { EvalExports } from './evaluation.js';
import {
  checkGenerate,
  checkScoreInputs,
  clearedRecord,
  generated,
  scenarioWithConstants,
  scoreInModule,
} from './scenario-module.js';

interface CalibExports extends EvalExports {
  lt_calib_scenario(out: number): number;
  lt_calib_problem_doubles(views: number, points: number): number;
  lt_calib_generate(
    target: number,
    views: number,
    sigma: number,
    seedLo: number,
    seedHi: number,
    first: number,
    count: number,
    out: number,
  ): number;
  lt_calib_score(
    problems: number,
    doubles: number,
    estimates: number,
    count: number,
    perTrial: number,
    out: number,
    cap: number,
  ): number;
}

export type CalibTarget = 'marker' | 'chessboard';
const TARGETS: readonly CalibTarget[] = ['marker', 'chessboard'];

/** A case of the scenario: a target, the views per problem, the pixel noise. */
export interface CalibCase {
  target: CalibTarget;
  views: number;
  sigma: number;
  /** Points per view (the target's). */
  points: number;
}

/** The core's CalibReport; null where a value is infinite. */
export interface CalibReport {
  trials: number;
  /** No camera, or a ray error above the scenario's failPx. */
  failures: number;
  /** Problems whose focal error is within twice its stated deviation. */
  within_2sd: number;
  median_focal_rel: number | null;
  p90_focal_rel: number | null;
  median_ray_px: number | null;
  p90_ray_px: number | null;
  median_ms: number;
}

export interface CalibScores {
  report: CalibReport;
  /** Per problem (CALIB_SCORE.doubles each): focal error, ray error (px; +Infinity without a camera), failed, within 2 sd. */
  perTrial: Float64Array;
}

/** A problem's parts, as views into the problems array. */
export interface CalibProblemView {
  width: number;
  height: number;
  /** Per view its pixels (2n) and the target's points (3n, z = 0). */
  views: { pixels: Float64Array; points: Float64Array }[];
  /** The true camera: fx, fy, cx, cy, k1, k2, p1, p2, k3 (the camera layout). */
  camera: Float64Array;
}

export interface CalibScenario {
  readonly width: number;
  readonly height: number;
  /** A ray error above this (px) is a failure. */
  readonly failPx: number;
  /** The bench's cases. */
  readonly cases: readonly CalibCase[];
  /** Doubles of one problem of the case. */
  problemDoubles(c: CalibCase): number;
  /** Problems first .. first + count - 1 of the case, bit-identical to lambdatwist-native calib-generate (the default options). */
  generate(c: CalibCase, seed: number, first: number, count: number): Float64Array;
  /** Scores estimates (CALIB_ESTIMATE.doubles per problem) against the problems of the case they were made from. */
  score(c: CalibCase, problems: Float64Array, estimates: Float64Array): CalibScores;
  dispose(): void;
}

/** Problem k's parts (every problem of the array of the same case, `doubles` each). */
export function calibProblemView(problems: Float64Array, k: number, doubles: number): CalibProblemView {
  const o = k * doubles;
  const views = problems[o + 2];
  const n = problems[o + 3];
  const px = o + 3 + views + 7;
  const pts = px + 2 * n * views;
  return {
    width: problems[o],
    height: problems[o + 1],
    views: Array.from({ length: views }, (_, v) => ({
      pixels: problems.subarray(px + 2 * n * v, px + 2 * n * (v + 1)),
      points: problems.subarray(pts + 3 * n * v, pts + 3 * n * (v + 1)),
    })),
    camera: problems.subarray(pts + 3 * n * views, pts + 3 * n * views + CAMERA.doubles),
  };
}

/** Writes problem k's estimate: the camera (or null for none), the ms it took, and its focal's stated deviation (Infinity where none). */
export function writeCalibEstimate(
  out: Float64Array,
  k: number,
  camera: ArrayLike<number> | null,
  ms: number,
  focalSd = Number.POSITIVE_INFINITY,
): void {
  const e = clearedRecord(out, k, CALIB_ESTIMATE.doubles);
  const E = CALIB_ESTIMATE;
  if (camera) {
    e[E.ok] = 1;
    for (let i = 0; i < CAMERA.doubles; ++i) e[E.camera + i] = camera[i];
  }
  e[E.ms] = ms;
  e[E.focal_sd] = focalSd;
}

export async function createCalibScenario(): Promise<CalibScenario> {
  const S = CALIB_SCENARIO;
  const { m, w, v } = await scenarioWithConstants<CalibExports>('calibration scenario', 'lt_calib_scenario', S);
  const C = CALIB_CASE;
  const cases: CalibCase[] = [];
  for (let i = 0; i < v[S.case_count]; ++i) {
    const c = v.subarray(S.cases + i * C.doubles, S.cases + (i + 1) * C.doubles);
    cases.push({ target: TARGETS[c[C.target]], views: c[C.views], sigma: c[C.sigma], points: c[C.points] });
  }
  const problemDoubles = (c: CalibCase) => w.lt_calib_problem_doubles(c.views, c.points);
  const checkCase = (c: CalibCase) => {
    if (
      c === null ||
      typeof c !== 'object' ||
      !TARGETS.includes(c.target) ||
      !Number.isInteger(c.views) ||
      c.views < 1 ||
      c.views > 1000 ||
      c.points !== cases.find((x) => x.target === c.target)?.points
    )
      throw new LambdaTwistError('INVALID_ARGUMENT', `not a calibration case: ${describe(c)}`);
  };
  return {
    width: v[S.width],
    height: v[S.height],
    failPx: v[S.fail_px],
    cases,
    problemDoubles,
    generate(c, seed, first, n) {
      m.live();
      checkCase(c);
      checkGenerate(seed, c.sigma, first, n, 'problem');
      return generated(m, seed, n * problemDoubles(c), (lo, hi, out) =>
        w.lt_calib_generate(TARGETS.indexOf(c.target), c.views, c.sigma, lo, hi, first, n, out),
      );
    },
    score(c, problems, estimates) {
      m.live();
      checkCase(c);
      const n = problems.length / problemDoubles(c);
      checkScoreInputs(
        problems,
        estimates,
        n,
        n * CALIB_ESTIMATE.doubles,
        () =>
          `problems (${problems?.length} values: ${problemDoubles(c)} per problem) and estimates ` +
          `(${estimates?.length}: ${CALIB_ESTIMATE.doubles} per problem) do not match`,
      );
      return scoreInModule<CalibReport>(
        m,
        [problems, estimates],
        CALIB_SCORE.doubles * n,
        ([at, est], per, out, cap) => {
          const len = w.lt_calib_score(at, problems.length, est, n, per, out, cap);
          if (len < 0) throw new LambdaTwistError('WRONG_LENGTH', 'the problems are not those of the case');
          return len;
        },
      );
    },
    dispose() {
      m.disposed = true;
    },
  };
}

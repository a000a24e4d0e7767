// calibrateCamera and markerViews: argument checks, one copy into module memory, one call into
// the core (lambdatwist/calibration.hpp), one copy out.
import {
  CALIBRATION_OPTIONS,
  CALIBRATION_RESULT,
  CALIBRATION_STATUS,
  CALIBRATION_VIEW,
  CAMERA,
  DISTORTION_MODEL,
} from './abi.js';
import { describe, LambdaTwistError, type StatusErrors, statusError } from './errors.js';
import { poseAt } from './pose.js';
import { GrowingBlock, type ModuleAccess, writeCorners } from './robust.js';
import type { MarkerCorners } from './robust-types.js';
import type { LambdaTwist } from './solver.js';
import type { CalibrationView, DistortionModel, FullCamera } from './calibration-types.js';

// The call this file implements: its options, result and views are typed as LambdaTwist's.
type Calibrate = LambdaTwist['calibrateCamera'];

// The option names of the distortion models, in the core's order (wasm/abi.json).
const MODELS: readonly DistortionModel[] = ['none', 'k1', 'k1k2', 'k1k2p1p2', 'full'];
if (MODELS.length !== DISTORTION_MODEL.length) throw new Error('calibration: DISTORTION_MODEL changed');

// CalibrationStatus (calibration.hpp) -> error code; index 0 is ok.
const STATUS_ERRORS: StatusErrors<(typeof CALIBRATION_STATUS)[number]> = {
  ok: ['INVALID_ARGUMENT', 'ok'],
  no_views: ['TOO_FEW_POINTS', 'no views'],
  too_few_points: ['TOO_FEW_POINTS', 'a view has fewer than 4 points'],
  non_finite_input: ['NON_FINITE', 'a pixel or a point is NaN or infinite'],
  non_planar_points: ['INVALID_ARGUMENT', 'every target point must have z = 0 (a planar target)'],
  degenerate_points: ['DEGENERATE', "a view's points or pixels are collinear or coincide: no homography"],
  invalid_image_size: ['INVALID_ARGUMENT', 'width and height must be finite and > 0'],
  invalid_argument: ['INVALID_ARGUMENT', 'an option is out of range'],
  underdetermined: ['TOO_FEW_POINTS', 'more parameters than residuals: more views or points, or a smaller model'],
  degenerate_views: [
    'DEGENERATE',
    'the views do not determine a camera (e.g. only frontal views: tilt the target by 15 degrees or more)',
  ],
  no_convergence: ['NO_MODEL', 'the fit did not converge to a camera with every point in front of it'],
};

const CAMERA_KEYS = ['fx', 'fy', 'cx', 'cy', 'k1', 'k2', 'p1', 'p2', 'k3'] as const;

function cameraAt(f: Float64Array, at: number): FullCamera {
  const c = {} as FullCamera;
  for (const k of CAMERA_KEYS) c[k] = f[at + CAMERA[k]];
  return c;
}

function isNumbers(v: unknown): v is ArrayLike<number> {
  return Array.isArray(v) || (ArrayBuffer.isView(v) && !(v instanceof DataView));
}

function writeOptions(f: Float64Array, at: number, options: Parameters<Calibrate>[2]): void {
  if (options !== undefined && (options === null || typeof options !== 'object'))
    throw new LambdaTwistError('INVALID_ARGUMENT', 'options must be an object');
  const o = options ?? {};
  const bool = (v: unknown, name: string, fallback: boolean): number => {
    if (v === undefined) return fallback ? 1 : 0;
    if (typeof v !== 'boolean') throw new LambdaTwistError('INVALID_ARGUMENT', `options.${name} must be a boolean`);
    return v ? 1 : 0;
  };
  const num = (v: unknown, name: string, fallback: number): number => {
    if (v === undefined) return fallback;
    if (typeof v !== 'number' || Number.isNaN(v))
      throw new LambdaTwistError('INVALID_ARGUMENT', `options.${name} must be a number`);
    return v;
  };
  const model = MODELS.indexOf(o.distortion ?? 'k1k2');
  if (model < 0)
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `options.distortion must be one of ${MODELS.join(', ')}, got ${describe(o.distortion)}`,
    );
  const iterations = num(o.maxIterations, 'maxIterations', 100);
  if (!Number.isInteger(iterations) || iterations < 1 || iterations > 2147483647)
    throw new LambdaTwistError('INVALID_ARGUMENT', `options.maxIterations must be an integer >= 1, got ${iterations}`);
  const k = CALIBRATION_OPTIONS;
  f[at + k.fix_aspect_ratio] = bool(o.fixAspectRatio, 'fixAspectRatio', true);
  f[at + k.fix_principal_point] = bool(o.fixPrincipalPoint, 'fixPrincipalPoint', false);
  f[at + k.distortion] = model;
  f[at + k.reduce_model] = bool(o.reduceModel, 'reduceModel', true);
  f[at + k.principal_point_prior] = num(o.principalPointPrior, 'principalPointPrior', 0.01);
  f[at + k.outlier_ratio] = num(o.outlierRatio, 'outlierRatio', 16);
  f[at + k.max_iterations] = iterations;
}

/** The calibration call's buffers in module memory, grown on demand. */
export class CalibrationCalls {
  private readonly m: ModuleAccess;
  // float64 items.
  private readonly block: GrowingBlock;

  constructor(m: ModuleAccess) {
    this.m = m;
    this.block = new GrowingBlock(m, 1024, (doubles) => doubles * 8);
  }

  calibrate(...[views, image, options]: Parameters<Calibrate>): ReturnType<Calibrate> {
    this.m.live();
    if (!Array.isArray(views))
      throw new LambdaTwistError('INVALID_ARGUMENT', `views must be an array, got ${describe(views)}`);
    if (
      image === null ||
      typeof image !== 'object' ||
      typeof image.width !== 'number' ||
      typeof image.height !== 'number'
    )
      throw new LambdaTwistError('INVALID_ARGUMENT', 'the image must be { width, height } in pixels');
    const counts: number[] = [];
    let total = 0;
    for (const [i, v] of views.entries()) {
      if (v === null || typeof v !== 'object' || !isNumbers(v.pixels) || !isNumbers(v.points))
        throw new LambdaTwistError('INVALID_ARGUMENT', `views[${i}] must be { pixels (2n numbers), points (3n) }`);
      const n = v.points.length / 3;
      if (v.pixels.length % 2 !== 0 || v.points.length % 3 !== 0 || v.pixels.length / 2 !== n)
        throw new LambdaTwistError(
          'WRONG_LENGTH',
          `views[${i}]: need 2 pixel and 3 point values per point, got ${v.pixels.length} and ${v.points.length}`,
        );
      counts.push(n);
      total += n;
    }
    // Layout in doubles: pixels (2 total), points (3 total), counts (int32, as doubles' room),
    // options, result, the views' results.
    const nv = views.length;
    const countDoubles = Math.ceil(nv / 2);
    const size =
      5 * total +
      countDoubles +
      CALIBRATION_OPTIONS.doubles +
      CALIBRATION_RESULT.doubles +
      nv * CALIBRATION_VIEW.doubles;
    const base = this.block.reserve(size) / 8;
    const px = base,
      pts = px + 2 * total,
      cnt = pts + 3 * total,
      opt = cnt + countDoubles,
      res = opt + CALIBRATION_OPTIONS.doubles,
      out = res + CALIBRATION_RESULT.doubles;
    this.m.live();
    const f = this.m.f64();
    writeOptions(f, opt, options);
    let o = 0;
    for (const v of views) {
      const n = v.points.length / 3;
      for (let j = 0; j < 2 * n; ++j) f[px + 2 * o + j] = Number(v.pixels[j]);
      for (let j = 0; j < 3 * n; ++j) f[pts + 3 * o + j] = Number(v.points[j]);
      o += n;
    }
    new Int32Array(f.buffer, cnt * 8, nv).set(counts);
    const status = this.m.wasm.lt_calibrate_camera(
      px * 8,
      pts * 8,
      cnt * 8,
      nv,
      image.width,
      image.height,
      opt * 8,
      res * 8,
      out * 8,
    );
    this.m.live();
    if (status !== 0) throw statusError(CALIBRATION_STATUS, STATUS_ERRORS, status);
    const g = this.m.f64();
    const R = CALIBRATION_RESULT;
    const viewResults: ReturnType<Calibrate>['views'] = [];
    for (let k = 0; k < nv; ++k) {
      const at = out + k * CALIBRATION_VIEW.doubles;
      viewResults.push({
        pose: poseAt(g, at + CALIBRATION_VIEW.pose),
        rms: g[at + CALIBRATION_VIEW.rms],
        used: g[at + CALIBRATION_VIEW.used] !== 0,
      });
    }
    return {
      camera: cameraAt(g, res + R.camera),
      stddev: cameraAt(g, res + R.stddev),
      distortion: MODELS[g[res + R.distortion]] ?? 'none',
      principalPointEstimated: g[res + R.principal_point_estimated] !== 0,
      rms: g[res + R.rms],
      sigma: g[res + R.sigma],
      degreesOfFreedom: g[res + R.degrees_of_freedom],
      iterations: g[res + R.iterations],
      viewsUsed: g[res + R.views_used],
      views: viewResults,
    };
  }

  dispose(): void {
    this.block.dispose();
  }
}

/**
 * Calibration views of one square marker of side `size` from its corners in each frame, in
 * solveSquareMarker's order: the target points (-s/2, s/2, 0), (s/2, s/2, 0), (s/2, -s/2, 0),
 * (-s/2, -s/2, 0) with s = size. Throws LambdaTwistError: INVALID_ARGUMENT (size not a finite
 * number > 0, corners not numbers), WRONG_LENGTH (corners not 8 numbers or 4 [u, v] pairs).
 */
export function markerViews(cornersList: readonly MarkerCorners[], size: number): CalibrationView[] {
  if (!Array.isArray(cornersList))
    throw new LambdaTwistError('INVALID_ARGUMENT', `cornersList must be an array, got ${describe(cornersList)}`);
  if (typeof size !== 'number' || !(size > 0) || !Number.isFinite(size))
    throw new LambdaTwistError('INVALID_ARGUMENT', `size must be a finite number > 0, got ${describe(size)}`);
  const h = size / 2;
  return cornersList.map((corners) => {
    const pixels = new Float64Array(8);
    writeCorners(pixels, 0, corners);
    const points = new Float64Array([-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0]);
    return { pixels, points };
  });
}

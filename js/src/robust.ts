// estimateAbsolutePose, refinePose, solveP4P, solveSquareMarker and solvePlanarP4P: argument
// checks, one copy into module memory, one call into the core (lambdatwist/robust_pose.hpp,
// lambdatwist/marker.hpp), one copy out.
import { CAMERA, MARKER_POSE, PNP_STATUS, RANSAC_OPTIONS, RANSAC_STATS, ROBUST_LOSS } from './abi.js';
import {
  describe,
  LambdaTwistError,
  type LambdaTwistErrorCode,
  type StatusErrors,
  statusEntry,
  statusError,
} from './errors.js';
import type { WasmExports } from './loader.js';
import { POSE_DOUBLES, poseAt, type Pose, type PoseInput } from './pose.js';
import type { Camera, MarkerCorners, MarkerPose, RansacOptions, RansacResult } from './robust-types.js';
import type { LambdaTwist } from './solver.js';

// A planar call's pose in module memory (lt_solve_square_marker, lt_solve_planar_p4p): the
// 19-double pose, then its rms error (wasm/abi.json's marker_pose).
const MARKER_DOUBLES: number = MARKER_POSE.doubles;
// The planar calls' fixed block in module memory, in doubles: pixels (8), points (12), camera
// (9), then two poses out.
const MK_PX = 0,
  MK_PTS = 8,
  MK_CAM = 20,
  MK_OUT = MK_CAM + CAMERA.doubles,
  MK_DOUBLES = MK_OUT + 2 * MARKER_DOUBLES;

/** What the robust calls need from their solver: the module, fresh views, allocation. */
export interface ModuleAccess {
  readonly wasm: WasmExports;
  /** Throws after dispose(); remakes the views after memory growth. */
  live(): void;
  f64(): Float64Array;
  u8(): Uint8Array;
  alloc(bytes: number): number;
}

const LOSSES = ROBUST_LOSS;
// PnPStatus (robust_pose.hpp) -> error code; index 0 is ok.
const STATUS_ERRORS: StatusErrors<(typeof PNP_STATUS)[number]> = {
  ok: ['INVALID_ARGUMENT', 'ok'],
  too_few_points: ['TOO_FEW_POINTS', 'at least 4 correspondences are needed'],
  non_finite_input: ['NON_FINITE', 'a pixel, point or pose value is NaN or infinite'],
  degenerate_points: ['DEGENERATE', 'the 3D points are all identical or collinear (or a bearing is zero)'],
  invalid_camera: ['INVALID_CAMERA', 'fx and fy must be finite and > 0, cx, cy and the distortion finite'],
  invalid_argument: ['INVALID_ARGUMENT', 'an option is out of range (or refinePose: initial.R is not a rotation)'],
  no_model: ['NO_MODEL', 'no pose has 4 or more inliers'],
};
// The same statuses with what they mean for the planar calls (marker.hpp).
const MARKER_ERRORS: StatusErrors<(typeof PNP_STATUS)[number]> = {
  ok: ['NO_MODEL', 'no pose'],
  too_few_points: ['TOO_FEW_POINTS', 'exactly 4 correspondences are needed'],
  non_finite_input: ['NON_FINITE', 'a pixel, a point or the marker size is NaN or infinite'],
  degenerate_points: [
    'DEGENERATE',
    'three of the four points are on one line (or the 3D points are identical or collinear): no homography',
  ],
  invalid_camera: ['INVALID_CAMERA', 'fx and fy must be finite and > 0, cx, cy and the distortion finite'],
  invalid_argument: [
    'INVALID_ARGUMENT',
    'the marker size must be > 0 (solvePlanarP4P: the 3D points must be coplanar)',
  ],
  no_model: [
    'NO_MODEL',
    'no refined pose has all four points in front of the camera (or a pixel cannot be undistorted)',
  ],
};
/** The error code solveSquareMarker throws for a non-ok PnPStatus value. */
export function markerStatusCode(status: number): LambdaTwistErrorCode {
  return statusEntry(PNP_STATUS, MARKER_ERRORS, status)[0];
}
const CAMERA_KEYS = [
  'fx',
  'fy',
  'cx',
  'cy',
  'k1',
  'k2',
  'p1',
  'p2',
  'k3',
] as const satisfies readonly (keyof typeof CAMERA)[];
const DISTORTION_KEYS: ReadonlySet<string> = new Set(['k1', 'k2', 'p1', 'p2', 'k3']);

// Module-memory layout for up to `capacity` points, in doubles from the base: observations
// (3n, room for bearings), points (3n), camera (9), options (8), pose out (19), initial pose
// (19), stats (4); then the inlier mask (n bytes).
const FIXED = CAMERA.doubles + RANSAC_OPTIONS.doubles + 2 * POSE_DOUBLES + RANSAC_STATS.doubles;

/**
 * A block of module memory for up to `capacity` items, `bytes(capacity)` long: grown on demand
 * (the old block freed first) to the items asked for, twice the old capacity, or `least`,
 * whichever is most; freed by dispose().
 */
export class GrowingBlock {
  private readonly m: ModuleAccess;
  private readonly least: number;
  private readonly bytes: (capacity: number) => number;
  private ptr = 0;
  private items = 0;

  constructor(m: ModuleAccess, least: number, bytes: (capacity: number) => number) {
    this.m = m;
    this.least = least;
    this.bytes = bytes;
  }

  /** The items the block has room for. */
  get capacity(): number {
    return this.items;
  }

  /** The block's byte address, with room for n items. */
  reserve(n: number): number {
    if (n > this.items) {
      const capacity = Math.max(n, 2 * this.items, this.least);
      this.dispose();
      this.ptr = this.m.alloc(this.bytes(capacity));
      this.items = capacity;
    }
    return this.ptr;
  }

  dispose(): void {
    if (this.ptr !== 0) this.m.wasm.lt_free(this.ptr);
    this.ptr = 0;
    this.items = 0;
  }
}

export class RobustCalls {
  private readonly m: ModuleAccess;
  private readonly block: GrowingBlock;
  private markerPtr = 0;

  constructor(m: ModuleAccess) {
    this.m = m;
    this.block = new GrowingBlock(m, 64, (capacity) => (6 * capacity + FIXED) * 8 + capacity);
  }

  // Offsets (in doubles, except inliers in bytes) for n points.
  private layout(n: number) {
    const base = this.block.reserve(n) / 8;
    const capacity = this.block.capacity;
    const obs = base,
      pts = base + 3 * capacity,
      cam = pts + 3 * capacity;
    const opt = cam + CAMERA.doubles,
      pose = opt + RANSAC_OPTIONS.doubles,
      initial = pose + POSE_DOUBLES,
      stats = initial + POSE_DOUBLES;
    return { obs, pts, cam, opt, pose, initial, stats, inliers: (stats + RANSAC_STATS.doubles) * 8 };
  }

  private points(points2D: Float64Array, points3D: Float64Array, dims: number): number {
    if (!isNumberArray(points2D) || !isNumberArray(points3D)) {
      throw new LambdaTwistError('INVALID_ARGUMENT', `points must be Float64Arrays (${dims} and 3 values per point)`);
    }
    if (points2D.length % dims !== 0 || points3D.length % 3 !== 0 || points2D.length / dims !== points3D.length / 3) {
      throw new LambdaTwistError(
        'WRONG_LENGTH',
        `need ${dims} observation and 3 point values per correspondence, got ${points2D.length} and ${points3D.length}`,
      );
    }
    const n = points3D.length / 3;
    if (n < 4) throw new LambdaTwistError('TOO_FEW_POINTS', `at least 4 correspondences are needed, got ${n}`);
    return n;
  }

  private writeInputs(
    L: Layout,
    obs: Float64Array,
    pts: Float64Array,
    camera: Camera | null,
    options: RansacOptions | undefined,
  ): void {
    this.m.live();
    const f = this.m.f64();
    f.set(obs, L.obs);
    f.set(pts, L.pts);
    if (camera) writeCamera(f, L.cam, camera);
    writeOptions(f, L.opt, options);
  }

  private finish(status: number, L: Layout, n: number): RansacResult {
    this.m.live();
    checkStatus(status);
    const f = this.m.f64();
    return {
      pose: poseAt(f, L.pose),
      inliers: this.m.u8().slice(L.inliers, L.inliers + n),
      numInliers: f[L.stats + RANSAC_STATS.num_inliers],
      iterations: f[L.stats + RANSAC_STATS.iterations],
      refinements: f[L.stats + RANSAC_STATS.refinements],
      score: f[L.stats + RANSAC_STATS.score],
    };
  }

  estimate(...[points2D, points3D, camera, options]: Parameters<LambdaTwist['estimateAbsolutePose']>): RansacResult {
    return this.ransac(2, points2D, points3D, camera, null, options, (p, n) =>
      this.m.wasm.lt_estimate_absolute_pose(p.obs, p.pts, n, p.cam, p.opt, p.pose, p.inliers, p.stats),
    );
  }

  estimateBearings(
    ...[bearings, points3D, options]: Parameters<LambdaTwist['estimateAbsolutePoseBearings']>
  ): RansacResult {
    return this.ransac(3, bearings, points3D, null, null, options, (p, n) =>
      this.m.wasm.lt_estimate_absolute_pose_bearings(p.obs, p.pts, n, p.opt, p.pose, p.inliers, p.stats),
    );
  }

  refine(...[points2D, points3D, camera, initial, options]: Parameters<LambdaTwist['refinePose']>): RansacResult {
    return this.ransac(2, points2D, points3D, camera, { pose: initial }, options, (p, n) =>
      this.m.wasm.lt_refine_pose(p.obs, p.pts, n, p.cam, p.opt, p.initial, p.pose, p.inliers, p.stats),
    );
  }

  // The robust calls' steps: the points checked (dims observation values each: 2 a pixel, 3 a
  // bearing), with pixels the camera, then refinePose's initial pose (null: the estimators);
  // everything copied in, `call` given the layout's byte addresses, its status checked.
  private ransac(
    dims: 2 | 3,
    obs: Float64Array,
    pts: Float64Array,
    camera: Camera | null,
    initial: { pose: PoseInput } | null,
    options: RansacOptions | undefined,
    call: (p: Layout, n: number) => number,
  ): RansacResult {
    this.m.live();
    const n = this.points(obs, pts, dims);
    if (dims === 2) checkCamera(camera as Camera);
    if (initial !== null) checkInitial(initial.pose);
    const L = this.layout(n);
    this.writeInputs(L, obs, pts, camera, options);
    if (initial !== null) {
      const f = this.m.f64();
      f.set(initial.pose.R, L.initial);
      f.set(initial.pose.t, L.initial + 9);
    }
    return this.finish(call(addresses(L), n), L, n);
  }

  // solveP4P's and solvePlanarP4P's checks (`name` the call's): the points, exactly four of
  // them, the camera.
  private fourPoints(name: string, points2D: Float64Array, points3D: Float64Array, camera: Camera): void {
    this.m.live();
    const n = this.points(points2D, points3D, 2);
    if (n !== 4)
      throw new LambdaTwistError('WRONG_LENGTH', `${name} needs exactly 4 correspondences (8 and 12 values), got ${n}`);
    checkCamera(camera);
  }

  p4p(points2D: Float64Array, points3D: Float64Array, camera: Camera): Pose {
    this.fourPoints('solveP4P', points2D, points3D, camera);
    const L = this.layout(4);
    this.writeInputs(L, points2D, points3D, camera, undefined);
    const p = addresses(L);
    const s = this.m.wasm.lt_solve_p4p(p.obs, p.pts, p.cam, p.pose);
    this.m.live();
    checkStatus(s);
    return poseAt(this.m.f64(), L.pose);
  }

  squareMarker(corners: MarkerCorners, size: number, camera: Camera): MarkerPose[] {
    this.m.live();
    if (typeof size !== 'number')
      throw new LambdaTwistError('INVALID_ARGUMENT', `size must be a number, got ${describe(size)}`);
    checkCamera(camera);
    const at = this.markerBlock();
    const f = this.m.f64();
    writeCorners(f, at + MK_PX, corners);
    writeCamera(f, at + MK_CAM, camera);
    const r = this.m.wasm.lt_solve_square_marker((at + MK_PX) * 8, size, (at + MK_CAM) * 8, (at + MK_OUT) * 8);
    return this.markerPoses(r, at);
  }

  planarP4P(points2D: Float64Array, points3D: Float64Array, camera: Camera): MarkerPose[] {
    this.fourPoints('solvePlanarP4P', points2D, points3D, camera);
    const at = this.markerBlock();
    const f = this.m.f64();
    f.set(points2D, at + MK_PX);
    f.set(points3D, at + MK_PTS);
    writeCamera(f, at + MK_CAM, camera);
    const r = this.m.wasm.lt_solve_planar_p4p(
      (at + MK_PX) * 8,
      (at + MK_PTS) * 8,
      (at + MK_CAM) * 8,
      (at + MK_OUT) * 8,
    );
    return this.markerPoses(r, at);
  }

  // The planar calls' block (allocated once), in doubles from the start of memory; the views are live.
  private markerBlock(): number {
    if (this.markerPtr === 0) this.markerPtr = this.m.alloc(MK_DOUBLES * 8);
    this.m.live();
    return this.markerPtr / 8;
  }

  private markerPoses(r: number, at: number): MarkerPose[] {
    this.m.live();
    const count = r & 15,
      status = r >> 4;
    if (count === 0 || count > 2 || status !== 0) {
      throw statusError(PNP_STATUS, MARKER_ERRORS, status);
    }
    const f = this.m.f64();
    const o = at + MK_OUT;
    return count === 1 ? [markerPoseAt(f, o)] : [markerPoseAt(f, o), markerPoseAt(f, o + MARKER_DOUBLES)];
  }

  dispose(): void {
    this.block.dispose();
    if (this.markerPtr !== 0) this.m.wasm.lt_free(this.markerPtr);
    this.markerPtr = 0;
  }
}

type Layout = ReturnType<RobustCalls['layout']>;
// The same blocks by byte address, as the C ABI takes them (inliers is one already).
function addresses(L: Layout): Layout {
  const { obs, pts, cam, opt, pose, initial, stats, inliers } = L;
  return {
    obs: obs * 8,
    pts: pts * 8,
    cam: cam * 8,
    opt: opt * 8,
    pose: pose * 8,
    initial: initial * 8,
    stats: stats * 8,
    inliers,
  };
}

// refinePose's initial pose: a Pose { R (9), t (3) } of numbers.
function checkInitial(initial: PoseInput): void {
  if (initial === null || typeof initial !== 'object' || !isNumberArray(initial.R) || !isNumberArray(initial.t)) {
    throw new LambdaTwistError('INVALID_ARGUMENT', 'initial must be a Pose { R (9), t (3) }');
  }
  if (initial.R.length !== 9 || initial.t.length !== 3) {
    throw new LambdaTwistError(
      'WRONG_LENGTH',
      `initial.R needs 9 values and initial.t 3, got ${initial.R.length} and ${initial.t.length}`,
    );
  }
}

// Throws the LambdaTwistError of a non-zero PnPStatus returned by the core.
function checkStatus(status: number): void {
  if (status !== 0) {
    throw statusError(PNP_STATUS, STATUS_ERRORS, status);
  }
}

// Float64Array is the documented input; any other numeric typed array or plain array is
// copied the same way (non-numbers become NaN, which the core reports as NON_FINITE).
function isNumberArray(v: unknown): v is Float64Array {
  if (Array.isArray(v)) return true;
  return (
    ArrayBuffer.isView(v) && !(v instanceof DataView) && !(v instanceof BigInt64Array) && !(v instanceof BigUint64Array)
  );
}

// The pose and rms error stored at f[o .. o + MARKER_DOUBLES), copied into a plain object.
export function markerPoseAt(f: Float64Array, o: number): MarkerPose {
  const p = poseAt(f, o + MARKER_POSE.pose);
  return { R: p.R, t: p.t, q: p.q, center: p.center, rmsError: f[o + MARKER_POSE.rms_error] };
}

// Four corners, 8 numbers or four [u, v] pairs, into f[at .. at + 8) (solveSquareMarker and the
// marker tracker). Non-numbers are INVALID_ARGUMENT; NaN and infinities are left to the core
// (NON_FINITE).
export function writeCorners(f: Float64Array, at: number, corners: MarkerCorners): void {
  if (corners instanceof Float64Array && corners.length === 8) {
    f.set(corners, at);
    return;
  }
  if (corners === null || typeof corners !== 'object' || typeof corners.length !== 'number') {
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `corners must be 8 numbers or 4 [u, v] pairs, got ${describe(corners)}`,
    );
  }
  const nested = Array.isArray(corners) && corners.some((p) => typeof p === 'object' && p !== null);
  if (nested ? corners.length !== 4 : corners.length !== 8) {
    throw new LambdaTwistError(
      'WRONG_LENGTH',
      `corners needs 8 numbers or 4 [u, v] pairs, got length ${corners.length}`,
    );
  }
  for (let i = 0; i < 4; ++i) {
    let u: unknown, v: unknown;
    if (nested) {
      const p = (corners as readonly ArrayLike<number>[])[i];
      if (p === null || typeof p !== 'object')
        throw new LambdaTwistError('INVALID_ARGUMENT', `corners[${i}] must be [u, v], got ${describe(p)}`);
      if (p.length !== 2)
        throw new LambdaTwistError(
          'WRONG_LENGTH',
          `corners[${i}] must have 2 numbers, got length ${describe(p.length)}`,
        );
      u = p[0];
      v = p[1];
    } else {
      u = (corners as ArrayLike<number>)[2 * i];
      v = (corners as ArrayLike<number>)[2 * i + 1];
    }
    if (typeof u !== 'number' || typeof v !== 'number')
      throw new LambdaTwistError('INVALID_ARGUMENT', 'corners must hold numbers');
    f[at + 2 * i] = u;
    f[at + 2 * i + 1] = v;
  }
}

export function checkCamera(camera: Camera): void {
  if (camera === null || typeof camera !== 'object') {
    throw new LambdaTwistError('INVALID_CAMERA', 'camera must be { fx, fy, cx, cy, k1?, k2?, p1?, p2?, k3? }');
  }
  const c = camera;
  // The common case in one expression (this runs on every call); the loop only finds the key.
  if (
    typeof c.fx === 'number' &&
    typeof c.fy === 'number' &&
    typeof c.cx === 'number' &&
    typeof c.cy === 'number' &&
    (c.k1 === undefined || typeof c.k1 === 'number') &&
    (c.k2 === undefined || typeof c.k2 === 'number') &&
    (c.p1 === undefined || typeof c.p1 === 'number') &&
    (c.p2 === undefined || typeof c.p2 === 'number') &&
    (c.k3 === undefined || typeof c.k3 === 'number')
  )
    return;
  for (const key of CAMERA_KEYS) {
    const v = camera[key];
    if (DISTORTION_KEYS.has(key) && v === undefined) continue;
    if (typeof v !== 'number')
      throw new LambdaTwistError('INVALID_CAMERA', `camera.${key} must be a number, got ${typeof v}`);
  }
}

export function writeCamera(f: Float64Array, at: number, c: Camera): void {
  f[at + CAMERA.fx] = c.fx;
  f[at + CAMERA.fy] = c.fy;
  f[at + CAMERA.cx] = c.cx;
  f[at + CAMERA.cy] = c.cy;
  f[at + CAMERA.k1] = c.k1 ?? 0;
  f[at + CAMERA.k2] = c.k2 ?? 0;
  f[at + CAMERA.p1] = c.p1 ?? 0;
  f[at + CAMERA.p2] = c.p2 ?? 0;
  f[at + CAMERA.k3] = c.k3 ?? 0;
}

function writeOptions(f: Float64Array, at: number, o: RansacOptions | undefined): void {
  if (o !== undefined && (o === null || typeof o !== 'object')) {
    throw new LambdaTwistError('INVALID_ARGUMENT', 'options must be an object');
  }
  const opt = o ?? {};
  const num = (v: unknown, name: string, fallback: number): number => {
    if (v === undefined) return fallback;
    if (typeof v !== 'number' || Number.isNaN(v))
      throw new LambdaTwistError('INVALID_ARGUMENT', `options.${name} must be a number`);
    return v;
  };
  const int = (v: unknown, name: string, fallback: number): number => {
    const x = num(v, name, fallback);
    if (!Number.isInteger(x) || x < 0 || x > 2147483647) {
      throw new LambdaTwistError('INVALID_ARGUMENT', `options.${name} must be an integer in [0, 2^31), got ${x}`);
    }
    return x;
  };
  const seed = num(opt.seed, 'seed', 0);
  if (!Number.isSafeInteger(seed) || seed < 0) {
    throw new LambdaTwistError('INVALID_ARGUMENT', `options.seed must be a non-negative safe integer, got ${seed}`);
  }
  const loss = opt.loss ?? 'truncated';
  const lossIndex = LOSSES.indexOf(loss);
  if (lossIndex < 0)
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `options.loss must be one of ${LOSSES.join(', ')}, got ${String(loss)}`,
    );
  if (opt.refine !== undefined && typeof opt.refine !== 'boolean') {
    throw new LambdaTwistError('INVALID_ARGUMENT', 'options.refine must be a boolean');
  }
  const k = RANSAC_OPTIONS;
  f[at + k.threshold] = num(opt.threshold, 'threshold', 4);
  f[at + k.confidence] = num(opt.confidence, 'confidence', 0.9999);
  f[at + k.min_iterations] = int(opt.minIterations, 'minIterations', 0);
  f[at + k.max_iterations] = int(opt.maxIterations, 'maxIterations', 10000);
  f[at + k.seed_lo] = seed % 2 ** 32;
  f[at + k.seed_hi] = Math.floor(seed / 2 ** 32);
  f[at + k.loss] = lossIndex;
  f[at + k.refine] = opt.refine === false ? 0 : 1;
}

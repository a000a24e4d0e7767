// The solver object: typed arrays in, typed arrays out, one crossing into wasm per call.
import { P3P_STATUS as ABI_P3P_STATUS } from './abi.js';
import { CalibrationCalls } from './calibration.js';
import type { CalibrationOptions, CalibrationResult, CalibrationView } from './calibration-types.js';
import { describe, jsArray, LambdaTwistError } from './errors.js';
import { type ModuleAccess, RobustCalls } from './robust.js';
import type {
  Camera,
  MarkerCorners,
  MarkerPose,
  MarkerTracker,
  MarkerTrackerOptions,
  RansacOptions,
  RansacResult,
} from './robust-types.js';
import { MarkerTrackers } from './tracker.js';
import {
  defaultModule,
  loadModule,
  ModuleMemory,
  simdSupported,
  wasmAlloc,
  type WasmExports,
  type WasmSource,
} from './loader.js';

import { POSE_DOUBLES, poseAt, type Pose, type PoseInput } from './pose.js';
export { POSE_DOUBLES, POSE_R, POSE_T, POSE_Q, POSE_CENTER } from './pose.js';
export type { Pose, PoseInput } from './pose.js';
const PROBLEM_POSES = 4 * POSE_DOUBLES;

/** Why a solve returned what it did (the core's P3PStatus). */
export type P3PStatus =
  | 'ok'
  | 'no_solution'
  | 'non_finite_input'
  | 'zero_bearing'
  | 'parallel_bearings'
  | 'coincident_points'
  | 'collinear_points'
  | 'invalid_argument';
export const P3P_STATUS: readonly P3PStatus[] = ABI_P3P_STATUS;

/** Pinhole intrinsics: pixel (u, v) has the bearing ((u - cx) / fx, (v - cy) / fy, 1). */
export interface Intrinsics {
  fx: number;
  fy: number;
  cx: number;
  cy: number;
}

/**
 * Three 3-vectors: [[x, y, z], [x, y, z], [x, y, z]] or a flat array of 9 numbers. Any array of
 * vectors type-checks (a `number[][]` too); other than three is a WRONG_LENGTH error at run time.
 */
export type Points3 = ArrayLike<number> | readonly ArrayLike<number>[];
/** Three 2-vectors (pixels): [[u, v], [u, v], [u, v]] or a flat array of 6 numbers. */
export type Points2 = ArrayLike<number> | readonly ArrayLike<number>[];

/** How a batch is solved. */
export interface BatchOptions {
  /**
   * false (default): two problems per SIMD vector (the C++ core's p3p_batch). true: one at a
   * time, as solveP3P (in the SIMD module on the batch solver's lanes, one problem in both).
   * Both return the same poses bit for bit; one at a time is there for comparisons. In the
   * baseline (non-SIMD) module both are the scalar loop.
   */
  scalar?: boolean;
}

/** Results of a batch, in caller-reusable flat arrays. */
export interface BatchResult {
  /** Number of problems this result has room for. */
  readonly capacity: number;
  /** Problems solved in the last call. */
  size: number;
  /** Poses per problem (0..4). */
  counts: Uint8Array;
  /** P3P_STATUS index per problem. */
  status: Uint8Array;
  /** Problem i's pose k at (4 i + k) * POSE_DOUBLES. */
  poses: Float64Array;
  /** Poses in the last call, all problems together. */
  total: number;
}

export function createBatchResult(capacity: number): BatchResult {
  if (!Number.isSafeInteger(capacity) || capacity < 0) {
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `capacity must be a non-negative integer, got ${describe(capacity)}`,
    );
  }
  return {
    capacity,
    size: 0,
    counts: jsArray(Uint8Array, capacity),
    status: jsArray(Uint8Array, capacity),
    poses: jsArray(Float64Array, capacity * PROBLEM_POSES),
    total: 0,
  };
}

function isBatchResult(v: unknown): v is BatchResult {
  const r = v as BatchResult;
  return (
    typeof v === 'object' &&
    v !== null &&
    r.counts instanceof Uint8Array &&
    r.status instanceof Uint8Array &&
    r.poses instanceof Float64Array
  );
}

/**
 * Problems and results in the module's memory (see LambdaTwist.createBatch). The arrays are
 * views; read them through these properties each time rather than keeping them, since they are
 * remade when the module's memory grows.
 */
export interface Batch {
  readonly capacity: number;
  /** 9 values per problem: y1, y2, y3. */
  readonly bearings: Float64Array;
  /** 9 values per problem: x1, x2, x3. */
  readonly points: Float64Array;
  readonly counts: Uint8Array;
  readonly status: Uint8Array;
  /** Problem i's pose k at (4 i + k) * POSE_DOUBLES. */
  readonly poses: Float64Array;
  /** Problems and poses of the last solveBatch. */
  readonly size: number;
  readonly total: number;
  /** Frees the batch's memory; its arrays must not be used afterwards. */
  dispose(): void;
}

export interface InitOptions {
  /** 'auto' (default): the SIMD module where the engine supports it, else the baseline one. */
  simd?: boolean | 'auto';
  /** Where to load the module from (default: the .wasm file next to this script). */
  wasm?: WasmSource;
  /** Degenerate geometry: an empty result (default) or a LambdaTwistError('DEGENERATE'). */
  degenerate?: 'empty' | 'throw';
}

export interface LambdaTwist {
  /** Whether the SIMD build was loaded. */
  readonly simd: boolean;
  /** Status of the last single solve. */
  readonly lastStatus: P3PStatus;
  /** Bytes of wasm memory (for leak checks). */
  readonly memoryBytes: number;
  /**
   * Every pose (up to 4) that maps the three points onto the three bearings, or, with
   * intrinsics, onto the three pixels. Throws on wrong lengths and non-finite values;
   * degenerate geometry gives [] (see lastStatus) unless init({ degenerate: 'throw' }).
   */
  solveP3P(observations: Points3 | Points2, points: Points3, intrinsics?: Intrinsics): Pose[];
  /**
   * Like solveP3P without allocating: poses written flat into out (76 values, 19 per pose);
   * returns the count. With out = poseView the module writes them there itself: no copy.
   */
  solveP3PInto(observations: Points3 | Points2, points: Points3, out: Float64Array, intrinsics?: Intrinsics): number;
  /**
   * The single solves' output in the module's memory (76 values, 19 per pose), overwritten by
   * every single solve: solveP3PInto's fastest out. A view that dies when the module's memory
   * grows (a larger batch or robust problem than any before it): read this property again after
   * such calls, or every frame (a getter; no allocation). A dead view given as out is a
   * WRONG_LENGTH error, never stale poses.
   */
  readonly poseView: Float64Array;
  /**
   * N problems: bearings and points 9 N values each. Never throws for a bad problem: its
   * status says why it has no pose. Results go into `out` (reused) or a new BatchResult.
   */
  solveP3PBatch(bearings: Float64Array, points: Float64Array, out?: BatchResult, options?: BatchOptions): BatchResult;
  /**
   * A batch that lives in the module's memory: write problems into `bearings` and `points`
   * in place, call solveBatch, read results in place: no copy either way.
   */
  createBatch(capacity: number): Batch;
  /** Solves the first n (default: capacity) problems of a batch; returns the number of poses. */
  solveBatch(batch: Batch, n?: number, options?: BatchOptions): number;
  /**
   * Robust pose from n >= 4 matches (points2D: 2n pixels, points3D: 3n): Lambda Twist P3P in
   * LO-RANSAC, then robust Levenberg-Marquardt. Throws LambdaTwistError on bad input
   * (TOO_FEW_POINTS, NON_FINITE, DEGENERATE, INVALID_CAMERA, WRONG_LENGTH, INVALID_ARGUMENT)
   * and NO_MODEL when no pose has 4 or more inliers.
   */
  estimateAbsolutePose(
    points2D: Float64Array,
    points3D: Float64Array,
    camera: Camera,
    options?: RansacOptions,
  ): RansacResult;
  /**
   * The bearing variant: bearings 3n values (any non-zero length, any direction); the error of
   * a point is the tangent of its angular error, so options.threshold is in radians.
   */
  estimateAbsolutePoseBearings(bearings: Float64Array, points3D: Float64Array, options?: RansacOptions): RansacResult;
  /** The same robust Levenberg-Marquardt from `initial`, on all points. */
  refinePose(
    points2D: Float64Array,
    points3D: Float64Array,
    camera: Camera,
    initial: PoseInput,
    options?: RansacOptions,
  ): RansacResult;
  /** Exactly four matches (points2D 8 values, points3D 12), e.g. marker corners; planar is fine. */
  solveP4P(points2D: Float64Array, points3D: Float64Array, camera: Camera): Pose;
  /**
   * Both poses of a square marker of side `size` (world units; t comes out in them) from its
   * four corner pixels, best (lowest rmsError) first: 1 or 2 poses (two branches that converge
   * to the same pose, to 1e-6, are returned once). The two are the planar ambiguity, the marker
   * tilted one way or the other about the line of sight, each refined by least-squares
   * Levenberg-Marquardt on the four reprojection errors; the ratio
   * `poses[1].rmsError / poses[0].rmsError` says how clearly the first one wins (near 1:
   * ambiguous).
   *
   * `corners`: 8 pixels u0 v0 u1 v1 u2 v2 u3 v3 (Float64Array or any array of numbers) or
   * `[[u0, v0], [u1, v1], [u2, v2], [u3, v3]]`, in the order of OpenCV's SOLVEPNP_IPPE_SQUARE,
   * i.e. of the marker's corners in its own frame (z = 0, the marker's centre at the origin):
   * - corner 0: (-size/2, +size/2, 0)   top left
   * - corner 1: (+size/2, +size/2, 0)   top right
   * - corner 2: (+size/2, -size/2, 0)   bottom right
   * - corner 3: (-size/2, -size/2, 0)   bottom left
   *
   * (x right, y up on the marker; clockwise as seen from the front, +z, with y up). The pose
   * maps marker coordinates to the camera: lambda * y = R * x + t. Pixels are undistorted with
   * the camera's k1, k2, p1, p2, k3 first.
   *
   * Throws LambdaTwistError: WRONG_LENGTH (not 8 numbers or 4 pairs of 2), NON_FINITE (NaN or
   * infinity in a corner or the size), INVALID_ARGUMENT (size <= 0 or not a number, corners not
   * numbers), INVALID_CAMERA, DEGENERATE (three corners on one line), NO_MODEL (no pose with all
   * four corners in front of the camera, or a pixel that cannot be undistorted).
   */
  solveSquareMarker(corners: MarkerCorners, size: number, camera: Camera): MarkerPose[];
  /**
   * The same for any four coplanar points (any plane of the world, any order, no three on one
   * line): points2D 8 pixels, points3D 12 values; 1 or 2 poses, best first. Throws as
   * solveSquareMarker (WRONG_LENGTH / TOO_FEW_POINTS for other than 4 points, INVALID_ARGUMENT
   * when the points are not coplanar to 1e-3 of their spread, DEGENERATE when the 3D points are
   * identical or collinear).
   */
  solvePlanarP4P(points2D: Float64Array, points3D: Float64Array, camera: Camera): MarkerPose[];
  /**
   * A tracker of one square marker over the frames of a video: each frame's pose on the right
   * branch of the planar ambiguity (solveSquareMarker's two poses, chosen by their history: two
   * constant-velocity Kalman filters scored frame by frame), a filtered pose, and predictions
   * over frames without corners. One tracker per marker; each owns its module memory until its
   * dispose() (or this solver's). Throws LambdaTwistError: INVALID_ARGUMENT (size <= 0 or not
   * a number, an option negative, infinite or not a number), NON_FINITE (size NaN),
   * INVALID_CAMERA.
   */
  createMarkerTracker(options: MarkerTrackerOptions): MarkerTracker;
  /**
   * The camera (fx, fy, cx, cy, k1, k2, p1, p2, k3) from views of a planar target (a marker's
   * corners, markerViews(); several markers; a chessboard), every view's pose, and the standard
   * deviation of each estimated intrinsic, so that an app knows when it has seen enough views.
   * Zhang's method: a homography per view, closed-form intrinsics, then Levenberg-Marquardt over
   * the intrinsics and every pose; a view far worse than the others is dropped. One tilted view
   * gives the focal (the principal point then at the centre, no distortion). Throws
   * LambdaTwistError: TOO_FEW_POINTS (no views, a view with fewer than 4 points, or more
   * unknowns than residuals), WRONG_LENGTH, NON_FINITE, INVALID_ARGUMENT (a point off z = 0, the
   * image size, an option), DEGENERATE (a view's points collinear; views that do not determine a
   * camera, e.g. only frontal ones), NO_MODEL.
   */
  calibrateCamera(
    views: readonly CalibrationView[],
    image: { width: number; height: number },
    options?: CalibrationOptions,
  ): CalibrationResult;
  /** Frees the module's buffers and every tracker; every later call throws NOT_INITIALIZED. */
  dispose(): void;
}

// Three entries of which one is an object: meant as three points (a non-object among them is then a wrong type).
function isNestedTriple(v: unknown): v is readonly [ArrayLike<number>, ArrayLike<number>, ArrayLike<number>] {
  return Array.isArray(v) && v.length === 3 && v.some((p) => typeof p === 'object' && p !== null);
}

// One allocation: bearings, points, poses (float64), then counts and statuses (bytes).
class ModuleBatch implements Batch {
  readonly capacity: number;
  readonly owner: Solver;
  size = 0;
  total = 0;
  private readonly wasm: WasmExports;
  private ptr: number;
  private buffer: ArrayBuffer | null = null;
  private v!: {
    bearings: Float64Array;
    points: Float64Array;
    poses: Float64Array;
    counts: Uint8Array;
    status: Uint8Array;
  };

  constructor(owner: Solver, wasm: WasmExports, capacity: number) {
    this.owner = owner;
    this.wasm = wasm;
    this.capacity = capacity;
    this.ptr = wasmAlloc(wasm, capacity * (18 + PROBLEM_POSES) * 8 + 2 * capacity);
    owner.isLive();
  }

  private views() {
    if (this.ptr === 0) throw new LambdaTwistError('NOT_INITIALIZED', 'this batch was disposed');
    const buffer = this.wasm.memory.buffer;
    if (buffer !== this.buffer) {
      const c = this.capacity;
      const y = this.ptr;
      const x = y + 9 * c * 8;
      const p = x + 9 * c * 8;
      const k = p + PROBLEM_POSES * c * 8;
      this.v = {
        bearings: new Float64Array(buffer, y, 9 * c),
        points: new Float64Array(buffer, x, 9 * c),
        poses: new Float64Array(buffer, p, PROBLEM_POSES * c),
        counts: new Uint8Array(buffer, k, c),
        status: new Uint8Array(buffer, k + c, c),
      };
      this.buffer = buffer;
    }
    return this.v;
  }

  get bearings() {
    return this.views().bearings;
  }
  get points() {
    return this.views().points;
  }
  get poses() {
    return this.views().poses;
  }
  get counts() {
    return this.views().counts;
  }
  get status() {
    return this.views().status;
  }

  solve(n: number, scalar = false): number {
    const v = this.views();
    this.total = (scalar ? this.wasm.lt_p3p_batch_scalar : this.wasm.lt_p3p_batch)(
      v.bearings.byteOffset,
      v.points.byteOffset,
      n,
      v.poses.byteOffset,
      v.counts.byteOffset,
      v.status.byteOffset,
    );
    this.size = n;
    return this.total;
  }

  dispose(): void {
    if (this.ptr !== 0) this.wasm.lt_free(this.ptr);
    this.ptr = 0;
    this.buffer = null;
  }
}

// The module's memory (views, live(), alloc, disposed) comes from ModuleMemory.
class Solver extends ModuleMemory implements LambdaTwist {
  readonly simd: boolean;
  lastStatus: P3PStatus = 'ok';
  private readonly throwOnDegenerate: boolean;
  // Single solve: 18 doubles of input, then 76 of output.
  private readonly problemPtr: number;
  private readonly posesPtr: number;
  // Views of the single solve's first 0..4 poses in module memory (remade when memory grows):
  // solveP3PInto copies out with one set() of the right length.
  private outViews: Float64Array[] = [];
  // solveP3PBatch's buffers in module memory: a batch grown on demand (doubling), reused.
  private scratch: ModuleBatch | null = null;
  // estimateAbsolutePose & co.: their own buffers in module memory, grown on demand.
  private readonly robust: RobustCalls;
  // createMarkerTracker's trackers, each with its own module memory.
  private readonly trackers: MarkerTrackers;
  // calibrateCamera's buffers in module memory, grown on demand.
  private readonly calibration: CalibrationCalls;

  constructor(wasm: WasmExports, grown: { value: boolean }, simd: boolean, throwOnDegenerate: boolean) {
    super(wasm, grown, 'solver');
    this.simd = simd;
    this.throwOnDegenerate = throwOnDegenerate;
    if (wasm.lt_pose_doubles() !== POSE_DOUBLES) {
      throw new LambdaTwistError('WASM_LOAD_FAILED', 'the wasm module does not match this version of the JS API');
    }
    this.problemPtr = this.alloc((18 + PROBLEM_POSES) * 8);
    this.posesPtr = this.problemPtr + 18 * 8;
    this.views();
    const access: ModuleAccess = {
      wasm,
      live: () => this.live(),
      f64: () => this.f64,
      u8: () => this.u8,
      alloc: (bytes: number) => this.alloc(bytes),
    };
    this.robust = new RobustCalls(access);
    this.trackers = new MarkerTrackers(access);
    this.calibration = new CalibrationCalls(access);
  }

  protected override views(): void {
    super.views();
    // (Also called by the base constructor, before posesPtr is set.)
    if (this.posesPtr === undefined) return;
    const buffer = this.wasm.memory.buffer;
    this.outViews = [0, 1, 2, 3, 4].map((n) => new Float64Array(buffer, this.posesPtr, n * POSE_DOUBLES));
  }

  get memoryBytes(): number {
    return this.wasm.memory.buffer.byteLength;
  }

  // Writes three 3-vectors (or, with intrinsics, the bearings of three pixels) at f64[at..at+9).
  private writeTriple(input: Points3 | Points2, at: number, name: string, intrinsics?: Intrinsics): void {
    const f = this.f64;
    if (!intrinsics && input instanceof Float64Array && input.length === 9) {
      f.set(input, at); // the fast path: one copy, no per-element checks (NaN is caught by the core)
      return;
    }
    const dims = intrinsics ? 2 : 3;
    if (input === null || typeof input !== 'object') {
      throw new LambdaTwistError('INVALID_ARGUMENT', `${name} must be an array of 3 points or ${3 * dims} numbers`);
    }
    const nested = isNestedTriple(input);
    if (typeof input.length !== 'number') {
      throw new LambdaTwistError(
        'INVALID_ARGUMENT',
        `${name} must be an array of 3 points or ${3 * dims} numbers, got ${describe(input)}`,
      );
    }
    if (!nested && input.length !== 3 * dims) {
      throw new LambdaTwistError(
        'WRONG_LENGTH',
        `${name} needs ${3 * dims} numbers or 3 points of ${dims}, got length ${input.length}`,
      );
    }
    for (let i = 0; i < 3; ++i) {
      let a: number, b: number, c: number;
      if (nested) {
        const p = (input as readonly ArrayLike<number>[])[i];
        if (p === null || typeof p !== 'object')
          throw new LambdaTwistError('INVALID_ARGUMENT', `${name}[${i}] must be a point, got ${describe(p)}`);
        if (p.length !== dims) {
          throw new LambdaTwistError('WRONG_LENGTH', `${name}[${i}] must have ${dims} numbers`);
        }
        a = p[0];
        b = p[1];
        c = dims === 3 ? p[2] : 1;
      } else {
        const flat = input as ArrayLike<number>;
        a = flat[dims * i];
        b = flat[dims * i + 1];
        c = dims === 3 ? flat[dims * i + 2] : 1;
      }
      if (typeof a !== 'number' || typeof b !== 'number' || typeof c !== 'number') {
        throw new LambdaTwistError('INVALID_ARGUMENT', `${name} must hold numbers`);
      }
      if (intrinsics) {
        a = (a - intrinsics.cx) / intrinsics.fx;
        b = (b - intrinsics.cy) / intrinsics.fy;
      }
      f[at + 3 * i] = a;
      f[at + 3 * i + 1] = b;
      f[at + 3 * i + 2] = c;
    }
  }

  private checkIntrinsics(k: Intrinsics | undefined): void {
    if (k === undefined) return;
    if (k === null || typeof k !== 'object')
      throw new LambdaTwistError('INVALID_ARGUMENT', 'intrinsics must be { fx, fy, cx, cy }');
    for (const key of ['fx', 'fy', 'cx', 'cy'] as const) {
      if (typeof k[key] !== 'number' || !Number.isFinite(k[key])) {
        throw new LambdaTwistError(
          'INVALID_ARGUMENT',
          `intrinsics.${key} must be a finite number, got ${describe(k[key])}`,
        );
      }
    }
    if (k.fx === 0 || k.fy === 0)
      throw new LambdaTwistError('INVALID_ARGUMENT', 'intrinsics fx and fy must be non-zero');
  }

  // Returns the pose count after the status checks.
  private solveOnce(observations: Points3 | Points2, points: Points3, intrinsics?: Intrinsics): number {
    this.live();
    this.checkIntrinsics(intrinsics);
    const at = this.problemPtr / 8;
    this.writeTriple(observations, at, intrinsics ? 'pixels' : 'bearings', intrinsics);
    this.writeTriple(points, at + 9, 'points');
    const r = this.wasm.lt_p3p(this.problemPtr, this.posesPtr);
    this.afterStatus(r >> 4);
    return r & 15;
  }

  // Records the status of a single solve and throws where the API says so.
  private afterStatus(code: number): void {
    const status = P3P_STATUS[code] ?? 'invalid_argument';
    this.lastStatus = status;
    if (status === 'non_finite_input')
      throw new LambdaTwistError('NON_FINITE', 'a bearing, pixel or point is NaN or infinite');
    if (status !== 'ok' && status !== 'no_solution' && this.throwOnDegenerate) {
      throw new LambdaTwistError('DEGENERATE', `degenerate configuration: ${status}`);
    }
  }

  // The per-frame fast path: two Float64Array(9) and no intrinsics, copied element by element
  // into module memory, one call into wasm. -1 where it does not apply (the general path then
  // checks and converts). NaN needs no check here: the core reports it as a status.
  private solveDirect(observations: Points3 | Points2, points: Points3): number {
    if (
      !(
        observations instanceof Float64Array &&
        observations.length === 9 &&
        points instanceof Float64Array &&
        points.length === 9
      ) ||
      this.disposed ||
      this.grown.value
    )
      return -1;
    const f = this.f64;
    const at = this.problemPtr >> 3;
    // Written out rather than as a loop: V8 runs it faster (docs/benchmarks.md, "The JS call: measurements").
    const o = observations,
      x = points;
    f[at] = o[0];
    f[at + 1] = o[1];
    f[at + 2] = o[2];
    f[at + 3] = o[3];
    f[at + 4] = o[4];
    f[at + 5] = o[5];
    f[at + 6] = o[6];
    f[at + 7] = o[7];
    f[at + 8] = o[8];
    f[at + 9] = x[0];
    f[at + 10] = x[1];
    f[at + 11] = x[2];
    f[at + 12] = x[3];
    f[at + 13] = x[4];
    f[at + 14] = x[5];
    f[at + 15] = x[6];
    f[at + 16] = x[7];
    f[at + 17] = x[8];
    const r = this.wasm.lt_p3p(this.problemPtr, this.posesPtr);
    if (r >> 4 !== 0) this.afterStatus(r >> 4);
    else this.lastStatus = 'ok';
    return r & 15;
  }

  solveP3P(observations: Points3 | Points2, points: Points3, intrinsics?: Intrinsics): Pose[] {
    let n = intrinsics === undefined ? this.solveDirect(observations, points) : -1;
    if (n < 0) n = this.solveOnce(observations, points, intrinsics);
    const f = this.f64;
    const o = this.posesPtr >> 3;
    switch (
      n // array literals of a fixed length: no growth, one allocation
    ) {
      case 0:
        return [];
      case 1:
        return [poseAt(f, o)];
      case 2:
        return [poseAt(f, o), poseAt(f, o + POSE_DOUBLES)];
      case 3:
        return [poseAt(f, o), poseAt(f, o + POSE_DOUBLES), poseAt(f, o + 2 * POSE_DOUBLES)];
      default:
        return [
          poseAt(f, o),
          poseAt(f, o + POSE_DOUBLES),
          poseAt(f, o + 2 * POSE_DOUBLES),
          poseAt(f, o + 3 * POSE_DOUBLES),
        ];
    }
  }

  get poseView(): Float64Array {
    this.live();
    return this.outViews[4];
  }

  solveP3PInto(observations: Points3 | Points2, points: Points3, out: Float64Array, intrinsics?: Intrinsics): number {
    // The live poseView: the module writes the poses there. (A view from before the memory grew
    // has length 0, and fails the check below.)
    const inPlace = out === this.outViews[4] && out.length === PROBLEM_POSES;
    if (!inPlace && !(out instanceof Float64Array && out.length >= PROBLEM_POSES)) {
      const dead =
        out instanceof Float64Array && out.length === 0
          ? " (a poseView from before the module's memory grew? read poseView again)"
          : '';
      throw new LambdaTwistError(
        'WRONG_LENGTH',
        `out must be a Float64Array of at least ${PROBLEM_POSES} values${dead}`,
      );
    }
    let n = intrinsics === undefined ? this.solveDirect(observations, points) : -1;
    if (n < 0) n = this.solveOnce(observations, points, intrinsics);
    if (!inPlace) out.set(this.outViews[n]);
    return n;
  }

  solveP3PBatch(
    bearings: Float64Array,
    points: Float64Array,
    out?: BatchResult,
    options: BatchOptions = {},
  ): BatchResult {
    this.live();
    if (!(bearings instanceof Float64Array) || !(points instanceof Float64Array)) {
      throw new LambdaTwistError('INVALID_ARGUMENT', 'bearings and points must be Float64Arrays');
    }
    if (bearings.length % 9 !== 0 || points.length !== bearings.length) {
      throw new LambdaTwistError(
        'WRONG_LENGTH',
        `bearings and points need 9 values per problem and equal lengths, got ${bearings.length} and ${points.length}`,
      );
    }
    const n = bearings.length / 9;
    if (out !== undefined && !isBatchResult(out)) {
      throw new LambdaTwistError('INVALID_ARGUMENT', 'out must be a BatchResult (createBatchResult)');
    }
    const result = out ?? createBatchResult(n);
    if (result.counts.length < n || result.status.length < n || result.poses.length < n * PROBLEM_POSES) {
      throw new LambdaTwistError('WRONG_LENGTH', `the BatchResult has room for fewer than ${n} problems`);
    }
    if (!this.scratch || this.scratch.capacity < n) {
      const capacity = Math.max(n, 2 * (this.scratch?.capacity ?? 0), 256);
      this.scratch?.dispose();
      this.scratch = null;
      this.scratch = new ModuleBatch(this, this.wasm, capacity);
    }
    const batch = this.scratch;
    if (n > 0) {
      // (a detached view has length 0, and set() refuses it)
      batch.bearings.set(bearings);
      batch.points.set(points);
    }
    result.total = batch.solve(n, options?.scalar === true);
    result.size = n;
    result.poses.set(batch.poses.subarray(0, n * PROBLEM_POSES));
    result.counts.set(batch.counts.subarray(0, n));
    result.status.set(batch.status.subarray(0, n));
    return result;
  }

  createBatch(capacity: number): Batch {
    this.live();
    if (!Number.isSafeInteger(capacity) || capacity < 1) {
      throw new LambdaTwistError('INVALID_ARGUMENT', `capacity must be a positive integer, got ${describe(capacity)}`);
    }
    return new ModuleBatch(this, this.wasm, capacity);
  }

  solveBatch(batch: Batch, n: number = batch.capacity, options: BatchOptions = {}): number {
    this.live();
    if (!(batch instanceof ModuleBatch) || batch.owner !== this) {
      throw new LambdaTwistError('INVALID_ARGUMENT', 'the batch was not created by this solver');
    }
    if (!Number.isSafeInteger(n) || n < 0 || n > batch.capacity) {
      throw new LambdaTwistError('WRONG_LENGTH', `n must be an integer in [0, ${batch.capacity}], got ${describe(n)}`);
    }
    return batch.solve(n, options?.scalar === true);
  }

  /** @internal */
  isLive(): void {
    this.live();
  }

  // The robust, planar and calibration calls, with the interface's parameters as they are.
  estimateAbsolutePose(...args: Parameters<LambdaTwist['estimateAbsolutePose']>): RansacResult {
    return this.robust.estimate(...args);
  }

  estimateAbsolutePoseBearings(...args: Parameters<LambdaTwist['estimateAbsolutePoseBearings']>): RansacResult {
    return this.robust.estimateBearings(...args);
  }

  refinePose(...args: Parameters<LambdaTwist['refinePose']>): RansacResult {
    return this.robust.refine(...args);
  }

  solveP4P(...args: Parameters<LambdaTwist['solveP4P']>): Pose {
    return this.robust.p4p(...args);
  }

  solveSquareMarker(...args: Parameters<LambdaTwist['solveSquareMarker']>): MarkerPose[] {
    return this.robust.squareMarker(...args);
  }

  solvePlanarP4P(...args: Parameters<LambdaTwist['solvePlanarP4P']>): MarkerPose[] {
    return this.robust.planarP4P(...args);
  }

  createMarkerTracker(options: MarkerTrackerOptions): MarkerTracker {
    return this.trackers.create(options);
  }

  calibrateCamera(...args: Parameters<LambdaTwist['calibrateCamera']>): CalibrationResult {
    return this.calibration.calibrate(...args);
  }

  dispose(): void {
    if (this.disposed) return;
    this.scratch?.dispose();
    this.robust.dispose();
    this.trackers.dispose();
    this.calibration.dispose();
    this.wasm.lt_free(this.problemPtr);
    this.disposed = true;
  }
}

/**
 * Loads and instantiates the module (once per call; the compiled module is cached per URL)
 * and returns a solver. Node reads the .wasm file next to this script; browsers fetch it.
 */
export async function init(options: InitOptions | null = {}): Promise<LambdaTwist> {
  options ??= {};
  const simdOption = options.simd ?? 'auto';
  if (simdOption !== 'auto' && typeof simdOption !== 'boolean') {
    throw new LambdaTwistError('INVALID_ARGUMENT', `simd must be true, false or 'auto'`);
  }
  if (options.degenerate !== undefined && options.degenerate !== 'empty' && options.degenerate !== 'throw') {
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `degenerate must be 'empty' or 'throw', got ${describe(options.degenerate)}`,
    );
  }
  const simd = simdOption === 'auto' ? simdSupported() : simdOption;
  if (simd && !simdSupported()) throw new LambdaTwistError('WASM_LOAD_FAILED', 'this engine has no wasm SIMD');
  // The default module is compiled once; each init() still gets its own instance and memory.
  const source: WasmSource = options.wasm ?? (await defaultModule(simd));
  const { exports, grown } = await loadModule(source);
  return new Solver(exports, grown, simd, options.degenerate === 'throw');
}

// createMarkerTracker: the core's MarkerTracker (lambdatwist/marker_tracker.hpp) behind a handle
// in module memory (wasm/tracker_wasm.cpp). Each tracker owns one block there (its options, the
// frame's corners and the frame's result) and the tracker itself; one crossing into wasm per
// frame, then the result copied out into plain objects.
import { MARKER_POSE, MARKER_TRACK_RESULT, MARKER_TRACKER_OPTIONS, PNP_STATUS } from './abi.js';
import { describe, LambdaTwistError } from './errors.js';
import { poseAt } from './pose.js';
import { checkCamera, markerPoseAt, markerStatusCode, type ModuleAccess, writeCamera, writeCorners } from './robust.js';
import type {
  MarkerCorners,
  MarkerTracker,
  MarkerTrackerOptions,
  MarkerTrackResult,
  MarkerPose,
} from './robust-types.js';

// The tracker's block in module memory, in doubles: options, corners (8), result.
const OPT = 0,
  CORNERS = MARKER_TRACKER_OPTIONS.doubles,
  RESULT = CORNERS + 8,
  BLOCK_DOUBLES = RESULT + MARKER_TRACK_RESULT.doubles;

// MarkerTrackerOptions' defaults (marker_tracker.hpp); tests/node/tracker.test.ts checks them
// against the native tool, which runs the C++ defaults.
const DEFAULTS = {
  cornerSigma: 0,
  rotationNoise: 0.5,
  translationNoise: 10,
  switchPenalty: 8,
  settleMargin: 4.6,
  maxGapMs: 500,
} as const;
const TUNING: readonly [keyof typeof DEFAULTS, number][] = [
  ['cornerSigma', MARKER_TRACKER_OPTIONS.corner_sigma],
  ['rotationNoise', MARKER_TRACKER_OPTIONS.rotation_noise],
  ['translationNoise', MARKER_TRACKER_OPTIONS.translation_noise],
  ['switchPenalty', MARKER_TRACKER_OPTIONS.switch_penalty],
  ['settleMargin', MARKER_TRACKER_OPTIONS.settle_margin],
  ['maxGapMs', MARKER_TRACKER_OPTIONS.max_gap_ms],
];

// lt_marker_tracker_check's statuses.
function optionError(status: number): LambdaTwistError {
  switch (PNP_STATUS[status]) {
    case 'invalid_camera':
      return new LambdaTwistError(
        'INVALID_CAMERA',
        'fx and fy must be finite and > 0, cx, cy and the distortion finite',
      );
    case 'non_finite_input':
      return new LambdaTwistError('NON_FINITE', 'size is NaN');
    default:
      return new LambdaTwistError(
        'INVALID_ARGUMENT',
        'size must be finite and > 0; cornerSigma, rotationNoise, translationNoise, switchPenalty, settleMargin and maxGapMs finite and >= 0',
      );
  }
}

// lt_marker_tracker_update's statuses: the options passed at creation, so invalid_argument is the time.
function updateError(status: number): LambdaTwistError {
  switch (PNP_STATUS[status]) {
    case 'non_finite_input':
      return new LambdaTwistError('NON_FINITE', 'a corner or the time is NaN or infinite');
    case 'invalid_argument':
      return new LambdaTwistError('TIME_NOT_INCREASING', "timeMs must be greater than the previous frame's");
    default:
      return new LambdaTwistError('INVALID_ARGUMENT', `status ${status}`);
  }
}

class Tracker implements MarkerTracker {
  private readonly m: ModuleAccess;
  private readonly onDispose: (t: Tracker) => void;
  private block = 0; // bytes; 0 once disposed
  private handle = 0;

  constructor(m: ModuleAccess, options: MarkerTrackerOptions, onDispose: (t: Tracker) => void) {
    this.m = m;
    this.onDispose = onDispose;
    m.live();
    if (options === null || typeof options !== 'object') {
      throw new LambdaTwistError('INVALID_ARGUMENT', `options must be { size, camera, ... }, got ${describe(options)}`);
    }
    if (typeof options.size !== 'number')
      throw new LambdaTwistError('INVALID_ARGUMENT', `size must be a number, got ${describe(options.size)}`);
    checkCamera(options.camera);
    const values: number[] = [];
    for (const [name] of TUNING) {
      const v: unknown = options[name];
      if (v !== undefined && typeof v !== 'number')
        throw new LambdaTwistError('INVALID_ARGUMENT', `${name} must be a number, got ${describe(v)}`);
      values.push(v ?? DEFAULTS[name]);
    }
    const block = m.alloc(BLOCK_DOUBLES * 8);
    const at = block / 8 + OPT;
    const f = m.f64();
    f[at + MARKER_TRACKER_OPTIONS.size] = options.size;
    writeCamera(f, at + MARKER_TRACKER_OPTIONS.camera, options.camera);
    for (const [k, [, offset]] of TUNING.entries()) f[at + offset] = values[k];
    const status = m.wasm.lt_marker_tracker_check(block);
    const handle = status === 0 ? m.wasm.lt_marker_tracker_new(block) : 0;
    if (handle === 0) {
      m.wasm.lt_free(block);
      throw status !== 0 ? optionError(status) : new LambdaTwistError('INVALID_ARGUMENT', 'out of wasm memory');
    }
    this.block = block;
    this.handle = handle;
  }

  private live(): void {
    if (this.handle === 0) throw new LambdaTwistError('NOT_INITIALIZED', 'this marker tracker was disposed');
    this.m.live();
  }

  update(corners: MarkerCorners | null, timeMs: number): MarkerTrackResult {
    this.live();
    if (typeof timeMs !== 'number')
      throw new LambdaTwistError('INVALID_ARGUMENT', `timeMs must be a number, got ${describe(timeMs)}`);
    const at = this.block / 8;
    if (corners !== null) writeCorners(this.m.f64(), at + CORNERS, corners);
    const s = this.m.wasm.lt_marker_tracker_update(
      this.handle,
      corners === null ? 0 : (at + CORNERS) * 8,
      timeMs,
      (at + RESULT) * 8,
    );
    this.m.live(); // the first frame with corners may grow the memory
    if (s !== 0) throw updateError(s);
    return readResult(this.m.f64(), at + RESULT);
  }

  reset(): void {
    this.live();
    this.m.wasm.lt_marker_tracker_reset(this.handle);
  }

  dispose(): void {
    if (this.handle === 0) return;
    this.m.wasm.lt_marker_tracker_delete(this.handle);
    this.m.wasm.lt_free(this.block);
    this.handle = 0;
    this.block = 0;
    this.onDispose(this);
  }
}

const R = MARKER_TRACK_RESULT;
const MARKER_DOUBLES: number = MARKER_POSE.doubles;

// The marker_track_result at f[o ..), copied into plain objects.
function readResult(f: Float64Array, o: number): MarkerTrackResult {
  const count = f[o + R.count];
  const poses: MarkerPose[] =
    count === 0
      ? []
      : count === 1
        ? [markerPoseAt(f, o + R.poses)]
        : [markerPoseAt(f, o + R.poses), markerPoseAt(f, o + R.poses + MARKER_DOUBLES)];
  const margin = f[o + R.margin];
  const status = f[o + R.frame_status];
  const w = o + R.angular_velocity,
    v = o + R.velocity;
  return {
    pose: f[o + R.has_pose] !== 0 ? markerPoseAt(f, o + R.pose) : null,
    smoothed: f[o + R.has_smoothed] !== 0 ? poseAt(f, o + R.smoothed) : null,
    poses,
    branch: f[o + R.branch],
    settled: f[o + R.settled] !== 0,
    margin,
    branchProbability: 1 / (1 + Math.exp(-margin)),
    restarted: f[o + R.restarted] !== 0,
    predicted: f[o + R.predicted] !== 0,
    frames: f[o + R.frames],
    cornerSigma: f[o + R.corner_sigma],
    angularVelocity: [f[w], f[w + 1], f[w + 2]],
    velocity: [f[v], f[v + 1], f[v + 2]],
    frameStatus: status === 0 ? null : markerStatusCode(status),
  };
}

/** The trackers of one solver: created through it, disposed with it. */
export class MarkerTrackers {
  private readonly m: ModuleAccess;
  private readonly live = new Set<Tracker>();

  constructor(m: ModuleAccess) {
    this.m = m;
  }

  create(options: MarkerTrackerOptions): MarkerTracker {
    const t = new Tracker(this.m, options, (d) => this.live.delete(d));
    this.live.add(t);
    return t;
  }

  dispose(): void {
    for (const t of [...this.live]) t.dispose();
  }
}

// The pose type of the JS API and its flat layout (shared by every call that returns poses).
import { POSE } from './abi.js';

/** float64 values per pose in flat arrays: R (9, row-major), t (3), q (4, w first), centre (3). */
export const POSE_DOUBLES: number = POSE.doubles;
/** Offsets of each part inside a flat pose. */
export const POSE_R: number = POSE.R;
export const POSE_T: number = POSE.t;
export const POSE_Q: number = POSE.q;
export const POSE_CENTER: number = POSE.center;

/** A camera pose: lambda * y = R * x + t (x world, y unit bearing), camera centre = -R^T t. */
export interface Pose {
  /** Rotation, 3x3 row-major (9 values). */
  R: number[];
  /** Translation (3 values). */
  t: number[];
  /** Unit quaternion of R, w first (w, x, y, z), w >= 0. */
  q: number[];
  /** Camera centre in world coordinates (3 values). */
  center: number[];
}

/**
 * A copy of the pose stored flat at f[o .. o + 19) as a Pose: a plain object of four plain
 * arrays, its own (nothing shared with other poses or with module memory), so it survives
 * spread, JSON.stringify, structuredClone and postMessage as it is.
 *
 * Why arrays: V8 builds an array literal of doubles inline, the cheapest of the three; a
 * Float64Array view goes through the constructor (four a pose), and a typed array of its own
 * allocates a backing store (docs/design.md, "The JS call"; figures in docs/benchmarks.md).
 */
export function poseAt(f: Float64Array, o: number): Pose {
  return {
    R: [f[o], f[o + 1], f[o + 2], f[o + 3], f[o + 4], f[o + 5], f[o + 6], f[o + 7], f[o + 8]],
    t: [f[o + POSE_T], f[o + POSE_T + 1], f[o + POSE_T + 2]],
    q: [f[o + POSE_Q], f[o + POSE_Q + 1], f[o + POSE_Q + 2], f[o + POSE_Q + 3]],
    center: [f[o + POSE_CENTER], f[o + POSE_CENTER + 1], f[o + POSE_CENTER + 2]],
  };
}

/** What a call that starts from a pose reads of it (refinePose's initial): R (9) and t (3). */
export interface PoseInput {
  R: ArrayLike<number>;
  t: ArrayLike<number>;
}

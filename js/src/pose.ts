// The pose type of the JS API and its flat layout (shared by every call that returns poses).

/** float64 values per pose in flat arrays: R (9, row-major), t (3), q (4, w first), centre (3). */
export const POSE_DOUBLES = 19;
/** Offsets of each part inside a flat pose. */
export const POSE_R = 0;
export const POSE_T = 9;
export const POSE_Q = 12;
export const POSE_CENTER = 16;

/** A camera pose: lambda * y = R * x + t (x world, y unit bearing), camera centre = -R^T t. */
export interface Pose {
  /** Rotation, 3x3 row-major. */
  R: Float64Array;
  /** Translation. */
  t: Float64Array;
  /** Unit quaternion of R, w first (w, x, y, z), w >= 0. */
  q: Float64Array;
  /** Camera centre in world coordinates. */
  center: Float64Array;
}

const BLOCK_DOUBLES = 1024;  // 8 KB: 53 poses
let block = new ArrayBuffer(0);
let blockUsed = 0;  // doubles

/**
 * A copy of the pose stored flat at f[o .. o + 19) as a Pose: a plain object whose four
 * arrays are views into a shared 8 KB block (a new block every 53 poses).
 *
 * Why: in V8 every typed array over 64 bytes gets a backing store of its own, which costs
 * ~300-500 ns to allocate and collect, and `subarray` goes through the species lookup; four
 * arrays of their own per pose made a solve's result cost several times the solve. Views made
 * with the constructor on one block cost ~60 ns a pose (docs/design.md, "The JS call"). A
 * consequence: `pose.R.buffer` is the shared block, so post or transfer a copy
 * (`pose.R.slice()`), never the buffer itself.
 */
export function poseAt(f: Float64Array, o: number): Pose {
  if (blockUsed + POSE_DOUBLES > BLOCK_DOUBLES || block.byteLength === 0) {
    block = new ArrayBuffer(BLOCK_DOUBLES * 8);
    blockUsed = 0;
  }
  const at = blockUsed * 8;
  blockUsed += POSE_DOUBLES;
  const R = new Float64Array(block, at + POSE_R * 8, 9);
  const t = new Float64Array(block, at + POSE_T * 8, 3);
  const q = new Float64Array(block, at + POSE_Q * 8, 4);
  const center = new Float64Array(block, at + POSE_CENTER * 8, 3);
  for (let i = 0; i < 9; ++i) R[i] = f[o + POSE_R + i];
  t[0] = f[o + POSE_T]; t[1] = f[o + POSE_T + 1]; t[2] = f[o + POSE_T + 2];
  q[0] = f[o + POSE_Q]; q[1] = f[o + POSE_Q + 1]; q[2] = f[o + POSE_Q + 2]; q[3] = f[o + POSE_Q + 3];
  center[0] = f[o + POSE_CENTER]; center[1] = f[o + POSE_CENTER + 1]; center[2] = f[o + POSE_CENTER + 2];
  return { R, t, q, center };
}

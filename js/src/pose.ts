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

/** The pose stored flat at f[o .. o + POSE_DOUBLES), as a Pose of copied arrays. */
export function poseAt(f: Float64Array, o: number): Pose {
  return {
    R: f.slice(o + POSE_R, o + POSE_R + 9),
    t: f.slice(o + POSE_T, o + POSE_T + 3),
    q: f.slice(o + POSE_Q, o + POSE_Q + 4),
    center: f.slice(o + POSE_CENTER, o + POSE_CENTER + 3),
  };
}

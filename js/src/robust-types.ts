// Types of the robust estimator (estimateAbsolutePose, refinePose, solveP4P) and of the planar
// four-point poses (solveSquareMarker, solvePlanarP4P).
import type { Pose } from './pose.js';

/** Pinhole camera with optional Brown-Conrady distortion (OpenCV's k1, k2, p1, p2, k3). */
export interface Camera {
  fx: number;
  fy: number;
  cx: number;
  cy: number;
  k1?: number;
  k2?: number;
  p1?: number;
  p2?: number;
  k3?: number;
}

export type RobustLoss = 'truncated' | 'huber' | 'cauchy';

export interface RansacOptions {
  /** Inlier threshold on the reprojection error, pixels (default 4). */
  threshold?: number;
  /** Probability of drawing an all-inlier sample before stopping (default 0.9999). */
  confidence?: number;
  /** Default 0. */
  minIterations?: number;
  /** Default 10000. */
  maxIterations?: number;
  /** Non-negative safe integer (default 0): the same seed gives the same result. */
  seed?: number;
  /** Loss of the Levenberg-Marquardt refinements, scaled by the threshold (default 'truncated'). */
  loss?: RobustLoss;
  /** Local optimisation and final refinement (default true). */
  refine?: boolean;
}

export interface RansacResult {
  pose: Pose;
  /** One flag per point: 1 where its reprojection error is below the threshold. */
  inliers: Uint8Array;
  numInliers: number;
  /** RANSAC iterations (for refinePose: Levenberg-Marquardt iterations). */
  iterations: number;
  /** Levenberg-Marquardt runs. */
  refinements: number;
  /** MSAC score of the pose: sum over points of min(e^2, threshold^2), pixels^2. */
  score: number;
}

/**
 * One pose of a planar four-point target (solveSquareMarker, solvePlanarP4P): a plain Pose
 * object plus its fit.
 */
export interface MarkerPose extends Pose {
  /**
   * Root mean square reprojection error of the four points under this pose, pixels (of the
   * undistorted image: fx (X/Z - x), fy (Y/Z - y); plain pixels without distortion).
   */
  rmsError: number;
}

/**
 * The four corners of a square marker in pixels: 8 numbers u0 v0 u1 v1 u2 v2 u3 v3 (a
 * Float64Array or any array-like), or four [u, v] pairs.
 */
export type MarkerCorners =
  | ArrayLike<number>
  | readonly [ArrayLike<number>, ArrayLike<number>, ArrayLike<number>, ArrayLike<number>];

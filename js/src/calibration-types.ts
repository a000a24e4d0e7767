// Types of the camera calibration (calibrateCamera, markerViews).
import type { Pose } from './pose.js';

/** One view of a planar target: n >= 4 pixels (2n numbers, u v) and their points (3n, z = 0). */
export interface CalibrationView {
  pixels: ArrayLike<number>;
  points: ArrayLike<number>;
}

/** Which distortion coefficients are estimated (the others are 0). */
export type DistortionModel = 'none' | 'k1' | 'k1k2' | 'k1k2p1p2' | 'full';

export interface CalibrationOptions {
  /** fx = fy, square pixels (default true). */
  fixAspectRatio?: boolean;
  /** The principal point at the image centre (default false: estimated, see principalPointPrior). */
  fixPrincipalPoint?: boolean;
  /** Default 'k1k2'. */
  distortion?: DistortionModel;
  /**
   * Reduce the model to what the views support (default true): fewer than 3 views fix the
   * principal point at the centre; with fewer residuals than unknowns distortion terms are
   * dropped from the end (so one tilted marker view gives the focal).
   */
  reduceModel?: boolean;
  /**
   * A free principal point's Gaussian prior about the image centre, its deviation this
   * fraction of the image's larger side (default 0.01; 0: none, the maximum-likelihood fit),
   * with a weak prior on k1, k2 at the image's corner. Its deviation is in pixels at any noise
   * level: it is weighed against the views at the maximum-likelihood fit's residual variance,
   * so it says nothing on exact data.
   */
  principalPointPrior?: number;
  /**
   * A view is dropped when refitting without it lowers the others' residuals by more than this
   * many times what a good view's own would (default 16; 0 keeps every view).
   */
  outlierRatio?: number;
  /** Levenberg-Marquardt iterations (default 100). */
  maxIterations?: number;
}

/** A camera with every coefficient present (a Camera as every other call takes it). */
export interface FullCamera {
  fx: number;
  fy: number;
  cx: number;
  cy: number;
  k1: number;
  k2: number;
  p1: number;
  p2: number;
  k3: number;
}

export interface CalibrationViewResult {
  /** Target to camera: lambda * y = R * x + t. */
  pose: Pose;
  /** Root mean square reprojection error of this view's points, pixels. */
  rms: number;
  /** False: dropped as an outlier (its pose fitted to the final camera alone). */
  used: boolean;
}

export interface CalibrationResult {
  camera: FullCamera;
  /**
   * Standard deviation of each estimated intrinsic (sigma^2 (J^T J)^-1 on the intrinsics after
   * eliminating the poses); 0 for a fixed one, Infinity where the views do not determine it.
   */
  stddev: FullCamera;
  /** The model actually estimated (reduceModel may have made it smaller). */
  distortion: DistortionModel;
  principalPointEstimated: boolean;
  /** Root mean square reprojection error over the used views' points, pixels. */
  rms: number;
  /** Residual standard deviation: sqrt(sum of squares / degrees of freedom), pixels. */
  sigma: number;
  degreesOfFreedom: number;
  iterations: number;
  viewsUsed: number;
  /** One per input view, in order. */
  views: CalibrationViewResult[];
}

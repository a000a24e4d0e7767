// Types of the robust estimator (estimateAbsolutePose, refinePose, solveP4P), of the planar
// four-point poses (solveSquareMarker, solvePlanarP4P) and of the marker tracker
// (createMarkerTracker).
import type { LambdaTwistErrorCode } from './errors.js';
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

/**
 * What createMarkerTracker needs: the marker and the camera, and the tracker's tuning (each
 * optional, with the C++ MarkerTrackerOptions' default).
 */
export interface MarkerTrackerOptions {
  /** The marker's side, world units (> 0): translations and velocities come out in them. */
  size: number;
  camera: Camera;
  /** Standard deviation of the corners' noise, pixels; 0 (default): estimated from the frames' residuals, starting at 1 px. */
  cornerSigma?: number;
  /** Process noise: white angular acceleration, rad / s^2 per sqrt(Hz) (default 0.5). Larger: the smoothed pose follows the corners more closely. */
  rotationNoise?: number;
  /** Process noise: white linear acceleration, marker sides / s^2 per sqrt(Hz) (default 10). */
  translationNoise?: number;
  /** Log-odds a change of branch costs per frame (default 8); 0: each frame's own best-scoring branch. */
  switchPenalty?: number;
  /** Log-odds from which the branch counts as settled (default 4.6, about 99 to 1). */
  settleMargin?: number;
  /** A frame more than this many ms after the last one with a pose starts a new track (default 500). */
  maxGapMs?: number;
}

/** One frame's output of MarkerTracker.update. */
export interface MarkerTrackResult {
  /**
   * This frame's pose on the chosen branch of the planar ambiguity: the branch's least-squares
   * fit of this frame's corners fused with its prediction at 16 times its covariance (the fit
   * wherever the corners fix the pose, so no lag; the prediction along what they barely fix, a
   * far marker's tilt). null when the frame had no corners or they gave no pose.
   */
  pose: MarkerPose | null;
  /**
   * The chosen branch's filtered pose. On a frame without corners (or whose corners gave no
   * pose) within maxGapMs of the last pose: its prediction (`predicted`). null otherwise.
   */
  smoothed: Pose | null;
  /** This frame's candidates as solveSquareMarker gives them (0, 1 or 2, best fit first). */
  poses: MarkerPose[];
  /**
   * The index in poses of the chosen branch's candidate (the fit pose starts from); -1 when that
   * candidate is the tracker's own least-squares minimum near its prediction, which poses lacks
   * (0 on frames without a pose).
   */
  branch: number;
  /** margin >= settleMargin, or a single candidate (false on frames without a pose). */
  settled: boolean;
  /** Log-odds of the chosen branch against the other (at most 1000; 0 on frames without a pose). */
  margin: number;
  /** 1 / (1 + exp(-margin)): the probability the tracker gives the chosen branch. */
  branchProbability: number;
  /** This frame started a track (the first frame, after reset() or after a gap longer than maxGapMs). */
  restarted: boolean;
  /** smoothed is a prediction (a frame without a pose). */
  predicted: boolean;
  /** Frames with a pose in the current track. */
  frames: number;
  /** The corner noise in use, pixels (cornerSigma, or the running estimate). */
  cornerSigma: number;
  /** Filtered angular velocity, rad / s, camera axes (about the marker's centre). */
  angularVelocity: [number, number, number];
  /** Filtered velocity, world units / s, camera axes. */
  velocity: [number, number, number];
  /**
   * null when the frame's corners were solved (or no corners were given); else the error
   * solveSquareMarker would have thrown on them ('DEGENERATE', 'NO_MODEL', ...).
   */
  frameStatus: LambdaTwistErrorCode | null;
}

/** A square marker followed over the frames of a video (one tracker per marker). */
export interface MarkerTracker {
  /**
   * One frame: the marker's corners (as solveSquareMarker takes them), or null when it was not
   * detected, at timeMs (any origin; must increase from frame to frame). Throws
   * LambdaTwistError: WRONG_LENGTH, INVALID_ARGUMENT (corners or time not numbers), NON_FINITE
   * (NaN or infinity in a corner or the time), TIME_NOT_INCREASING, NOT_INITIALIZED (after
   * dispose); after an error the tracker is as before the call.
   */
  update(corners: MarkerCorners | null, timeMs: number): MarkerTrackResult;
  /** Starts over: the next frame starts a track, at any time. */
  reset(): void;
  /** Frees the tracker's module memory; every later call throws NOT_INITIALIZED. */
  dispose(): void;
}

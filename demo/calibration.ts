// The marker page's calibration mode: views of the marker are collected as it is shown at new
// angles, lt.calibrateCamera runs on them after each new view, and the mode stops once the focal
// length's standard deviation is small. The result is kept in localStorage for the frame size
// it was made at, and the page tracks with it from then on.
import { markerViews, type Camera, type LambdaTwist } from 'lambdatwist';

/** A view is new when the marker is tilted at least this much from the line of sight ... */
const MIN_TILT_DEG = 15;
/** ... and its rotation differs this much from every view already kept. */
const MIN_TURN_DEG = 10;
/** Done: at least this many views and the focal's standard deviation at most this fraction of it. */
const MIN_VIEWS = 8;
const DONE_RELATIVE_STD = 0.0025;
/** Done in any case with this many views. */
const MAX_VIEWS = 30;
const STORAGE_KEY = 'lambdatwist.marker-page.camera';

export interface CalibrationProgress {
  views: number;
  /** The latest calibration's camera, or null before the first one. */
  camera: Camera | null;
  /** Its focal length's standard deviation (px), +Infinity before the first calibration. */
  focalStd: number;
  /** Its rms reprojection error (px). */
  rmsError: number;
  done: boolean;
  /** Why the latest calibration failed ('' when it did not). */
  error: string;
}

function rotationAngleDeg(A: ArrayLike<number>, B: ArrayLike<number>): number {
  let tr = 0;
  for (let i = 0; i < 9; ++i) tr += A[i] * B[i];
  return (Math.acos(Math.min(1, Math.max(-1, (tr - 1) / 2))) * 180) / Math.PI;
}

// The angle between the marker's normal (R's third column, camera axes) and the ray to its centre.
function tiltDeg(R: ArrayLike<number>, t: ArrayLike<number>): number {
  const dot = R[2] * t[0] + R[5] * t[1] + R[8] * t[2];
  const c = Math.abs(dot) / Math.max(Math.hypot(t[0], t[1], t[2]), 1e-300);
  return (Math.acos(Math.min(1, c)) * 180) / Math.PI;
}

export class CalibrationSession {
  private readonly corners: Float64Array[] = [];
  private readonly rotations: number[][] = [];
  private state: CalibrationProgress = {
    views: 0,
    camera: null,
    focalStd: Number.POSITIVE_INFINITY,
    rmsError: Number.NaN,
    done: false,
    error: '',
  };

  constructor(
    private readonly lt: LambdaTwist,
    readonly width: number,
    readonly height: number,
    private readonly size: number,
  ) {}

  get progress(): CalibrationProgress {
    return this.state;
  }

  /**
   * Offers this frame's corners (solveSquareMarker's order) with the frame's pose under the
   * page's current camera (only its rotation is used, to judge whether the view is new). Returns
   * whether the view was kept (and the camera recalibrated).
   */
  offer(corners: ArrayLike<number>, pose: { R: ArrayLike<number>; t: ArrayLike<number> }): boolean {
    if (this.state.done) return false;
    if (tiltDeg(pose.R, pose.t) < MIN_TILT_DEG) return false;
    for (const R of this.rotations) if (rotationAngleDeg(R, pose.R) < MIN_TURN_DEG) return false;
    this.corners.push(Float64Array.from(corners));
    this.rotations.push(Array.from(pose.R));
    this.calibrate();
    return true;
  }

  private calibrate(): void {
    const views = markerViews(this.corners, this.size);
    const s = this.state;
    s.views = views.length;
    try {
      const c = this.lt.calibrateCamera(views, { width: this.width, height: this.height });
      s.camera = c.camera;
      s.focalStd = c.stddev.fx;
      s.rmsError = c.rms;
      s.error = '';
    } catch (e) {
      s.error = (e as Error).message;
    }
    const settled = s.camera !== null && s.focalStd <= DONE_RELATIVE_STD * s.camera.fx;
    s.done = (s.views >= MIN_VIEWS && settled) || s.views >= MAX_VIEWS;
  }
}

interface Stored {
  width: number;
  height: number;
  camera: Camera;
}

/** The camera kept for this frame size, or null. */
export function loadCalibration(width: number, height: number): Camera | null {
  try {
    const s = JSON.parse(localStorage.getItem(STORAGE_KEY) ?? 'null') as Stored | null;
    return s && s.width === width && s.height === height ? s.camera : null;
  } catch {
    return null;
  }
}

export function saveCalibration(width: number, height: number, camera: Camera): void {
  const s: Stored = { width, height, camera };
  localStorage.setItem(STORAGE_KEY, JSON.stringify(s));
}

export function forgetCalibration(): void {
  localStorage.removeItem(STORAGE_KEY);
}

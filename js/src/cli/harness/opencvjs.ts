// opencv.js (@techstark/opencv-js, a dev dependency) for the benches' opencv.js rows: the part of
// its API they call, its loader, and the Mats every row builds alike.

export interface CvMat {
  delete(): void;
  data64F: Float64Array;
  data32S: Int32Array;
  rows: number;
  cols: number;
}

// solvePnP's arguments up to `useExtrinsicGuess`; solvePnPRansac takes the same first ones.
type PnPArgs = [obj: CvMat, img: CvMat, K: CvMat, dist: CvMat, rvec: CvMat, tvec: CvMat, guess: boolean];

/** A std::vector<cv::Mat> of opencv.js. */
export interface CvMatVector {
  push_back(m: CvMat): void;
  size(): number;
  get(i: number): CvMat;
  delete(): void;
}

export interface OpenCv {
  Mat: new () => CvMat;
  MatVector: new () => CvMatVector;
  Size: new (width: number, height: number) => unknown;
  TermCriteria: new (type: number, maxCount: number, epsilon: number) => unknown;
  matFromArray(rows: number, cols: number, type: number, data: ArrayLike<number>): CvMat;
  solvePnP(...a: [...PnPArgs, flags: number]): boolean;
  solvePnPRansac(
    ...a: [...PnPArgs, iterations: number, threshold: number, confidence: number, inliers: CvMat, flags: number]
  ): boolean;
  Rodrigues(src: CvMat, dst: CvMat): void;
  // calibrateCamera's only binding in opencv.js: with the deviations and the per-view errors.
  calibrateCameraExtended(
    ...a: [
      objectPoints: CvMatVector,
      imagePoints: CvMatVector,
      size: unknown,
      K: CvMat,
      dist: CvMat,
      rvecs: CvMatVector,
      tvecs: CvMatVector,
      sdIntrinsics: CvMat,
      sdExtrinsics: CvMat,
      perViewErrors: CvMat,
      flags: number,
      criteria: unknown,
    ]
  ): number;
  CV_64F: number;
  CV_32FC2: number;
  CV_32FC3: number;
  CALIB_FIX_ASPECT_RATIO: number;
  CALIB_ZERO_TANGENT_DIST: number;
  CALIB_FIX_K3: number;
  CALIB_FIX_PRINCIPAL_POINT: number;
  TermCriteria_COUNT: number;
  TermCriteria_EPS: number;
  SOLVEPNP_AP3P: number;
  SOLVEPNP_P3P: number;
  SOLVEPNP_EPNP: number;
  USAC_DEFAULT?: number;
}

/** opencv.js, initialised, or why it cannot be loaded. */
export async function loadOpenCv(): Promise<OpenCv | string> {
  try {
    const name = '@techstark/opencv-js';
    const mod = (await import(/* @vite-ignore */ name)) as { default?: unknown };
    let cv = (mod.default ?? mod) as OpenCv & { onRuntimeInitialized?: () => void; then?: unknown };
    if (cv instanceof Promise) cv = await cv;
    else if (typeof cv.solvePnP !== 'function') {
      await new Promise<void>((resolve) => {
        cv.onRuntimeInitialized = resolve;
      });
    }
    return cv;
  } catch (e) {
    return `not installed (npm install -D @techstark/opencv-js): ${(e as Error).message.split('\n')[0]}`;
  }
}

/** The camera matrix and zero distortion of a pinhole camera, as Mats (delete them after use). */
export function cameraMats(cv: OpenCv, fx: number, fy: number, cx: number, cy: number): CvMat[] {
  return [
    cv.matFromArray(3, 3, cv.CV_64F, [fx, 0, cx, 0, fy, cy, 0, 0, 1]),
    cv.matFromArray(4, 1, cv.CV_64F, [0, 0, 0, 0]),
  ];
}

export function deleteMats(mats: CvMat[]): void {
  for (const m of mats) m.delete();
}

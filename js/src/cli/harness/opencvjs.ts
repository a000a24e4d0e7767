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

export interface OpenCv {
  Mat: new () => CvMat;
  matFromArray(rows: number, cols: number, type: number, data: ArrayLike<number>): CvMat;
  solvePnP(...a: [...PnPArgs, flags: number]): boolean;
  solvePnPRansac(
    ...a: [...PnPArgs, iterations: number, threshold: number, confidence: number, inliers: CvMat, flags: number]
  ): boolean;
  Rodrigues(src: CvMat, dst: CvMat): void;
  CV_64F: number;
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

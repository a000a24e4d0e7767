// The core's lens-distortion model against an independent one (tests/node/brown-conrady.ts,
// OpenCV's formula, itself checked against opencv.js projectPoints): distort, undistort and
// project through a test helper built with the core (lambdatwist-camera-probe), then
// estimateAbsolutePose and refinePose on distorted pixels made by the reference, against the
// true pose. A core with p1 and p2 swapped (or any coefficient misread) fails every part.
import { execFileSync } from 'node:child_process';
import { existsSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { init, type Camera, type LambdaTwist } from '../../dist/index.js';
import { distortNormalized, projectPoint, undistortNormalized, type BrownConrady } from './brown-conrady.js';
import { axisAngle, rng, root, unit } from './helpers.js';

const probe = path.join(root, 'build', 'native', 'tests', 'native', 'lambdatwist-camera-probe');

// Typical barrel lenses, a pincushion one, strong tangential terms of both signs, radial only.
const CAMERAS: BrownConrady[] = [
  { fx: 500, fy: 500, cx: 320, cy: 240, k1: -0.28, k2: 0.07, p1: 0.001, p2: -0.0005, k3: 0 },
  { fx: 600, fy: 610, cx: 300, cy: 250, k1: 0.1, k2: -0.05, p1: -0.002, p2: 0.001, k3: 0.01 },
  { fx: 520, fy: 515, cx: 330, cy: 235, k1: -0.12, k2: 0.02, p1: 0.012, p2: -0.018, k3: -0.002 },
  { fx: 500, fy: 500, cx: 320, cy: 240, k1: -0.1, k2: 0, p1: 0, p2: 0, k3: 0 },
];
const swapped = (c: BrownConrady): BrownConrady => ({ ...c, p1: c.p2, p2: c.p1 });
const coefficients = (c: BrownConrady) => [c.fx, c.fy, c.cx, c.cy, c.k1, c.k2, c.p1, c.p2, c.k3];

/** R (row-major) of the rotation vector w. */
const rotation = (w: number[]): number[] => axisAngle(unit(w), Math.hypot(...w));

function runProbe(mode: string, input: number[]): Float64Array {
  const bytes = Buffer.from(new Float64Array(input).buffer);
  const out = execFileSync(probe, [mode], { input: bytes, maxBuffer: 1 << 26 });
  return new Float64Array(out.buffer.slice(out.byteOffset, out.byteOffset + out.byteLength));
}

// Normalised points over the image of a 640x480 camera at f = 500, and a bit beyond.
function normalisedGrid(seed: number, n: number): number[][] {
  const r = rng(seed);
  return Array.from({ length: n }, () => [1.4 * (r() - 0.5), 1.05 * (r() - 0.5)]);
}

// opencv.js (a dev dependency), loaded as Node loads it (CommonJS), not through vite's import.
type Cv = {
  Mat: new () => CvMat;
  matFromArray: (r: number, c: number, type: number, v: number[]) => CvMat;
  CV_64F: number;
  CV_64FC3: number;
  projectPoints: (...m: CvMat[]) => void;
  onRuntimeInitialized?: () => void;
};
type CvMat = { data64F: Float64Array; delete: () => void };
async function loadCv(): Promise<Cv> {
  let cv = createRequire(import.meta.url)('@techstark/opencv-js') as Cv | Promise<Cv>;
  if (cv instanceof Promise) cv = await cv;
  const loaded = cv as Cv;
  if (typeof loaded.projectPoints !== 'function')
    await new Promise<void>((resolve) => {
      loaded.onRuntimeInitialized = resolve;
    });
  return loaded;
}

let lt: LambdaTwist;
beforeAll(async () => {
  lt = await init();
});

describe("the reference model is OpenCV's", () => {
  it('equals opencv.js projectPoints (rvec, tvec, K, k1 k2 p1 p2 k3) to 1e-3 px, and its p1/p2-swapped copy does not', async () => {
    const cv = await loadCv();
    const r = rng(3);
    let compared = 0;
    for (const cam of CAMERAS) {
      const w = [0.3 * (r() - 0.5), 0.3 * (r() - 0.5), 0.3 * (r() - 0.5)];
      const R = rotation(w);
      const t = [0.1 * (r() - 0.5), 0.1 * (r() - 0.5), 4];
      const X: number[] = [];
      for (let i = 0; i < 100; ++i) X.push(2 * (r() - 0.5), 1.5 * (r() - 0.5), 2 * (r() - 0.5));
      const mats = [
        cv.matFromArray(100, 1, cv.CV_64FC3, X),
        cv.matFromArray(3, 1, cv.CV_64F, w),
        cv.matFromArray(3, 1, cv.CV_64F, t),
        cv.matFromArray(3, 3, cv.CV_64F, [cam.fx, 0, cam.cx, 0, cam.fy, cam.cy, 0, 0, 1]),
        cv.matFromArray(5, 1, cv.CV_64F, [cam.k1, cam.k2, cam.p1, cam.p2, cam.k3]),
        new cv.Mat(),
      ];
      try {
        cv.projectPoints(...mats);
        const uv = mats[5].data64F;
        let worst = 0,
          worstSwapped = 0;
        for (let i = 0; i < 100; ++i) {
          const p = projectPoint(cam, R, t, X.slice(3 * i, 3 * i + 3))!;
          const q = projectPoint(swapped(cam), R, t, X.slice(3 * i, 3 * i + 3))!;
          worst = Math.max(worst, Math.hypot(p[0] - uv[2 * i], p[1] - uv[2 * i + 1]));
          worstSwapped = Math.max(worstSwapped, Math.hypot(q[0] - uv[2 * i], q[1] - uv[2 * i + 1]));
          ++compared;
        }
        expect(worst).toBeLessThan(1e-3); // opencv.js returns some values rounded to float32
        if (cam.p1 !== cam.p2) expect(worstSwapped).toBeGreaterThan(0.05);
      } finally {
        for (const m of mats) m.delete();
      }
    }
    expect(compared).toBe(400);
  });
});

describe("the core's camera model against the reference", () => {
  it('is built (lambdatwist-camera-probe)', () => {
    expect(existsSync(probe), `${probe}: run node scripts/build-native.mjs`).toBe(true);
  });

  it("distort: the reference's values to 1e-14 on 2,000 points per camera", () => {
    for (const cam of CAMERAS) {
      const pts = normalisedGrid(5, 2000);
      const out = runProbe('distort', [...coefficients(cam), ...pts.flat()]);
      expect(out.length).toBe(4000);
      let worst = 0;
      pts.forEach(([x, y], i) => {
        const [xd, yd] = distortNormalized(cam, x, y);
        worst = Math.max(worst, Math.abs(out[2 * i] - xd), Math.abs(out[2 * i + 1] - yd));
      });
      expect(worst, JSON.stringify(cam)).toBeLessThan(1e-14);
    }
  });

  it("undistort: inverts the reference's distortion to 1e-12 and agrees with OpenCV's iteration; beyond the fold it says so", () => {
    for (const cam of CAMERAS) {
      const pts = normalisedGrid(6, 2000);
      const distorted = pts.map(([x, y]) => distortNormalized(cam, x, y));
      const out = runProbe('undistort', [...coefficients(cam), ...distorted.flat()]);
      let worst = 0,
        worstReference = 0,
        inverted = 0;
      pts.forEach(([x, y], i) => {
        expect(out[3 * i], `${JSON.stringify(cam)} point ${i}`).toBe(1);
        worst = Math.max(worst, Math.abs(out[3 * i + 1] - x), Math.abs(out[3 * i + 2] - y));
        const ref = undistortNormalized(cam, distorted[i][0], distorted[i][1]);
        if (ref) {
          ++inverted;
          worstReference = Math.max(
            worstReference,
            Math.abs(out[3 * i + 1] - ref[0]),
            Math.abs(out[3 * i + 2] - ref[1]),
          );
        }
      });
      expect(worst, JSON.stringify(cam)).toBeLessThan(1e-12);
      expect(inverted).toBeGreaterThan(1900); // the fixed point converges almost everywhere here
      expect(worstReference).toBeLessThan(1e-12);
    }
    // Far beyond the fold of a strong barrel model no point distorts to (5, 5).
    const barrel = { ...CAMERAS[3], k1: -0.5 };
    expect(runProbe('undistort', [...coefficients(barrel), 5, 5])[0]).toBe(0);
    expect(undistortNormalized(barrel, 5, 5)).toBeNull();
  });

  it("project: the reference's pixels to 1e-9 px under random poses; points behind the camera refused", () => {
    const r = rng(7);
    for (const cam of CAMERAS) {
      const R = rotation([r() - 0.5, r() - 0.5, r() - 0.5]);
      const t = [r() - 0.5, r() - 0.5, 3 + r()];
      const X: number[] = [];
      for (let i = 0; i < 1000; ++i) X.push(4 * (r() - 0.5), 4 * (r() - 0.5), 8 * (r() - 0.5));
      const out = runProbe('project', [...coefficients(cam), ...R, ...t, ...X]);
      let worst = 0,
        behind = 0,
        front = 0;
      for (let i = 0; i < 1000; ++i) {
        const p = projectPoint(cam, R, t, X.slice(3 * i, 3 * i + 3));
        if (!p) {
          ++behind;
          expect(out[3 * i]).toBe(0);
          continue;
        }
        ++front;
        expect(out[3 * i]).toBe(1);
        // Only where the model is used (points that land near the image): far outside it the
        // r^6 terms make pixels huge, and 1e-9 px is no longer rounding.
        if (Math.abs(p[0] - cam.cx) < 800 && Math.abs(p[1] - cam.cy) < 600)
          worst = Math.max(worst, Math.hypot(out[3 * i + 1] - p[0], out[3 * i + 2] - p[1]));
      }
      expect(behind).toBeGreaterThan(0);
      expect(front).toBeGreaterThan(500);
      expect(worst, JSON.stringify(cam)).toBeLessThan(1e-9);
    }
  });
});

describe('estimateAbsolutePose and refinePose on pixels distorted by the reference', () => {
  // Camera 3-6 units from the origin looking at it, 80 points in [-1, 1]^3 inside the image,
  // exact pixels from the reference model, 30 % of them replaced by random pixels.
  function scene(seed: number, cam: BrownConrady) {
    const r = rng(seed);
    const w = [0.4 * (r() - 0.5), 0.4 * (r() - 0.5), 2 * Math.PI * (r() - 0.5)];
    const R = rotation(w);
    const t = [0.3 * (r() - 0.5), 0.3 * (r() - 0.5), 3 + 3 * r()];
    const n = 80;
    const px = new Float64Array(2 * n),
      X = new Float64Array(3 * n);
    for (let i = 0; i < n; ) {
      const P = [2 * r() - 1, 2 * r() - 1, 2 * r() - 1];
      const p = projectPoint(cam, R, t, P);
      if (!p || p[0] < 0 || p[0] > 640 || p[1] < 0 || p[1] > 480) continue;
      X.set(P, 3 * i);
      px.set(p, 2 * i);
      ++i;
    }
    for (let i = 0; i < 24; ++i) px.set([640 * r(), 480 * r()], 2 * i);
    return { px, X, R, t };
  }
  const poseError = (p: { R: ArrayLike<number>; t: ArrayLike<number> }, R: number[], t: number[]) =>
    Math.max(...R.map((v, k) => Math.abs(p.R[k] - v)), ...t.map((v, k) => Math.abs(p.t[k] - v)));

  it('recover the true pose to 1e-9 with every camera, and a camera with p1 and p2 swapped does not', () => {
    for (const [k, cam] of CAMERAS.entries()) {
      for (let trial = 0; trial < 5; ++trial) {
        const s = scene(100 * k + trial, cam);
        const est = lt.estimateAbsolutePose(s.px, s.X, cam as Camera);
        expect(poseError(est.pose, s.R, s.t), `camera ${k} trial ${trial}`).toBeLessThan(1e-9);
        for (let i = 24; i < 80; ++i) expect(est.inliers[i], `camera ${k} trial ${trial} point ${i}`).toBe(1);
        const refined = lt.refinePose(s.px.subarray(48), s.X.subarray(72), cam as Camera, est.pose);
        expect(poseError(refined.pose, s.R, s.t)).toBeLessThan(1e-9);
        expect(refined.score).toBeLessThan(1e-12);
        if (cam.p1 !== cam.p2) {
          // The same pixels read with p1 and p2 swapped: another pose, or none.
          let off = Infinity;
          try {
            off = poseError(lt.estimateAbsolutePose(s.px, s.X, swapped(cam) as Camera).pose, s.R, s.t);
          } catch (e) {
            expect((e as { code: string }).code).toBe('NO_MODEL');
          }
          expect(off, `camera ${k} trial ${trial}, p1/p2 swapped`).toBeGreaterThan(1e-6);
        }
      }
    }
  });
});

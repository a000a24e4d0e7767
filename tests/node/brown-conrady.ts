// An independent Brown-Conrady camera model, written from OpenCV's documentation (calib3d,
// "Detailed Description": the pinhole model with distortion coefficients (k1, k2, p1, p2, k3)),
// not from the core: the reference that tests/node/distortion.test.ts checks the core's
// distort, undistort and project against (and itself checks against opencv.js projectPoints).
//
//   x' = X/Z, y' = Y/Z, r^2 = x'^2 + y'^2
//   x'' = x' (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x' y' + p2 (r^2 + 2 x'^2)
//   y'' = y' (1 + k1 r^2 + k2 r^4 + k3 r^6) + p1 (r^2 + 2 y'^2) + 2 p2 x' y'
//   u = fx x'' + cx,  v = fy y'' + cy
//
// Written term by term (r^4 and r^6 as products, no Horner form), so it agrees with the core
// to rounding, not bit for bit. undistort is OpenCV's undistortPoints iteration (fixed point
// on x' = (x'' - tangential) / radial), not the core's Newton.
import type { FullCamera } from '../../dist/index.js';

/** The coefficients: the API's FullCamera (only the type is the library's, not the formulas). */
export type BrownConrady = FullCamera;

export function distortNormalized(c: BrownConrady, x: number, y: number): [number, number] {
  const r2 = x * x + y * y;
  const r4 = r2 * r2;
  const r6 = r4 * r2;
  const radial = 1 + c.k1 * r2 + c.k2 * r4 + c.k3 * r6;
  const tx = 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
  const ty = c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
  return [x * radial + tx, y * radial + ty];
}

/** OpenCV's undistortPoints iteration; null if it has not converged (e.g. beyond the model's fold). */
export function undistortNormalized(c: BrownConrady, xd: number, yd: number): [number, number] | null {
  let x = xd,
    y = yd;
  for (let it = 0; it < 500; ++it) {
    const r2 = x * x + y * y;
    const icdist = 1 / (1 + c.k1 * r2 + c.k2 * r2 * r2 + c.k3 * r2 * r2 * r2);
    const dx = 2 * c.p1 * x * y + c.p2 * (r2 + 2 * x * x);
    const dy = c.p1 * (r2 + 2 * y * y) + 2 * c.p2 * x * y;
    const nx = (xd - dx) * icdist,
      ny = (yd - dy) * icdist;
    const step = Math.abs(nx - x) + Math.abs(ny - y);
    x = nx;
    y = ny;
    if (step < 1e-17) break;
  }
  const [rx, ry] = distortNormalized(c, x, y);
  return Number.isFinite(x + y) && Math.hypot(rx - xd, ry - yd) < 1e-13 ? [x, y] : null;
}

/** Pixel of world point X under pose (R row-major, t: lambda y = R X + t); null if behind the camera. */
export function projectPoint(
  c: BrownConrady,
  R: ArrayLike<number>,
  t: ArrayLike<number>,
  X: ArrayLike<number>,
): [number, number] | null {
  const v = [0, 1, 2].map((r) => R[3 * r] * X[0] + R[3 * r + 1] * X[1] + R[3 * r + 2] * X[2] + t[r]);
  if (!(v[2] > 0)) return null;
  const [xd, yd] = distortNormalized(c, v[0] / v[2], v[1] / v[2]);
  return [c.fx * xd + c.cx, c.fy * yd + c.cy];
}

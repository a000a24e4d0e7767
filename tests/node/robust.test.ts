// estimateAbsolutePose, refinePose, solveP4P from TypeScript: the truth on exact data, bitwise
// equal to the native build, deterministic, typed errors, module state intact after each.
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import { beforeAll, describe, expect, it } from 'vitest';
import { init, type Camera, type LambdaTwist, type Pose } from '../../dist/index.js';
import { expectErrorCode, readFloat64, rng, runNative, tempDir } from './helpers.js';

let lt: LambdaTwist;
beforeAll(async () => {
  lt = await init();
});

const CAM: Camera = { fx: 500, fy: 500, cx: 320, cy: 240 };

interface Scene {
  px: Float64Array;
  X: Float64Array;
  R: number[];
  t: number[];
  outlier: Uint8Array;
}

function distortPoint(c: Camera, x: number, y: number): [number, number] {
  const k1 = c.k1 ?? 0,
    k2 = c.k2 ?? 0,
    p1 = c.p1 ?? 0,
    p2 = c.p2 ?? 0,
    k3 = c.k3 ?? 0;
  const r2 = x * x + y * y,
    radial = 1 + r2 * (k1 + r2 * (k2 + r2 * k3));
  return [x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x), y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y];
}

// Camera at distance [2, 8] looking at the origin, points in [-1, 1]^3 (z = 0 if planar) inside
// the 640x480 image, uniform noise of +-noise px, a fraction of pixels replaced by random ones.
function scene(seed: number, n: number, outliers: number, noise: number, planar = false, cam: Camera = CAM): Scene {
  const r = rng(seed);
  const u = () => 2 * r() - 1;
  let d: number[];
  do d = [u(), u(), u()];
  while (Math.hypot(...d) > 1 || Math.hypot(...d) < 0.1 || (planar && d[2] / Math.hypot(...d) < 0.5));
  const dist = 2 + 6 * r(),
    len = Math.hypot(...d);
  const C = d.map((v) => (v / len) * dist);
  const z = C.map((v) => -v / dist);
  const a = Math.abs(z[0]) < 0.9 ? [1, 0, 0] : [0, 1, 0];
  const cross = (p: number[], q: number[]) => [
    p[1] * q[2] - p[2] * q[1],
    p[2] * q[0] - p[0] * q[2],
    p[0] * q[1] - p[1] * q[0],
  ];
  let x = cross(a, z);
  const xl = Math.hypot(...x);
  x = x.map((v) => v / xl);
  const roll = Math.PI * u();
  const y0 = cross(z, x);
  x = x.map((v, i) => Math.cos(roll) * v + Math.sin(roll) * y0[i]);
  const y = cross(z, x);
  const R = [...x, ...y, ...z];
  const t = [0, 1, 2].map((i) => -(R[3 * i] * C[0] + R[3 * i + 1] * C[1] + R[3 * i + 2] * C[2]));
  const px = new Float64Array(2 * n),
    X = new Float64Array(3 * n),
    outlier = new Uint8Array(n);
  for (let i = 0; i < n; ) {
    const P = [u(), u(), planar ? 0 : u()];
    const p = [0, 1, 2].map((k) => R[3 * k] * P[0] + R[3 * k + 1] * P[1] + R[3 * k + 2] * P[2] + t[k]);
    if (p[2] <= 0) continue;
    const [xd, yd] = distortPoint(cam, p[0] / p[2], p[1] / p[2]);
    const pu = cam.fx * xd + cam.cx,
      pv = cam.fy * yd + cam.cy;
    if (pu < 0 || pu > 640 || pv < 0 || pv > 480) continue;
    X.set(P, 3 * i);
    px[2 * i] = pu + noise * u();
    px[2 * i + 1] = pv + noise * u();
    ++i;
  }
  for (let i = 0; i < Math.round(outliers * n); ++i) {
    // the first ones: the order is random anyway
    outlier[i] = 1;
    px[2 * i] = 640 * r();
    px[2 * i + 1] = 480 * r();
  }
  return { px, X, R, t, outlier };
}

function poseError(p: Pose, s: Scene): number {
  let e = 0;
  for (let i = 0; i < 9; ++i) e = Math.max(e, Math.abs(p.R[i] - s.R[i]));
  for (let i = 0; i < 3; ++i) e = Math.max(e, Math.abs(p.t[i] - s.t[i]));
  return e;
}

function expectError(fn: () => unknown, code: string) {
  expectErrorCode(fn, code);
  expectHealthy();
}

const healthy = scene(99, 60, 0.3, 0);
function expectHealthy() {
  const r = lt.estimateAbsolutePose(healthy.px, healthy.X, CAM);
  expect(poseError(r.pose, healthy)).toBeLessThan(1e-9);
}

describe('estimateAbsolutePose', () => {
  it('recovers the truth and exactly the inliers on noise-free data with 50% outliers', () => {
    for (let k = 0; k < 10; ++k) {
      const s = scene(k + 1, 100, 0.5, 0);
      const r = lt.estimateAbsolutePose(s.px, s.X, CAM);
      expect(poseError(r.pose, s)).toBeLessThan(1e-9);
      expect(r.inliers).toBeInstanceOf(Uint8Array);
      expect(r.inliers.length).toBe(100);
      for (let i = 0; i < 100; ++i) if (!s.outlier[i]) expect(r.inliers[i]).toBe(1);
      expect(r.numInliers).toBe(r.inliers.reduce((a, b) => a + b, 0));
      expect(r.numInliers).toBeLessThan(60); // a replaced pixel rarely lands within 4 px
      expect(r.iterations).toBeGreaterThan(0);
      expect(r.refinements).toBeGreaterThanOrEqual(2);
      expect(r.score).toBeGreaterThanOrEqual(16 * (100 - r.numInliers));
      expect(r.score).toBeLessThan(16 * (100 - r.numInliers) + 1e-9);
      expect(Math.hypot(...r.pose.q)).toBeCloseTo(1, 12);
    }
  });

  it("gives the native build's bits (pixels, noise, every loss, distortion)", () => {
    const dir = tempDir();
    const problems: {
      s: Scene;
      n: number;
      cam: Camera;
      opts: { threshold: number; seed: number; loss: number; refine: boolean };
    }[] = [];
    const distorted: Camera = {
      fx: 480,
      fy: 520,
      cx: 330,
      cy: 230,
      k1: -0.2,
      k2: 0.05,
      p1: 0.001,
      p2: -0.001,
      k3: 0.002,
    };
    for (let k = 0; k < 24; ++k) {
      const n = [50, 100, 200][k % 3];
      const cam = k % 4 === 3 ? distorted : CAM;
      problems.push({
        s: scene(500 + k, n, [0, 0.25, 0.5, 0.75][k % 4], 1, k % 5 === 4, cam),
        n,
        cam,
        opts: { threshold: 4 + (k % 2), seed: k, loss: k % 3, refine: k % 7 !== 6 },
      });
    }
    const values: number[] = [];
    for (const { s, n, cam, opts } of problems) {
      values.push(
        n,
        cam.fx,
        cam.fy,
        cam.cx,
        cam.cy,
        cam.k1 ?? 0,
        cam.k2 ?? 0,
        cam.p1 ?? 0,
        cam.p2 ?? 0,
        cam.k3 ?? 0,
        opts.threshold,
        0.9999,
        0,
        10000,
        opts.seed,
        opts.loss,
        opts.refine ? 1 : 0,
        ...s.px,
        ...s.X,
      );
    }
    const input = path.join(dir, 'robust.in'),
      output = path.join(dir, 'robust.out');
    writeFileSync(input, new Uint8Array(new Float64Array(values).buffer));
    runNative(['robust', '--input', input, '--output', output]);
    const native = readFloat64(output);
    let at = 0;
    for (const { s, n, cam, opts } of problems) {
      const r = lt.estimateAbsolutePose(s.px, s.X, cam, {
        threshold: opts.threshold,
        seed: opts.seed,
        loss: (['truncated', 'huber', 'cauchy'] as const)[opts.loss],
        refine: opts.refine,
      });
      expect(native[at]).toBe(0);
      expect([r.numInliers, r.iterations, r.refinements, r.score]).toEqual(Array.from(native.subarray(at + 1, at + 5)));
      expect(Array.from(r.pose.R)).toEqual(Array.from(native.subarray(at + 5, at + 14)));
      expect(Array.from(r.pose.t)).toEqual(Array.from(native.subarray(at + 14, at + 17)));
      expect(Array.from(r.inliers)).toEqual(Array.from(native.subarray(at + 24, at + 24 + n)));
      at += 24 + n;
    }
    expect(at).toBe(native.length);
  });

  it('is deterministic for a seed, and the seed matters', () => {
    const s = scene(7, 200, 0.75, 1);
    const a = lt.estimateAbsolutePose(s.px, s.X, CAM, { seed: 5 });
    const b = lt.estimateAbsolutePose(s.px, s.X, CAM, { seed: 5 });
    expect(b).toEqual(a);
    // Without refinement the pose is that of the best minimal sample, which depends on the seed.
    const raw = [1, 2, 3, 4].map((seed) => lt.estimateAbsolutePose(s.px, s.X, CAM, { seed, refine: false }).pose.t[0]);
    expect(new Set(raw).size).toBeGreaterThan(1);
  });

  it('honours minIterations, maxIterations and refine (each where it must change the result, and where it must not)', () => {
    const s = scene(8, 50, 0, 1);
    expect(lt.estimateAbsolutePose(s.px, s.X, CAM, { minIterations: 123 }).iterations).toBe(123);
    // 50 % outliers: the defaults stop adaptively after 143 samples (w = 0.5, confidence 0.9999).
    const mid = scene(9, 100, 0.5, 1);
    const d = lt.estimateAbsolutePose(mid.px, mid.X, CAM);
    expect(d.iterations).toBe(143);
    // A cap below that ends the search at the cap with the best model so far (a pose, not NO_MODEL).
    const capped = lt.estimateAbsolutePose(mid.px, mid.X, CAM, { maxIterations: 40 });
    expect(capped.iterations).toBe(40);
    expect(capped.numInliers).toBeGreaterThanOrEqual(40);
    expect(poseError(capped.pose, mid)).toBeLessThan(0.05);
    // A cap or a minimum that the adaptive count does not reach changes nothing.
    expect(lt.estimateAbsolutePose(mid.px, mid.X, CAM, { maxIterations: 1000 })).toEqual(d);
    expect(lt.estimateAbsolutePose(mid.px, mid.X, CAM, { minIterations: 5 })).toEqual(d);
    // confidence: lower needs fewer samples; on an all-inlier scene it changes nothing.
    expect(lt.estimateAbsolutePose(mid.px, mid.X, CAM, { confidence: 0.99 }).iterations).toBe(72);
    expect(lt.estimateAbsolutePose(s.px, s.X, CAM, { confidence: 0.5 })).toEqual(
      lt.estimateAbsolutePose(s.px, s.X, CAM),
    );
    expect(lt.estimateAbsolutePose(s.px, s.X, CAM, { refine: false }).refinements).toBe(0);
  });

  it('bearing variant: threshold in radians', () => {
    const s = scene(10, 100, 0.5, 0);
    const b = new Float64Array(300);
    for (let i = 0; i < 100; ++i)
      b.set([((s.px[2 * i] - 320) / 500) * 3, ((s.px[2 * i + 1] - 240) / 500) * 3, 3], 3 * i);
    const r = lt.estimateAbsolutePoseBearings(b, s.X, { threshold: 4 / 500 });
    expect(poseError(r.pose, s)).toBeLessThan(1e-9);
  });
});

describe('refinePose and solveP4P', () => {
  it('refinePose converges from a perturbed pose on exact data', () => {
    const s = scene(11, 40, 0, 0);
    const c = Math.cos(0.05),
      sn = Math.sin(0.05); // 2.9 degrees about z, then t moved
    const R = new Float64Array(9);
    for (let col = 0; col < 3; ++col) {
      R[col] = c * s.R[col] - sn * s.R[3 + col];
      R[3 + col] = sn * s.R[col] + c * s.R[3 + col];
      R[6 + col] = s.R[6 + col];
    }
    const initial = {
      R,
      t: new Float64Array([s.t[0] + 0.1, s.t[1] - 0.1, s.t[2] + 0.1]),
      q: new Float64Array(4),
      center: new Float64Array(3),
    };
    const r = lt.refinePose(s.px, s.X, CAM, initial, { loss: 'cauchy' });
    expect(poseError(r.pose, s)).toBeLessThan(1e-9);
    expect(r.numInliers).toBe(40);
    expect(r.refinements).toBe(1);
  });

  it('solveP4P: planar marker corners, exact', () => {
    const corners = new Float64Array([-0.1, -0.1, 0, 0.1, -0.1, 0, 0.1, 0.1, 0, -0.1, 0.1, 0]);
    for (let k = 0; k < 50; ++k) {
      const s = scene(600 + k, 4, 0, 0, true);
      const px = new Float64Array(8);
      for (let i = 0; i < 4; ++i) {
        const P = corners.subarray(3 * i, 3 * i + 3);
        const p = [0, 1, 2].map((j) => s.R[3 * j] * P[0] + s.R[3 * j + 1] * P[1] + s.R[3 * j + 2] * P[2] + s.t[j]);
        px.set([(500 * p[0]) / p[2] + 320, (500 * p[1]) / p[2] + 240], 2 * i);
      }
      const pose = lt.solveP4P(px, corners, CAM);
      expect(poseError(pose, s)).toBeLessThan(1e-9);
    }
  });
});

describe('bad input', () => {
  const s = scene(12, 20, 0, 0.5);
  it('throws typed errors and leaves the module healthy', () => {
    expectError(() => lt.estimateAbsolutePose(s.px.subarray(0, 6), s.X.subarray(0, 9), CAM), 'TOO_FEW_POINTS');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X.subarray(0, 30), CAM), 'WRONG_LENGTH');
    expectError(() => lt.estimateAbsolutePose(s.px.subarray(0, 39), s.X, CAM), 'WRONG_LENGTH');
    expectError(() => lt.estimateAbsolutePose('abc' as unknown as Float64Array, s.X, CAM), 'INVALID_ARGUMENT');
    for (const bad of [NaN, Infinity, -Infinity]) {
      const px = s.px.slice();
      px[5] = bad;
      expectError(() => lt.estimateAbsolutePose(px, s.X, CAM), 'NON_FINITE');
      const X = s.X.slice();
      X[7] = bad;
      expectError(() => lt.estimateAbsolutePose(s.px, X, CAM), 'NON_FINITE');
      expectError(() => lt.estimateAbsolutePose(s.px, s.X, { ...CAM, k1: bad }), 'INVALID_CAMERA');
    }
    expectError(() => lt.estimateAbsolutePose(s.px, new Float64Array(60).fill(0.5), CAM), 'DEGENERATE');
    const line = new Float64Array(60).map((_, i) =>
      i % 3 === 0 ? Math.floor(i / 3) * 0.1 : i % 3 === 1 ? 1 : 0.5 * Math.floor(i / 3),
    );
    expectError(() => lt.estimateAbsolutePose(s.px, line, CAM), 'DEGENERATE');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, { ...CAM, fx: 0 }), 'INVALID_CAMERA');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, { fx: 500, fy: 500, cx: 320 } as Camera), 'INVALID_CAMERA');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, null as unknown as Camera), 'INVALID_CAMERA');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, CAM, { threshold: -1 }), 'INVALID_ARGUMENT');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, CAM, { confidence: 2 }), 'INVALID_ARGUMENT');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, CAM, { maxIterations: 1.5 }), 'INVALID_ARGUMENT');
    expectError(
      () => lt.estimateAbsolutePose(s.px, s.X, CAM, { minIterations: 10, maxIterations: 5 }),
      'INVALID_ARGUMENT',
    );
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, CAM, { seed: -1 }), 'INVALID_ARGUMENT');
    expectError(() => lt.estimateAbsolutePose(s.px, s.X, CAM, { loss: 'l1' as 'huber' }), 'INVALID_ARGUMENT');
    expectError(() => lt.estimateAbsolutePose(new Float64Array(40).fill(100), s.X, CAM), 'NO_MODEL');
    const b = new Float64Array(60).fill(1);
    b.fill(0, 0, 3);
    expectError(() => lt.estimateAbsolutePoseBearings(b, s.X), 'DEGENERATE');
    const initial = lt.estimateAbsolutePose(s.px, s.X, CAM).pose;
    expectError(() => lt.refinePose(s.px, s.X, CAM, { ...initial, t: new Float64Array([0, NaN, 1]) }), 'NON_FINITE');
    expectError(() => lt.refinePose(s.px, s.X, CAM, { ...initial, R: new Float64Array(4) }), 'WRONG_LENGTH');
    expectError(
      () => lt.refinePose(s.px, s.X, CAM, { ...initial, R: new Float64Array(9).fill(0.5) }),
      'INVALID_ARGUMENT',
    );
    expectError(() => lt.solveP4P(s.px.subarray(0, 6), s.X.subarray(0, 9), CAM), 'TOO_FEW_POINTS');
    expectError(() => lt.solveP4P(s.px.subarray(0, 10), s.X.subarray(0, 15), CAM), 'WRONG_LENGTH');
    expectError(() => lt.solveP4P(s.px.subarray(0, 8), line.subarray(0, 12), CAM), 'DEGENERATE');
  });

  it('does not grow the module memory across repeated calls', () => {
    const big = scene(13, 500, 0.5, 1);
    lt.estimateAbsolutePose(big.px, big.X, CAM);
    const bytes = lt.memoryBytes;
    for (let k = 0; k < 200; ++k) lt.estimateAbsolutePose(big.px, big.X, CAM, { seed: k });
    expect(lt.memoryBytes).toBe(bytes);
  });

  it('throws NOT_INITIALIZED after dispose', async () => {
    const other = await init();
    other.dispose();
    expectErrorCode(() => other.estimateAbsolutePose(s.px, s.X, CAM), 'NOT_INITIALIZED');
  });
});

// solveSquareMarker and solvePlanarP4P from TypeScript: both poses of the planar ambiguity, the
// truth among them on exact data, best first, every input form the same bits, the SIMD and
// baseline modules the same bits, typed errors with the module healthy after each.
//
// (lambdatwist-native has no marker command, so the wasm/native comparison is done by the
// native tests' own fixtures (tests/native/test_marker.cpp); here the SIMD and baseline builds,
// compiled from the same sources with different code generation, must agree bit for bit.)
import { beforeAll, describe, expect, it } from 'vitest';
import { init, type Camera, type LambdaTwist, type MarkerPose, type Pose } from '../../dist/index.js';
import { axisAngle, expectErrorCode, outcome, rng, rotationOf } from './helpers.js';

let lt: LambdaTwist;
let baseline: LambdaTwist;
let healthyExpected: MarkerPose[];
beforeAll(async () => {
  lt = await init();
  baseline = await init({ simd: false });
  healthyExpected = healthyResult();
});

const CAM: Camera = { fx: 1000, fy: 1000, cx: 640, cy: 360 };
const DEG = Math.PI / 180;

type Mat = number[]; // 3x3 row-major
const mul = (A: Mat, B: Mat): Mat => {
  const C: Mat = [];
  for (let r = 0; r < 3; ++r)
    for (let c = 0; c < 3; ++c) C.push(A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c]);
  return C;
};
const apply = (R: Mat, t: number[], P: ArrayLike<number>): number[] =>
  [0, 1, 2].map((i) => R[3 * i] * P[0] + R[3 * i + 1] * P[1] + R[3 * i + 2] * P[2] + t[i]);
// The corners of a square of side `size` in its own frame, in SOLVEPNP_IPPE_SQUARE order.
function squareCorners(size: number): Float64Array {
  const h = size / 2;
  return new Float64Array([-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0]);
}

function project(R: Mat, t: number[], X: ArrayLike<number>, cam: Camera = CAM): Float64Array {
  const n = X.length / 3,
    px = new Float64Array(2 * n);
  for (let i = 0; i < n; ++i) {
    const p = apply(R, t, [X[3 * i], X[3 * i + 1], X[3 * i + 2]]);
    px[2 * i] = (cam.fx * p[0]) / p[2] + cam.cx;
    px[2 * i + 1] = (cam.fy * p[1]) / p[2] + cam.cy;
  }
  return px;
}

interface Marker {
  px: Float64Array;
  size: number;
  R: Mat;
  t: number[];
}

// A square marker of side 2-20 cm at 0.3-3 m, seen at up to 60 degrees from its normal, any
// in-plane rotation, anywhere in the 1280x720 image; noise: Gaussian, sigma in pixels.
function marker(seed: number, noise = 0): Marker {
  const r = rng(seed);
  const gauss = () => Math.sqrt(-2 * Math.log(1 - r())) * Math.cos(2 * Math.PI * r());
  for (;;) {
    const size = 0.02 + 0.18 * r();
    const dist = 0.3 + 2.7 * r();
    const roll = 2 * Math.PI * r(),
      tilt = 60 * DEG * r(),
      phi = 2 * Math.PI * r();
    // Facing the camera (marker +z towards it, marker y up = image y down), tilted, rolled.
    const R = mul(
      axisAngle([Math.cos(phi), Math.sin(phi), 0], tilt),
      mul([1, 0, 0, 0, -1, 0, 0, 0, -1], axisAngle([0, 0, 1], roll)),
    );
    const dir = [(2 * r() - 1) * 0.5, (2 * r() - 1) * 0.3, 1];
    const len = Math.hypot(...dir);
    const t = dir.map((v) => (v / len) * dist);
    // The angle between the marker's normal (column 2 of R) and the line of sight to its centre.
    const cosView = -(R[2] * t[0] + R[5] * t[1] + R[8] * t[2]) / dist;
    if (cosView < Math.cos(60 * DEG)) continue;
    const X = squareCorners(size);
    if ([0, 1, 2, 3].some((i) => apply(R, t, X.subarray(3 * i, 3 * i + 3))[2] <= 0.05)) continue;
    const px = project(R, t, X);
    if (px.some((v, i) => v < 0 || v > (i % 2 === 0 ? 1280 : 720))) continue;
    for (let i = 0; i < 8; ++i) px[i] += noise * gauss();
    return { px, size, R, t };
  }
}

function poseError(p: Pose, R: Mat, t: number[]): number {
  let e = 0;
  for (let i = 0; i < 9; ++i) e = Math.max(e, Math.abs(p.R[i] - R[i]));
  for (let i = 0; i < 3; ++i) e = Math.max(e, Math.abs(p.t[i] - t[i]));
  return e;
}
const poseDistance = (a: Pose, b: Pose) => poseError(a, Array.from(b.R), Array.from(b.t));

// The rms pixel error of the four points under a pose (no distortion).
function rms(p: Pose, px: ArrayLike<number>, X: ArrayLike<number>): number {
  const proj = project(Array.from(p.R), Array.from(p.t), X);
  let s = 0;
  for (let i = 0; i < 8; ++i) s += (proj[i] - px[i]) ** 2;
  return Math.sqrt(s / 4);
}

// Every value of the poses, for bitwise comparisons (toEqual compares numbers with Object.is).
const bits = (poses: MarkerPose[]) => poses.map((p) => [...p.R, ...p.t, ...p.q, ...p.center, p.rmsError]);

// A well-formed MarkerPose: a plain object of the four arrays and the error, all finite, q the
// unit quaternion of R with w >= 0, centre = -R^T t.
function expectWellFormed(p: MarkerPose): void {
  expect(Object.getPrototypeOf(p)).toBe(Object.prototype);
  expect(Object.keys(p)).toEqual(['R', 't', 'q', 'center', 'rmsError']);
  expect([p.R.length, p.t.length, p.q.length, p.center.length]).toEqual([9, 3, 4, 3]);
  for (const a of [p.R, p.t, p.q, p.center]) expect(Array.isArray(a)).toBe(true);
  for (const v of [...p.R, ...p.t, ...p.q, ...p.center, p.rmsError]) expect(Number.isFinite(v)).toBe(true);
  expect(p.rmsError).toBeGreaterThanOrEqual(0);
  expect(Math.hypot(...p.q)).toBeCloseTo(1, 12);
  expect(p.q[0]).toBeGreaterThanOrEqual(0);
  const Rq = rotationOf(p.q);
  for (let i = 0; i < 9; ++i) expect(Math.abs(Rq[i] - p.R[i])).toBeLessThan(1e-12);
  for (let i = 0; i < 3; ++i) {
    const c = -(p.R[i] * p.t[0] + p.R[3 + i] * p.t[1] + p.R[6 + i] * p.t[2]);
    expect(Math.abs(c - p.center[i])).toBeLessThan(1e-12 * (1 + Math.hypot(...p.t)));
  }
}

const healthy = marker(4242);
const healthyResult = () => lt.solveSquareMarker(healthy.px, healthy.size, CAM);
function expectHealthy(): void {
  const r = healthyResult();
  expect(bits(r)).toEqual(bits(healthyExpected));
  expect(poseError(r[0], healthy.R, healthy.t)).toBeLessThan(1e-9);
}

describe('solveSquareMarker on exact corners', () => {
  it('returns the truth to 1e-9 among 1 or 2 poses, best first, with rmsError ~0 for it', () => {
    let two = 0,
      bestIsTruth = 0;
    for (let k = 0; k < 400; ++k) {
      const m = marker(1000 + k);
      const poses = lt.solveSquareMarker(m.px, m.size, CAM);
      expect(poses.length === 1 || poses.length === 2).toBe(true);
      const errors = poses.map((p) => poseError(p, m.R, m.t));
      const truth = errors.findIndex((e) => e < 1e-9);
      expect(truth).toBeGreaterThanOrEqual(0);
      expect(poses[truth].rmsError).toBeLessThan(1e-7);
      for (const p of poses) {
        expectWellFormed(p);
        // rmsError is the rms pixel error of the pose as returned.
        expect(Math.abs(p.rmsError - rms(p, m.px, squareCorners(m.size)))).toBeLessThan(1e-9 * (1 + p.rmsError));
      }
      if (poses.length === 2) {
        ++two;
        expect(poses[0].rmsError).toBeLessThanOrEqual(poses[1].rmsError);
        expect(poseDistance(poses[0], poses[1])).toBeGreaterThan(1e-6); // distinct poses only
        if (poses[1].rmsError > 1e-6) expect(truth).toBe(0);
      }
      bestIsTruth += truth === 0 ? 1 : 0;
    }
    // The mirror pose exists for most views (both fit, one worse); the truth always wins here.
    expect(two).toBeGreaterThan(200);
    expect(bestIsTruth).toBe(400);
  });

  it("recovers the truth under any in-plane rotation of one view (the corner order is the marker's)", () => {
    for (let k = 0; k < 36; ++k) {
      const R = mul(
        axisAngle([0.6, 0.8, 0], 35 * DEG),
        mul([1, 0, 0, 0, -1, 0, 0, 0, -1], axisAngle([0, 0, 1], k * 10 * DEG)),
      );
      const t = [0.1, -0.05, 1.2];
      const poses = lt.solveSquareMarker(project(R, t, squareCorners(0.15)), 0.15, CAM);
      expect(poseError(poses[0], R, t)).toBeLessThan(1e-9);
    }
  });

  it('scales t with size', () => {
    const m = marker(77);
    const a = lt.solveSquareMarker(m.px, m.size, CAM)[0];
    const b = lt.solveSquareMarker(m.px, 2 * m.size, CAM)[0];
    for (let i = 0; i < 9; ++i) expect(Math.abs(a.R[i] - b.R[i])).toBeLessThan(1e-12);
    for (let i = 0; i < 3; ++i) expect(Math.abs(2 * a.t[i] - b.t[i])).toBeLessThan(1e-12);
  });
});

describe('input forms and builds', () => {
  it('flat (Float64Array, number[]) and nested ([[u, v], ...] of arrays or Float64Arrays) give identical results', () => {
    for (let k = 0; k < 50; ++k) {
      const m = marker(2000 + k, 0.5);
      const p = Array.from(m.px);
      const ref = bits(lt.solveSquareMarker(m.px, m.size, CAM));
      expect(bits(lt.solveSquareMarker(p, m.size, CAM))).toEqual(ref);
      expect(
        bits(
          lt.solveSquareMarker(
            [
              [p[0], p[1]],
              [p[2], p[3]],
              [p[4], p[5]],
              [p[6], p[7]],
            ],
            m.size,
            CAM,
          ),
        ),
      ).toEqual(ref);
      expect(
        bits(
          lt.solveSquareMarker(
            [m.px.subarray(0, 2), m.px.subarray(2, 4), m.px.subarray(4, 6), m.px.subarray(6, 8)],
            m.size,
            CAM,
          ),
        ),
      ).toEqual(ref);
      expect(bits(lt.solveSquareMarker(new Float32Array(m.px.map(Math.fround)), m.size, CAM))).toEqual(
        bits(lt.solveSquareMarker(m.px.map(Math.fround), m.size, CAM)),
      );
      // The square's own corners through solvePlanarP4P: the same call underneath, the same bits.
      expect(bits(lt.solvePlanarP4P(m.px, squareCorners(m.size), CAM))).toEqual(ref);
    }
  });

  it('the SIMD and baseline modules give the same bits on 500 noisy markers and 200 planar scenes', () => {
    expect(lt.simd).toBe(true);
    expect(baseline.simd).toBe(false);
    let two = 0;
    for (let k = 0; k < 500; ++k) {
      const m = marker(3000 + k, 0.2 + (2 * (k % 5)) / 4);
      const a = lt.solveSquareMarker(m.px, m.size, CAM);
      expect(bits(baseline.solveSquareMarker(m.px, m.size, CAM))).toEqual(bits(a));
      two += a.length === 2 ? 1 : 0;
    }
    expect(two).toBeGreaterThan(250); // both branches compared, not only one
    for (let k = 0; k < 200; ++k) {
      const s = planarScene(5000 + k, 1);
      const a = lt.solvePlanarP4P(s.px, s.X, CAM);
      expect(bits(baseline.solvePlanarP4P(s.px, s.X, CAM))).toEqual(bits(a));
    }
  });
});

// Four points in an arbitrary plane of the world (a marker moved by a rigid motion M, c), seen
// by the marker scene's camera: the world pose is R M^T, t - R M^T c.
function planarScene(seed: number, noise = 0) {
  const m = marker(seed, 0);
  const r = rng(seed + 7);
  const axis = [2 * r() - 1, 2 * r() - 1, 2 * r() - 1];
  const l = Math.hypot(...axis);
  const M = axisAngle(
    axis.map((v) => v / l),
    Math.PI * r(),
  );
  const c = [3 * r() - 1.5, 3 * r() - 1.5, 3 * r() - 1.5];
  // Irregular corners in the marker's plane (no three on a line), then moved into the world.
  const local = new Float64Array(12);
  const h = m.size / 2;
  [
    [-h, h],
    [h, h],
    [h, -h],
    [-h, -h],
  ].forEach(([x, y], i) => {
    local.set([x * (0.7 + 0.6 * r()), y * (0.7 + 0.6 * r()), 0], 3 * i);
  });
  const px = project(m.R, m.t, local);
  const g = rng(seed + 11);
  for (let i = 0; i < 8; ++i) px[i] += noise * (2 * g() - 1);
  const X = new Float64Array(12);
  for (let i = 0; i < 4; ++i) X.set(apply(M, c, local.subarray(3 * i, 3 * i + 3)), 3 * i);
  const Mt = [M[0], M[3], M[6], M[1], M[4], M[7], M[2], M[5], M[8]];
  const R = mul(m.R, Mt);
  const Rc = apply(R, [0, 0, 0], c);
  return { px, X, R, t: m.t.map((v, i) => v - Rc[i]) };
}

describe('solvePlanarP4P', () => {
  it('any plane of the world, any order of the points: the truth to 1e-9', () => {
    for (let k = 0; k < 100; ++k) {
      const s = planarScene(6000 + k);
      const poses = lt.solvePlanarP4P(s.px, s.X, CAM);
      expect(poseError(poses[0], s.R, s.t)).toBeLessThan(1e-9);
      expect(poses[0].rmsError).toBeLessThan(1e-7);
      poses.forEach(expectWellFormed);
      const order = [2, 0, 3, 1];
      const px = new Float64Array(order.flatMap((i) => [s.px[2 * i], s.px[2 * i + 1]]));
      const X = new Float64Array(order.flatMap((i) => Array.from(s.X.subarray(3 * i, 3 * i + 3))));
      expect(poseError(lt.solvePlanarP4P(px, X, CAM)[0], s.R, s.t)).toBeLessThan(1e-9);
    }
  });
});

describe('solveP4P on the same corners', () => {
  // solveP4P refines P3P's best pose and both planar poses and keeps the lowest error (ties to
  // the P3P pose): for a square it returns solveSquareMarker's best pose, the same minimum. On
  // exact corners to 1e-9 (measured: <= 3.4e-14 over 2,000 markers); on noisy corners, where the
  // P3P pose's own refinement is kept about half the time, to the LM's convergence (measured:
  // up to 8e-8 over 2,000 markers with 0.5-1 px noise, identical bits in the other half).
  it("exact corners: solveSquareMarker's best pose within 1e-9", () => {
    for (let k = 0; k < 400; ++k) {
      const m = marker(7000 + k);
      const p4p = lt.solveP4P(m.px, squareCorners(m.size), CAM);
      const poses = lt.solveSquareMarker(m.px, m.size, CAM);
      expect(poseDistance(p4p, poses[0])).toBeLessThan(1e-9);
      expect(poseError(p4p, m.R, m.t)).toBeLessThan(1e-9);
    }
  });

  it("noisy corners: the nearest of solveSquareMarker's poses is the best one, within 1e-6, and fits no worse", () => {
    let same = 0;
    for (let k = 0; k < 400; ++k) {
      const m = marker(7500 + k, 0.5 + (k % 2) / 2);
      const X = squareCorners(m.size);
      const p4p = lt.solveP4P(m.px, X, CAM);
      const poses = lt.solveSquareMarker(m.px, m.size, CAM);
      const d = poses.map((p) => poseDistance(p4p, p));
      expect(d[0]).toBeLessThan(1e-6);
      if (poses.length === 2) expect(d[1]).toBeGreaterThan(d[0]);
      expect(rms(p4p, m.px, X)).toBeLessThanOrEqual(poses[0].rmsError * (1 + 1e-12) + 1e-12);
      same += d[0] === 0 ? 1 : 0;
    }
    expect(same).toBeGreaterThan(100); // the planar pose itself, bit for bit, where it wins
  });
});

describe('bad input', () => {
  const m = marker(8000, 0.3);
  const px = Array.from(m.px);
  const with_ = (i: number, v: number) => px.map((x, j) => (j === i ? v : x));
  const nested = [
    [px[0], px[1]],
    [px[2], px[3]],
    [px[4], px[5]],
    [px[6], px[7]],
  ];
  type Args = [unknown, unknown, unknown];
  const cases: [string, Args, string][] = [
    ['NaN corner', [with_(3, NaN), m.size, CAM], 'NON_FINITE'],
    ['Infinity corner', [with_(0, Infinity), m.size, CAM], 'NON_FINITE'],
    ['-Infinity corner (nested)', [[nested[0], [px[2], -Infinity], nested[2], nested[3]], m.size, CAM], 'NON_FINITE'],
    ['size 0', [px, 0, CAM], 'INVALID_ARGUMENT'],
    ['negative size', [px, -0.1, CAM], 'INVALID_ARGUMENT'],
    ['size Infinity', [px, Infinity, CAM], 'NON_FINITE'],
    ['size NaN', [px, NaN, CAM], 'NON_FINITE'],
    ['size a string', [px, '0.1', CAM], 'INVALID_ARGUMENT'],
    ['size missing', [px, undefined, CAM], 'INVALID_ARGUMENT'],
    ['7 values', [px.slice(0, 7), m.size, CAM], 'WRONG_LENGTH'],
    ['9 values', [[...px, 1], m.size, CAM], 'WRONG_LENGTH'],
    ['7 values (Float64Array)', [m.px.subarray(0, 7), m.size, CAM], 'WRONG_LENGTH'],
    ['3 corners', [nested.slice(0, 3), m.size, CAM], 'WRONG_LENGTH'],
    ['a corner of 3 values', [[nested[0], [...nested[1], 1], nested[2], nested[3]], m.size, CAM], 'WRONG_LENGTH'],
    ['a corner not an array', [[nested[0], 5, nested[2], nested[3]], m.size, CAM], 'INVALID_ARGUMENT'],
    ['null corners', [null, m.size, CAM], 'INVALID_ARGUMENT'],
    ['corners a string', ['12345678', m.size, CAM], 'INVALID_ARGUMENT'],
    ['a string among the corners', [px.map((v, i) => (i === 2 ? String(v) : v)), m.size, CAM], 'INVALID_ARGUMENT'],
    ['3 collinear corners', [[100, 100, 200, 150, 300, 200, 120, 400], m.size, CAM], 'DEGENERATE'],
    ['4 identical corners', [[500, 300, 500, 300, 500, 300, 500, 300], m.size, CAM], 'DEGENERATE'],
    ['bad camera: fx 0', [px, m.size, { ...CAM, fx: 0 }], 'INVALID_CAMERA'],
    ['bad camera: fy -1', [px, m.size, { ...CAM, fy: -1 }], 'INVALID_CAMERA'],
    ['bad camera: k1 NaN', [px, m.size, { ...CAM, k1: NaN }], 'INVALID_CAMERA'],
    ['bad camera: no cy', [px, m.size, { fx: 1000, fy: 1000, cx: 640 }], 'INVALID_CAMERA'],
    ['bad camera: null', [px, m.size, null], 'INVALID_CAMERA'],
    [
      "pixels beyond the distortion's fold",
      [[5000, 5000, 6000, 5000, 6000, 6000, 5000, 6000], 1, { ...CAM, k1: -0.5 }],
      'NO_MODEL',
    ],
  ];
  for (const [name, args, code] of cases) {
    it(`solveSquareMarker: ${name} -> ${code}, then a healthy call`, () => {
      expectErrorCode(() => (lt.solveSquareMarker as (...a: unknown[]) => unknown)(...args), code);
      expectHealthy();
    });
  }

  it('solvePlanarP4P: each bad input its code, then a healthy call', () => {
    const s = planarScene(8100, 0.3);
    const X = Array.from(s.X);
    const ok = planarScene(8101);
    const table: [Args, string][] = [
      [[s.px.subarray(0, 6), s.X.subarray(0, 9), CAM], 'TOO_FEW_POINTS'],
      [[new Float64Array(10), new Float64Array(15), CAM], 'WRONG_LENGTH'],
      [[s.px, s.X.subarray(0, 9), CAM], 'WRONG_LENGTH'],
      [[s.px, new Float64Array(X.map((v, i) => (i === 4 ? NaN : v))), CAM], 'NON_FINITE'],
      [[s.px, new Float64Array(X.map((v, i) => (i === 11 ? v + 0.5 : v))), CAM], 'INVALID_ARGUMENT'], // not coplanar
      [[s.px, new Float64Array([0, 0, 1, 1, 0, 1, 2, 0, 1, 3, 0, 1]), CAM], 'DEGENERATE'], // collinear
      [[s.px, new Float64Array(12).fill(0.5), CAM], 'DEGENERATE'],
      [[s.px, s.X, { ...CAM, fx: 0 }], 'INVALID_CAMERA'],
      [['abc', s.X, CAM], 'INVALID_ARGUMENT'],
    ];
    for (const [args, code] of table) {
      expectErrorCode(() => (lt.solvePlanarP4P as (...a: unknown[]) => unknown)(...args), code);
      expectHealthy();
      expect(poseError(lt.solvePlanarP4P(ok.px, ok.X, CAM)[0], ok.R, ok.t)).toBeLessThan(1e-9);
    }
  });

  it('random and extreme input: a LambdaTwistError or 1-2 finite poses, never a NaN pose', () => {
    const r = rng(9000);
    const scales = [1e-300, 1e-20, 1e-3, 1, 1e3, 1e20, 1e300];
    const seen = new Set<string>();
    for (let k = 0; k < 3000; ++k) {
      const sc = () => scales[Math.floor(r() * scales.length)];
      const c = Array.from({ length: 8 }, () => (2 * r() - 1) * sc());
      const cam: Camera = {
        fx: r() * sc(),
        fy: r() * sc(),
        cx: 1000 * (2 * r() - 1),
        cy: 1000 * (2 * r() - 1),
        k1: k % 3 === 0 ? 2 * r() - 1 : 0,
      };
      let poses: MarkerPose[] = [];
      const o = outcome(() => {
        poses = lt.solveSquareMarker(c, r() * sc(), cam);
      });
      seen.add(o);
      if (o === 'ok') {
        expect(poses.length === 1 || poses.length === 2).toBe(true);
        for (const p of poses)
          for (const v of [...p.R, ...p.t, ...p.q, ...p.center, p.rmsError]) expect(Number.isFinite(v)).toBe(true);
      }
    }
    expect(seen.has('ok')).toBe(true);
    expect(seen.size).toBeGreaterThan(2);
    expectHealthy();
  });

  it('does not grow the module memory across repeated calls, and throws NOT_INITIALIZED after dispose', async () => {
    lt.solveSquareMarker(healthy.px, healthy.size, CAM);
    const bytes = lt.memoryBytes;
    for (let k = 0; k < 2000; ++k) {
      const m = marker(10000 + (k % 50), 0.5);
      lt.solveSquareMarker(m.px, m.size, CAM);
      if (k % 10 === 0) outcome(() => lt.solveSquareMarker(with_(0, NaN), 1, CAM));
    }
    expect(lt.memoryBytes).toBe(bytes);
    const other = await init();
    expect(other.solveSquareMarker(healthy.px, healthy.size, CAM)).toEqual(healthyExpected);
    other.dispose();
    expectErrorCode(() => other.solveSquareMarker(healthy.px, healthy.size, CAM), 'NOT_INITIALIZED');
    expectErrorCode(() => other.solvePlanarP4P(healthy.px, squareCorners(healthy.size), CAM), 'NOT_INITIALIZED');
  });
});

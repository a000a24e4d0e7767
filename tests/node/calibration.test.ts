// calibrateCamera and markerViews from TypeScript: the wasm module's calibration gives
// lambdatwist-native calib-run's result bit for bit (the same C ABI natively) in the SIMD and
// baseline builds, recovers a camera exactly from noise-free views, gives the focal from one
// tilted marker view, throws a typed error for each kind of bad input, and on random and
// malformed arguments (fast-check; FC_SEED=<n> explores others) gives a well-formed result or a
// LambdaTwistError with a documented code, after which a clean call gives the same bits.
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import fc from 'fast-check';
import { describe, expect, it } from 'vitest';
import { type CalibrationView, type FullCamera, type LambdaTwist, markerViews } from '../../dist/index.js';
import { CALIBRATION_OPTIONS, CALIBRATION_RESULT, CALIBRATION_VIEW } from '../../dist/abi.js';
import { distortNormalized } from './brown-conrady.js';
import {
  axisAngle,
  checkedOutcome,
  expectErrorCode,
  INPUT_ERROR_CODES,
  readFloat64,
  rng,
  runNative,
  simdAndBaseline,
  tempDir,
} from './helpers.js';

const W = 1280,
  H = 720;
const TRUTH: FullCamera = { fx: 900, fy: 900, cx: 652, cy: 349, k1: -0.12, k2: 0.05, p1: 0, p2: 0, k3: 0 };

// Views of a 10 cm marker (or a 7 x 5 grid) tilted 20-50 degrees, 0.3-0.7 m away, projected with
// camera c, with uniform noise of +-noise px.
function views(c: FullCamera, count: number, seed: number, grid: boolean, noise = 0): CalibrationView[] {
  const r = rng(seed);
  const target: number[] = [];
  if (grid) for (let i = 0; i < 5; ++i) for (let j = 0; j < 7; ++j) target.push((j - 3) * 0.02, (i - 2) * 0.02, 0);
  else target.push(-0.05, 0.05, 0, 0.05, 0.05, 0, 0.05, -0.05, 0, -0.05, -0.05, 0);
  const out: CalibrationView[] = [];
  while (out.length < count) {
    const a = 2 * Math.PI * r();
    const R = axisAngle([Math.cos(a), Math.sin(a), 0], ((20 + 30 * r()) * Math.PI) / 180);
    const z = 0.3 + 0.4 * r();
    const t = [(r() - 0.5) * 0.4 * z, (r() - 0.5) * 0.25 * z, z];
    const pixels: number[] = [];
    for (let i = 0; i < target.length / 3; ++i) {
      const [X, Y, Z] = target.slice(3 * i, 3 * i + 3);
      const p = [0, 1, 2].map((k) => R[3 * k] * X + R[3 * k + 1] * Y + R[3 * k + 2] * Z + t[k]);
      const [xd, yd] = distortNormalized(c, p[0] / p[2], p[1] / p[2]);
      pixels.push(c.fx * xd + c.cx + noise * (2 * r() - 1), c.fy * yd + c.cy + noise * (2 * r() - 1));
    }
    if (pixels.every((v, i) => v >= 0 && v < (i % 2 ? H : W))) out.push({ pixels, points: target.slice() });
  }
  return out;
}

describe('calibrateCamera', () => {
  let lt: LambdaTwist, baseline: LambdaTwist;
  simdAndBaseline((simd, base) => {
    lt = simd;
    baseline = base;
  });

  it('gives lambdatwist-native calib-run bit for bit (SIMD and baseline modules)', () => {
    const dir = tempDir();
    const problem = views(TRUTH, 8, 3, false, 0.5);
    const counts = problem.map((v) => v.points.length / 3);
    const options = new Array(CALIBRATION_OPTIONS.doubles).fill(0);
    const O = CALIBRATION_OPTIONS;
    options[O.fix_aspect_ratio] = 1;
    options[O.distortion] = 2;
    options[O.reduce_model] = 1;
    options[O.principal_point_prior] = 0.02;
    options[O.outlier_ratio] = 16;
    options[O.max_iterations] = 100;
    const input = [W, H, problem.length, ...counts, ...options];
    for (const v of problem) input.push(...Array.from(v.pixels));
    for (const v of problem) input.push(...Array.from(v.points));
    const file = path.join(dir, 'calib.in'),
      out = path.join(dir, 'calib.out');
    writeFileSync(file, new Uint8Array(new Float64Array(input).buffer));
    runNative(['calib-run', '--input', file, '--output', out]);
    const native = readFloat64(out);
    expect(native[0]).toBe(0);
    const R = CALIBRATION_RESULT;
    for (const solver of [lt, baseline]) {
      const r = solver.calibrateCamera(problem, { width: W, height: H }, { principalPointPrior: 0.02 });
      const keys = ['fx', 'fy', 'cx', 'cy', 'k1', 'k2', 'p1', 'p2', 'k3'] as const;
      keys.forEach((k, i) => {
        expect(Object.is(r.camera[k], native[1 + R.camera + i]), `camera.${k}`).toBe(true);
        expect(Object.is(r.stddev[k], native[1 + R.stddev + i]), `stddev.${k}`).toBe(true);
      });
      expect([r.rms, r.sigma, r.degreesOfFreedom, r.iterations, r.viewsUsed]).toEqual([
        native[1 + R.rms],
        native[1 + R.sigma],
        native[1 + R.degrees_of_freedom],
        native[1 + R.iterations],
        native[1 + R.views_used],
      ]);
      r.views.forEach((v, k) => {
        const at = 1 + R.doubles + k * CALIBRATION_VIEW.doubles;
        expect([...v.pose.R, ...v.pose.t, ...v.pose.q, ...v.pose.center]).toEqual(
          Array.from(native.subarray(at, at + 19)),
        );
        expect(v.rms).toBe(native[at + CALIBRATION_VIEW.rms]);
        expect(v.used).toBe(native[at + CALIBRATION_VIEW.used] === 1);
      });
    }
  });

  it('gives calib-run bit for bit on the scenario problems of every case', () => {
    const dir = tempDir();
    for (let k = 0; k < 4; ++k) {
      const file = path.join(dir, `case${k}.bin`),
        out = path.join(dir, `case${k}.out`);
      runNative(['calib-generate', '--case', String(k), '--trials', '1', '--seed', '5', '--output', file]);
      runNative(['calib-run', '--input', file, '--output', out]);
      const v = readFloat64(file),
        native = readFloat64(out);
      const count = v[2];
      const counts = Array.from(v.subarray(3, 3 + count));
      const total = counts.reduce((a, c) => a + c, 0);
      let p = 3 + count + CALIBRATION_OPTIONS.doubles,
        q = p + 2 * total;
      const problem = counts.map((n) => {
        const view = { pixels: v.slice(p, p + 2 * n), points: v.slice(q, q + 3 * n) };
        p += 2 * n;
        q += 3 * n;
        return view;
      });
      const r = lt.calibrateCamera(problem, { width: v[0], height: v[1] });
      expect(native[0]).toBe(0);
      expect(r.camera.fx).toBe(native[1 + CALIBRATION_RESULT.camera]);
      expect(r.camera.k2).toBe(native[1 + CALIBRATION_RESULT.camera + 5]);
      expect(r.stddev.fx).toBe(native[1 + CALIBRATION_RESULT.stddev]);
      expect(r.views.at(-1)?.pose.t[2]).toBe(
        native[1 + CALIBRATION_RESULT.doubles + (count - 1) * CALIBRATION_VIEW.doubles + 11],
      );
      // The truth follows the problem: the estimate is near it.
      expect(Math.abs(r.camera.fx - v[q]) / v[q]).toBeLessThan(0.1);
    }
  });

  it('recovers the camera exactly from noise-free views', () => {
    for (const grid of [false, true]) {
      const r = lt.calibrateCamera(views(TRUTH, 10, 7, grid), { width: W, height: H }, { principalPointPrior: 0 });
      expect(r.distortion).toBe('k1k2');
      expect(r.principalPointEstimated).toBe(true);
      expect(Math.abs(r.camera.fx - TRUTH.fx)).toBeLessThan(1e-6);
      expect(Math.abs(r.camera.cx - TRUTH.cx)).toBeLessThan(1e-6);
      expect(Math.abs(r.camera.k1 - TRUTH.k1)).toBeLessThan(1e-8);
      expect(r.rms).toBeLessThan(1e-8);
      expect(r.views).toHaveLength(10);
    }
  });

  it('gives the focal from one tilted marker view, with its deviation', () => {
    const pinhole: FullCamera = { ...TRUTH, cx: W / 2, cy: H / 2, k1: 0, k2: 0 };
    const corners = views(pinhole, 1, 11, false).map((v) => Array.from(v.pixels));
    const r = lt.calibrateCamera(markerViews(corners, 0.1), { width: W, height: H });
    expect(r.distortion).toBe('none');
    expect(r.principalPointEstimated).toBe(false);
    expect(Math.abs(r.camera.fx - 900)).toBeLessThan(1e-6);
    const noisy = lt.calibrateCamera(
      markerViews(
        views(pinhole, 1, 11, false, 0.5).map((v) => Array.from(v.pixels)),
        0.1,
      ),
      { width: W, height: H },
    );
    expect(noisy.stddev.fx).toBeGreaterThan(0);
    expect(Number.isFinite(noisy.stddev.fx)).toBe(true);
    expect(noisy.stddev.cx).toBe(0);
  });

  it('random and malformed views: a well-formed result or a documented error, then the same clean result', () => {
    const CODES = new Set<string>(INPUT_ERROR_CODES);
    const image = { width: W, height: H };
    const clean = views(TRUTH, 4, 9, false, 0.3);
    const reference = lt.calibrateCamera(clean, image);
    const value = fc.oneof(
      fc.double({ min: -2000, max: 2000, noNaN: true }),
      fc.constantFrom(Number.NaN, Infinity, -Infinity, 0, 1e300, -1e-300),
    );
    // n points: pixels mostly in the image, target points mostly on z = 0, lengths mostly right.
    const pixel = fc.oneof(
      { weight: 6, arbitrary: fc.double({ min: 0, max: 1280, noNaN: true }) },
      { weight: 1, arbitrary: value },
    );
    const coordinate = fc.oneof(
      { weight: 6, arbitrary: fc.double({ min: -0.2, max: 0.2, noNaN: true }) },
      { weight: 1, arbitrary: value },
    );
    const view = fc.integer({ min: 0, max: 9 }).chain((n) =>
      fc.record({
        pixels: fc.oneof(
          { weight: 8, arbitrary: fc.array(pixel, { minLength: 2 * n, maxLength: 2 * n }) },
          { weight: 1, arbitrary: fc.array(pixel, { maxLength: 20 }) },
        ),
        points: fc.oneof(
          {
            weight: 8,
            arbitrary: fc
              .array(
                fc.tuple(
                  coordinate,
                  coordinate,
                  fc.oneof({ weight: 9, arbitrary: fc.constant(0) }, { weight: 1, arbitrary: value }),
                ),
                {
                  minLength: n,
                  maxLength: n,
                },
              )
              .map((ps) => ps.flat()),
          },
          { weight: 1, arbitrary: fc.array(value, { maxLength: 30 }) },
        ),
      }),
    );
    const options = fc.record(
      {
        distortion: fc.constantFrom('none', 'k1', 'k1k2', 'k1k2p1p2', 'full', 'bad'),
        fixAspectRatio: fc.boolean(),
        fixPrincipalPoint: fc.boolean(),
        outlierRatio: value,
        principalPointPrior: value,
        maxIterations: fc.integer({ min: -1, max: 30 }),
      },
      { requiredKeys: [] },
    );
    fc.assert(
      fc.property(
        fc.array(view, { maxLength: 5 }),
        fc.oneof({ weight: 3, arbitrary: fc.constant(undefined) }, { weight: 1, arbitrary: options }),
        fc.boolean(),
        (vs, o, mixClean) => {
          const input: CalibrationView[] = mixClean ? [...clean, ...vs] : vs;
          checkedOutcome(
            () => lt.calibrateCamera(input, image, o as never),
            (r) => {
              expect(r.views).toHaveLength(input.length);
              expect(Number.isFinite(r.camera.fx) && r.camera.fx > 0).toBe(true);
              expect(Object.values(r.stddev).every((v) => v >= 0)).toBe(true);
              for (const v of r.views) expect(v.pose.R.every(Number.isFinite)).toBe(true);
            },
            CODES,
          );
          const again = lt.calibrateCamera(clean, image);
          expect(again.camera).toEqual(reference.camera);
        },
      ),
      { seed: Number(process.env.FC_SEED ?? 20261224), numRuns: 150 },
    );
  });

  it('markerViews makes solveSquareMarker-ordered views', () => {
    const [v] = markerViews(
      [
        [
          [1, 2],
          [3, 4],
          [5, 6],
          [7, 8],
        ],
      ],
      0.2,
    );
    expect(Array.from(v.pixels)).toEqual([1, 2, 3, 4, 5, 6, 7, 8]);
    expect(Array.from(v.points)).toEqual([-0.1, 0.1, 0, 0.1, 0.1, 0, 0.1, -0.1, 0, -0.1, -0.1, 0]);
    expectErrorCode(() => markerViews([[1, 2, 3]], 0.1), 'WRONG_LENGTH');
    expectErrorCode(() => markerViews([new Float64Array(8)], 0), 'INVALID_ARGUMENT');
    expectErrorCode(() => markerViews('x' as never, 0.1), 'INVALID_ARGUMENT');
  });

  it('throws a typed error for each kind of bad input', () => {
    const good = views(TRUTH, 3, 5, false, 0.3);
    const image = { width: W, height: H };
    const edit = (k: number, change: (v: { pixels: number[]; points: number[] }) => void) => {
      const copy = good.map((v) => ({ pixels: Array.from(v.pixels), points: Array.from(v.points) }));
      change(copy[k]);
      return copy;
    };
    expect(lt.calibrateCamera(good, image).viewsUsed).toBe(3);
    expectErrorCode(() => lt.calibrateCamera([], image), 'TOO_FEW_POINTS');
    expectErrorCode(
      () => lt.calibrateCamera([{ pixels: [1, 2, 3, 4, 5, 6], points: new Array(9).fill(0) }], image),
      'TOO_FEW_POINTS',
    );
    expectErrorCode(
      () =>
        lt.calibrateCamera(
          edit(1, (v) => v.pixels.pop()),
          image,
        ),
      'WRONG_LENGTH',
    );
    expectErrorCode(
      () =>
        lt.calibrateCamera(
          edit(1, (v) => (v.pixels[3] = Number.NaN)),
          image,
        ),
      'NON_FINITE',
    );
    expectErrorCode(
      () =>
        lt.calibrateCamera(
          edit(2, (v) => (v.points[0] = Infinity)),
          image,
        ),
      'NON_FINITE',
    );
    expectErrorCode(
      () =>
        lt.calibrateCamera(
          edit(0, (v) => (v.points[2] = 0.01)),
          image,
        ),
      'INVALID_ARGUMENT',
    );
    const line = [0, 0, 0, 0.1, 0, 0, 0.2, 0, 0, 0.3, 0, 0];
    expectErrorCode(
      () =>
        lt.calibrateCamera(
          edit(0, (v) => v.points.splice(0, 12, ...line)),
          image,
        ),
      'DEGENERATE',
    );
    expectErrorCode(() => lt.calibrateCamera(good, { width: 0, height: H }), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(good, { width: W, height: Number.NaN }), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(good, null as never), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(null as never, image), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera([null as never], image), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(good, image, { distortion: 'k4' as never }), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(good, image, { maxIterations: 0 }), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(good, image, { fixAspectRatio: 1 as never }), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera(good, image, { principalPointPrior: -1 }), 'INVALID_ARGUMENT');
    expectErrorCode(() => lt.calibrateCamera([good[0]], image, { reduceModel: false }), 'TOO_FEW_POINTS');
    // Frontal views: no perspective to measure the focal by.
    const frontal: CalibrationView[] = [0, 1, 2].map((k) => {
      const z = 0.4 + 0.1 * k;
      const pts = [-0.05, 0.05, 0, 0.05, 0.05, 0, 0.05, -0.05, 0, -0.05, -0.05, 0];
      const pixels: number[] = [];
      for (let i = 0; i < 4; ++i) pixels.push((900 * pts[3 * i]) / z + 640, (900 * pts[3 * i + 1]) / z + 360);
      return { pixels, points: pts };
    });
    expectErrorCode(() => lt.calibrateCamera(frontal, image, { distortion: 'none' }), 'DEGENERATE');
    // A valid call still works after the errors.
    expect(lt.calibrateCamera(good, image).viewsUsed).toBe(3);
  });
});

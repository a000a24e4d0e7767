// Property tests (fast-check) of the robust estimator's calls: random and malformed arguments
// to estimateAbsolutePose, estimateAbsolutePoseBearings, refinePose and solveP4P either give a
// well-formed result or a LambdaTwistError with one of the documented codes (never another
// exception, a NaN pose or an inconsistent inlier mask), and after every call the module still
// answers a clean scene exactly. FC_SEED=<n> explores other inputs.
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { init, type LambdaTwist, type Pose } from '../../dist/index.js';
import { checkedOutcome, INPUT_ERROR_CODES } from './helpers.js';

fc.configureGlobal({ seed: Number(process.env.FC_SEED ?? 20261214), numRuns: Number(process.env.FC_RUNS ?? 200) });

const CODES = new Set<string>([...INPUT_ERROR_CODES, 'INVALID_CAMERA']);
const camera = { fx: 500, fy: 500, cx: 320, cy: 240 };

// A clean scene: camera 5 units from the origin looking at it, n points in [-1, 1]^3, exact pixels.
function scene(n: number, seed: number) {
  let s = seed >>> 0 || 1;
  const rnd = () => {
    s = (s * 1664525 + 1013904223) >>> 0;
    return (s / 2 ** 32) * 2 - 1;
  };
  const a = rnd() * 0.3,
    b = rnd() * 0.3;
  const R = [
    Math.cos(a),
    0,
    Math.sin(a),
    Math.sin(a) * Math.sin(b),
    Math.cos(b),
    -Math.cos(a) * Math.sin(b),
    -Math.sin(a) * Math.cos(b),
    Math.sin(b),
    Math.cos(a) * Math.cos(b),
  ];
  const t = [rnd() * 0.2, rnd() * 0.2, 5];
  const points = new Float64Array(3 * n),
    pixels = new Float64Array(2 * n);
  for (let i = 0; i < n; ++i) {
    const x = [rnd(), rnd(), rnd()];
    points.set(x, 3 * i);
    const c = [0, 1, 2].map((r) => R[3 * r] * x[0] + R[3 * r + 1] * x[1] + R[3 * r + 2] * x[2] + t[r]);
    pixels[2 * i] = (camera.fx * c[0]) / c[2] + camera.cx;
    pixels[2 * i + 1] = (camera.fy * c[1]) / c[2] + camera.cy;
  }
  return { R, t, points, pixels };
}

let lt: LambdaTwist;
const clean = scene(30, 7);
beforeAll(async () => {
  lt = await init();
});

function expectHealthy() {
  const r = lt.estimateAbsolutePose(clean.pixels, clean.points, camera, { seed: 1 });
  expect(r.numInliers).toBe(30);
  for (let k = 0; k < 9; ++k) expect(Math.abs(r.pose.R[k] - clean.R[k])).toBeLessThan(1e-9);
  for (let k = 0; k < 3; ++k) expect(Math.abs(r.pose.t[k] - clean.t[k])).toBeLessThan(1e-9);
}

function expectPose(p: Pose) {
  for (const v of [p.R, p.t, p.q, p.center]) for (const x of v) expect(Number.isFinite(x)).toBe(true);
  for (let i = 0; i < 3; ++i)
    for (let j = 0; j < 3; ++j) {
      const d = p.R[3 * i] * p.R[3 * j] + p.R[3 * i + 1] * p.R[3 * j + 1] + p.R[3 * i + 2] * p.R[3 * j + 2];
      expect(Math.abs(d - (i === j ? 1 : 0))).toBeLessThan(1e-9);
    }
}

// Runs fn: a result (checked by check) or a LambdaTwistError with a documented code.
const run = <T>(fn: () => T, check: (r: T) => void): string => checkedOutcome(fn, check, CODES);

function expectResult(r: ReturnType<LambdaTwist['estimateAbsolutePose']>, n: number) {
  expectPose(r.pose);
  expect(r.inliers).toBeInstanceOf(Uint8Array);
  expect(r.inliers.length).toBe(n);
  expect(r.inliers.reduce((s, v) => s + v, 0)).toBe(r.numInliers);
  expect(Number.isFinite(r.score)).toBe(true);
}

const special = fc.constantFrom(NaN, Infinity, -Infinity, 0, -0, 1e-300, 1e300, 5e-324, -1e300);
// An array of doubles: a clean value, or with special values, or of a wrong length or type.
function values(clean: Float64Array): fc.Arbitrary<unknown> {
  return fc.oneof(
    { weight: 5, arbitrary: fc.constant(null).map(() => clean.slice()) },
    fc.tuple(fc.integer({ min: 0, max: Math.max(clean.length - 1, 0) }), special).map(([i, v]) => {
      const a = clean.slice();
      if (a.length) a[i] = v;
      return a;
    }),
    fc
      .integer({ min: 0, max: clean.length + 7 })
      .map((n) => new Float64Array(n).map((_, i) => (clean.length ? clean[i % clean.length] : i))),
    fc.array(fc.double(), { maxLength: 40 }).map((a) => Float64Array.from(a)),
    fc.constantFrom(undefined, null, 3, 'x', {}, [1, 2, 3], new Float32Array(8), Symbol('s')),
  );
}
const cameras = fc.oneof(
  { weight: 5, arbitrary: fc.constant(camera) },
  fc.record({ fx: fc.oneof(fc.double(), special), fy: fc.double(), cx: fc.double(), cy: fc.double() }),
  fc.record({
    fx: fc.constant(500),
    fy: fc.constant(500),
    cx: fc.constant(320),
    cy: fc.constant(240),
    k1: fc.oneof(fc.double({ min: -1, max: 1 }), special),
  }),
  fc.constantFrom(undefined, null, {}, { fx: 1 }, { fx: '500', fy: 500, cx: 0, cy: 0 }, 7),
);
const options = fc.oneof(
  { weight: 4, arbitrary: fc.constant(undefined) },
  fc.record(
    {
      threshold: fc.oneof(fc.double({ min: 0.5, max: 20 }), special, fc.constant('4')),
      confidence: fc.oneof(fc.double({ min: 0, max: 1 }), special),
      minIterations: fc.oneof(fc.integer({ min: -5, max: 50 }), fc.constant(1.5)),
      maxIterations: fc.oneof(fc.integer({ min: -5, max: 500 }), fc.constant(Infinity)),
      seed: fc.oneof(fc.integer({ min: 0, max: 1e6 }), fc.constant(-1)),
      loss: fc.constantFrom('truncated', 'huber', 'cauchy', 'l1', 3),
      refine: fc.oneof(fc.boolean(), fc.constant('yes')),
    },
    { requiredKeys: [] },
  ),
  fc.constantFrom(null, 5, 'opts'),
);

describe('robust estimator with random and malformed arguments', () => {
  it('estimateAbsolutePose: a well-formed result or a documented LambdaTwistError; the module stays healthy', () => {
    const args = fc.tuple(fc.integer({ min: 0, max: 40 }), fc.integer()).chain(([n, seed]) => {
      const sc = scene(Math.max(n, 1), seed);
      return fc.tuple(values(sc.pixels.subarray(0, 2 * n)), values(sc.points.subarray(0, 3 * n)), cameras, options);
    });
    const seen = new Map<string, number>();
    fc.assert(
      fc.property(args, ([px, pts, cam, opt]) => {
        const got = run(
          () => lt.estimateAbsolutePose(px as never, pts as never, cam as never, opt as never),
          (r) => expectResult(r, (pts as Float64Array).length / 3),
        );
        seen.set(got, (seen.get(got) ?? 0) + 1);
        expectHealthy();
      }),
    );
    // The generator reaches results and several kinds of error (so the property tests something).
    expect(seen.get('ok') ?? 0).toBeGreaterThan(5);
    expect([...seen.keys()].filter((k) => k !== 'ok').length).toBeGreaterThanOrEqual(4);
  });

  it('estimateAbsolutePoseBearings, refinePose and solveP4P likewise', () => {
    const results = [0, 0, 0]; // per call (which): how many returned a result
    fc.assert(
      fc.property(
        fc.integer({ min: 0, max: 12 }),
        fc.integer(),
        fc.integer({ min: 0, max: 2 }),
        options,
        cameras,
        (n, seed, which, opt, cam) => {
          const sc = scene(Math.max(n, 4), seed);
          const bearings = new Float64Array(3 * n);
          for (let i = 0; i < n; ++i)
            bearings.set([(sc.pixels[2 * i] - 320) / 500, (sc.pixels[2 * i + 1] - 240) / 500, 1], 3 * i);
          let got: string;
          if (which === 0) {
            got = run(
              () => lt.estimateAbsolutePoseBearings(bearings, sc.points.subarray(0, 3 * n), opt as never),
              (r) => expectResult(r, n),
            );
          } else if (which === 1) {
            const initial = lt.estimateAbsolutePose(clean.pixels, clean.points, camera).pose;
            got = run(
              () =>
                lt.refinePose(
                  sc.pixels.subarray(0, 2 * n),
                  sc.points.subarray(0, 3 * n),
                  cam as never,
                  initial,
                  opt as never,
                ),
              (r) => expectResult(r, n),
            );
          } else {
            got = run(
              () =>
                lt.solveP4P(
                  sc.pixels.subarray(0, 2 * Math.min(n, 4)),
                  sc.points.subarray(0, 3 * Math.min(n, 4)),
                  cam as never,
                ),
              (p) => expectPose(p),
            );
          }
          if (got === 'ok') results[which] += 1;
          expectHealthy();
        },
      ),
    );
    // Each call returns results too (24, 28 and 27 of the 200 runs at the default seed; at least 12 over FC_SEED 1..20).
    for (const [i, name] of ['estimateAbsolutePoseBearings', 'refinePose', 'solveP4P'].entries()) {
      expect(results[i], name).toBeGreaterThan(5);
    }
  });

  it('on clean scenes of 4 to 60 points the truth comes back (1e-9), whatever the seed and loss', () => {
    fc.assert(
      fc.property(
        fc.integer({ min: 4, max: 60 }),
        fc.integer(),
        fc.integer({ min: 0, max: 1000 }),
        fc.constantFrom('truncated', 'huber', 'cauchy'),
        (n, seed, rseed, loss) => {
          const sc = scene(n, seed);
          const r = lt.estimateAbsolutePose(sc.pixels, sc.points, camera, { seed: rseed, loss: loss as never });
          expect(r.numInliers).toBe(n);
          for (let k = 0; k < 9; ++k) expect(Math.abs(r.pose.R[k] - sc.R[k])).toBeLessThan(1e-9);
        },
      ),
      { numRuns: 100 },
    );
  });
});

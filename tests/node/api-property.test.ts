// Property tests (fast-check) of every public call with random and malformed arguments: each
// call either returns a well-formed result or throws a LambdaTwistError with the code the
// API reference (docs/api.md) gives for that kind of bad argument (never a TypeError,
// RangeError or a NaN pose), and after every call, failed or not, a valid solve still returns
// the right answer.
// FC_SEED=<n> explores other inputs (the default seed keeps CI deterministic).
import fc from 'fast-check';
import { beforeAll, describe, expect, it } from 'vitest';
import { LambdaTwistError, POSE_DOUBLES, createBatchResult, init, type LambdaTwist } from '../../dist/index.js';
import { bytesToSamples, initEval, samplesToBytes, samplesToProblems, type Evaluation } from '../../dist/eval/index.js';
import { outcome, type Outcome } from './helpers.js';

fc.configureGlobal({ seed: Number(process.env.FC_SEED ?? 20261213), numRuns: Number(process.env.FC_RUNS ?? 300) });

let lt: LambdaTwist;
let ev: Evaluation;
let strict: LambdaTwist;
let samples: Float64Array; // 200 generic samples: exact, well-conditioned problems
beforeAll(async () => {
  lt = await init();
  ev = await initEval();
  strict = await init({ degenerate: 'throw' });
  samples = ev.generate('generic', 200, 77);
});

// A fixed problem with a known answer: the identity pose (camera at the origin, bearings = points).
const X = [
  [0, 0, 5],
  [1, 0, 6],
  [0, 1, 4],
];
function expectHealthy(solver: LambdaTwist = lt) {
  const poses = solver.solveP3P(X, X);
  expect(
    poses.some((p) => Math.abs(p.R[0] - 1) < 1e-12 && Math.abs(p.R[4] - 1) < 1e-12 && Math.abs(p.t[2]) < 1e-12),
  ).toBe(true);
  expect(solver.lastStatus).toBe('ok');
}

const bearingsOf = (s: number) => samples.slice(30 * s, 30 * s + 9);
const pointsOf = (s: number) => samples.slice(30 * s + 9, 30 * s + 18);

// Every pose well-formed: finite, R in SO(3), q unit with w >= 0, centre = -R^T t, depths > 0.
function expectWellFormed(
  R: ArrayLike<number>,
  t: ArrayLike<number>,
  q: ArrayLike<number>,
  c: ArrayLike<number>,
  y: ArrayLike<number>,
  x: ArrayLike<number>,
) {
  for (const v of [R, t, q, c]) for (let i = 0; i < v.length; ++i) expect(Number.isFinite(v[i])).toBe(true);
  for (let i = 0; i < 3; ++i) {
    for (let j = 0; j < 3; ++j) {
      const dot = R[3 * i] * R[3 * j] + R[3 * i + 1] * R[3 * j + 1] + R[3 * i + 2] * R[3 * j + 2];
      expect(Math.abs(dot - (i === j ? 1 : 0))).toBeLessThan(1e-9);
    }
    expect(Math.abs(c[i] + R[i] * t[0] + R[3 + i] * t[1] + R[6 + i] * t[2])).toBeLessThan(
      1e-9 * (1 + Math.hypot(t[0], t[1], t[2])),
    );
    const depth = [0, 1, 2].reduce(
      (s, r) =>
        s + (R[3 * r] * x[3 * i] + R[3 * r + 1] * x[3 * i + 1] + R[3 * r + 2] * x[3 * i + 2] + t[r]) * y[3 * i + r],
      0,
    );
    expect(depth).toBeGreaterThan(0);
  }
  expect(Math.abs(Math.hypot(q[0], q[1], q[2], q[3]) - 1)).toBeLessThan(1e-12);
  expect(q[0]).toBeGreaterThanOrEqual(0);
}

function truthError(s: number, R: ArrayLike<number>, t: ArrayLike<number>) {
  let e = 0;
  for (let k = 0; k < 9; ++k) e += Math.abs(samples[30 * s + 18 + k] - R[k]);
  for (let k = 0; k < 3; ++k) e += Math.abs(samples[30 * s + 27 + k] - t[k]);
  return e;
}

// --- three 3-vectors in every accepted form, and malformed ones, each with its expected outcome

interface Arg {
  value: unknown;
  expect: Outcome;
  exact?: number;
  flat?: Float64Array;
}

const sampleIndex = fc.integer({ min: 0, max: 199 });
const nonFinite = fc.constantFrom(NaN, Infinity, -Infinity);

function sharedCopy(v: Float64Array): Float64Array {
  const f = new Float64Array(new SharedArrayBuffer(v.byteLength + 16), 16, v.length); // offset view
  f.set(v);
  return f;
}
function detached(): Float64Array {
  const f = new Float64Array(9).fill(1);
  structuredClone(f.buffer, { transfer: [f.buffer] });
  return f;
}

// Forms of valid values v (9 numbers): nested, flat, typed, shared, offset views.
function forms(v: Float64Array): fc.Arbitrary<unknown> {
  return fc
    .constantFrom<() => unknown>(
      () => v.slice(),
      () => Array.from(v),
      () => [Array.from(v.subarray(0, 3)), Array.from(v.subarray(3, 6)), Array.from(v.subarray(6, 9))],
      () => [v.slice(0, 3), v.slice(3, 6), v.slice(6, 9)],
      () => sharedCopy(v),
      () => {
        const big = new Float64Array(20);
        big.set(v, 5);
        return big.subarray(5, 14);
      },
    )
    .map((make) => make());
}

const wrongType = fc.oneof(
  fc.constantFrom(
    undefined,
    null,
    0,
    1.5,
    'abcdefghi',
    true,
    Symbol('s'),
    9n,
    () => 0,
    {},
    Object.create(null),
    new Map(),
  ),
  fc.constant(new BigInt64Array(9)),
  fc.tuple(fc.integer({ min: 0, max: 8 }), fc.constantFrom('1', null, undefined, {}, 1n, [1])).map(([i, bad]) => {
    const a: unknown[] = Array.from({ length: 9 }, (_, k) => k + 1);
    a[i] = bad;
    return a;
  }),
  fc.tuple(fc.integer({ min: 0, max: 2 }), fc.constantFrom(5, 'xyz', null, true)).map(([i, bad]) => {
    const a: unknown[] = [
      [1, 2, 3],
      [4, 5, 6],
      [7, 8, 9],
    ];
    a[i] = bad;
    return a;
  }),
);
const wrongLength = fc.oneof(
  fc.array(fc.double(), { maxLength: 20 }).filter((a) => a.length !== 9 && a.length !== 3),
  fc.array(fc.double(), { minLength: 3, maxLength: 3 }),
  fc
    .integer({ min: 0, max: 20 })
    .filter((n) => n !== 9)
    .map((n) => new Float64Array(n)),
  fc
    .tuple(
      fc.integer({ min: 0, max: 2 }),
      fc.integer({ min: 0, max: 6 }).filter((n) => n !== 3),
    )
    .map(([i, n]) => {
      const a: number[][] = [
        [1, 2, 3],
        [4, 5, 6],
        [7, 8, 9],
      ];
      a[i] = Array.from({ length: n }, () => 1);
      return a;
    }),
  fc.constant(null).map(() => detached()),
);

// For bearings (what = 'y') or points ('x') of sample s.
function triple(what: 'y' | 'x'): fc.Arbitrary<Arg> {
  return fc.oneof(
    {
      weight: 4,
      arbitrary: sampleIndex.chain((s) =>
        forms(what === 'y' ? bearingsOf(s) : pointsOf(s)).map((value) => ({
          value,
          expect: 'ok' as Outcome,
          exact: s,
        })),
      ),
    },
    {
      weight: 2,
      arbitrary: fc.tuple(sampleIndex, fc.integer({ min: 0, max: 8 }), nonFinite).chain(([s, i, bad]) => {
        const v = what === 'y' ? bearingsOf(s) : pointsOf(s);
        v[i] = bad;
        return forms(v).map((value) => ({ value, expect: 'NON_FINITE' as Outcome }));
      }),
    },
    { weight: 1, arbitrary: wrongType.map((value) => ({ value, expect: 'INVALID_ARGUMENT' as Outcome })) },
    { weight: 1, arbitrary: wrongLength.map((value) => ({ value, expect: 'WRONG_LENGTH' as Outcome })) },
  );
}

// The outcome of a call validating its arguments in this order, the core's NON_FINITE last.
function expected(...args: Outcome[]): Outcome {
  return args.find((o) => o !== 'ok' && o !== 'NON_FINITE') ?? args.find((o) => o === 'NON_FINITE') ?? 'ok';
}

function sameSample(a: Arg, b: Arg) {
  return a.exact !== undefined && a.exact === b.exact;
}

describe('solveP3P and solveP3PInto with random and malformed arguments', () => {
  it('solveP3P: poses with the truth among them, or the right LambdaTwistError', () => {
    fc.assert(
      fc.property(triple('y'), triple('x'), fc.boolean(), (y, x, sameIndex) => {
        if (sameIndex && y.exact !== undefined)
          x = { ...x, value: Array.from(pointsOf(y.exact)), exact: y.exact, expect: 'ok' };
        let poses: ReturnType<LambdaTwist['solveP3P']> = [];
        const got = outcome(() => {
          poses = lt.solveP3P(y.value as never, x.value as never);
        });
        expect(got).toBe(expected(y.expect, x.expect));
        if (got === 'ok' && sameSample(y, x)) {
          const s = y.exact!;
          for (const p of poses) expectWellFormed(p.R, p.t, p.q, p.center, bearingsOf(s), pointsOf(s));
          expect(Math.min(...poses.map((p) => truthError(s, p.R, p.t)))).toBeLessThan(1e-6);
        }
        if (got === 'NON_FINITE') expect(lt.lastStatus).toBe('non_finite_input');
        expectHealthy();
      }),
    );
  });

  it('solveP3PInto: the same outcome, with out checked first; poses equal solveP3P bit for bit', () => {
    const badOut = fc.oneof(
      fc
        .constantFrom<() => unknown>(
          () => new Float64Array(75),
          () => new Float32Array(76),
          () => new Array(76).fill(0),
          () => null,
          () => undefined,
          () => ({ length: 76 }),
          detached,
        )
        .map((f) => f()),
    );
    const outArg: fc.Arbitrary<Arg> = fc.oneof(
      {
        weight: 3,
        arbitrary: fc.constantFrom(76, 80, 200).map((n) => ({ value: new Float64Array(n), expect: 'ok' as Outcome })),
      },
      {
        weight: 1,
        arbitrary: fc.constant(null).map(() => ({ value: sharedCopy(new Float64Array(76)), expect: 'ok' as Outcome })),
      },
      { weight: 1, arbitrary: badOut.map((value) => ({ value, expect: 'WRONG_LENGTH' as Outcome })) },
    );
    fc.assert(
      fc.property(triple('y'), triple('x'), outArg, (y, x, out) => {
        let n = 0;
        const got = outcome(() => {
          n = lt.solveP3PInto(y.value as never, x.value as never, out.value as Float64Array);
        });
        expect(got).toBe(expected(out.expect, y.expect, x.expect));
        if (got === 'ok') {
          const poses = lt.solveP3P(y.value as never, x.value as never);
          expect(n).toBe(poses.length);
          const o = out.value as Float64Array;
          poses.forEach((p, k) => {
            const flat = [...p.R, ...p.t, ...p.q, ...p.center];
            for (let v = 0; v < POSE_DOUBLES; ++v) expect(Object.is(o[k * POSE_DOUBLES + v], flat[v])).toBe(true);
          });
        }
        expectHealthy();
      }),
    );
  });

  it('pixels with intrinsics: bad intrinsics are INVALID_ARGUMENT; good ones equal solving the bearings', () => {
    const goodK = fc.record({
      fx: fc.double({ min: 100, max: 2000, noNaN: true }),
      fy: fc.double({ min: 100, max: 2000, noNaN: true }),
      cx: fc.double({ min: -500, max: 500, noNaN: true }),
      cy: fc.double({ min: -500, max: 500, noNaN: true }),
    });
    const badK = fc.oneof(
      fc.constantFrom(null, 5, 'K', [], {}),
      fc
        .tuple(
          goodK,
          fc.constantFrom('fx', 'fy', 'cx', 'cy'),
          fc.constantFrom(NaN, Infinity, '800', undefined, null, 1n, Symbol('k')),
        )
        .map(([k, key, bad]) => ({ ...k, [key]: bad })),
      fc.tuple(goodK, fc.constantFrom('fx', 'fy')).map(([k, key]) => ({ ...k, [key]: 0 })),
    );
    const pixelsOf = (s: number, k: { fx: number; fy: number; cx: number; cy: number }) => {
      const y = bearingsOf(s);
      return [0, 1, 2].map((i) => [
        (k.fx * y[3 * i]) / y[3 * i + 2] + k.cx,
        (k.fy * y[3 * i + 1]) / y[3 * i + 2] + k.cy,
      ]);
    };
    fc.assert(
      fc.property(
        sampleIndex,
        goodK,
        fc.option(badK, { nil: undefined, freq: 2 }),
        fc.option(nonFinite, { freq: 3 }),
        (s, k, bad, nf) => {
          const pixels = pixelsOf(s, k);
          if (nf !== null) pixels[1][0] = nf;
          const K = bad !== undefined ? bad : k;
          let poses: ReturnType<LambdaTwist['solveP3P']> = [];
          const got = outcome(() => {
            poses = lt.solveP3P(pixels, pointsOf(s), K as never);
          });
          expect(got).toBe(bad !== undefined ? 'INVALID_ARGUMENT' : nf !== null ? 'NON_FINITE' : 'ok');
          if (got === 'ok') {
            const y = pixels.flatMap(([u, v]) => [(u - k.cx) / k.fx, (v - k.cy) / k.fy, 1]);
            expect(lt.solveP3P(y, pointsOf(s))).toEqual(poses);
          }
          expectHealthy();
        },
      ),
    );
  });

  it('degenerate geometry: [] with the status by default, DEGENERATE with degenerate: "throw"', () => {
    const edits: Array<[string, (y: Float64Array, x: Float64Array) => void]> = [
      ['zero_bearing', (y) => y.fill(0, 3, 6)],
      ['parallel_bearings', (y) => y.copyWithin(6, 0, 3)],
      ['coincident_points', (_, x) => x.copyWithin(3, 0, 3)],
      [
        'collinear_points',
        (_, x) => {
          for (let k = 0; k < 3; ++k) x[6 + k] = 2 * x[3 + k] - x[k];
        },
      ],
    ];
    fc.assert(
      fc.property(sampleIndex, fc.constantFrom(...edits), (s, [status, edit]) => {
        const y = bearingsOf(s),
          x = pointsOf(s);
        edit(y, x);
        expect(lt.solveP3P(y, x)).toEqual([]);
        expect(lt.lastStatus).toBe(status);
        expect(outcome(() => strict.solveP3P(y, x))).toBe('DEGENERATE');
        expect(strict.lastStatus).toBe(status);
        expectHealthy(strict);
        expectHealthy();
      }),
      { numRuns: 100 },
    );
  });
});

// --- batches

// A batch of up to 40 problems: exact samples, some with a NaN, some degenerate.
const batchProblems = fc
  .array(fc.tuple(sampleIndex, fc.constantFrom('exact', 'exact', 'nan', 'collinear')), { maxLength: 40 })
  .map((list) => {
    const bearings = new Float64Array(9 * list.length),
      points = new Float64Array(9 * list.length);
    list.forEach(([s, kind], i) => {
      bearings.set(bearingsOf(s), 9 * i);
      points.set(pointsOf(s), 9 * i);
      if (kind === 'nan') bearings[9 * i + 4] = NaN;
      if (kind === 'collinear')
        for (let k = 0; k < 3; ++k) points[9 * i + 6 + k] = 2 * points[9 * i + 3 + k] - points[9 * i + k];
    });
    return { list, bearings, points };
  });

describe('batches with random and malformed arguments', () => {
  it('solveP3PBatch: per-problem statuses equal single solves; bad arguments get their codes', () => {
    const variant = fc.constantFrom(
      'plain',
      'shared',
      'out',
      'small-out',
      'bogus-out',
      'mismatch',
      'ragged',
      'arrays',
      'float32',
      'detached',
    );
    fc.assert(
      fc.property(batchProblems, variant, ({ list, bearings, points }, v) => {
        const n = list.length;
        let b: unknown = bearings,
          p: unknown = points,
          out: unknown;
        let want: Outcome = 'ok';
        if (v === 'shared') {
          b = sharedCopy(bearings);
          p = sharedCopy(points);
        }
        if (v === 'out') out = createBatchResult(n + 3);
        if (v === 'small-out' && n > 0) {
          out = createBatchResult(n - 1);
          want = 'WRONG_LENGTH';
        }
        if (v === 'bogus-out') {
          out = { counts: [], poses: 5 };
          want = 'INVALID_ARGUMENT';
        }
        if (v === 'mismatch') {
          p = points.subarray(0, Math.max(0, 9 * n - 9));
          want = n > 0 ? 'WRONG_LENGTH' : 'ok';
        }
        if (v === 'ragged') {
          b = new Float64Array(9 * n + 4);
          p = new Float64Array(9 * n + 4);
          want = 'WRONG_LENGTH';
        }
        if (v === 'arrays') {
          b = Array.from(bearings);
          want = 'INVALID_ARGUMENT';
        }
        if (v === 'float32') {
          p = new Float32Array(points);
          want = 'INVALID_ARGUMENT';
        }
        if (v === 'detached') {
          b = detached();
          p = detached();
        } // a detached view has length 0: an empty batch
        let r: ReturnType<LambdaTwist['solveP3PBatch']> | undefined;
        expect(
          outcome(() => {
            r = lt.solveP3PBatch(b as Float64Array, p as Float64Array, out as never);
          }),
        ).toBe(want);
        if (want === 'ok') {
          const m = v === 'detached' ? 0 : n;
          expect(r!.size).toBe(m);
          const single = new Float64Array(76);
          let total = 0;
          for (let i = 0; i < m; ++i) {
            const c =
              outcome(() =>
                lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), single),
              ) === 'ok'
                ? lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), single)
                : 0;
            expect(r!.counts[i]).toBe(c);
            expect(r!.status[i]).toBe({ exact: 0, nan: 2, collinear: 6 }[list[i][1]]);
            for (let k = 0; k < c * POSE_DOUBLES; ++k) expect(Object.is(r!.poses[76 * i + k], single[k])).toBe(true);
            total += c;
          }
          expect(r!.total).toBe(total);
        }
        expectHealthy();
      }),
      { numRuns: 150 },
    );
  });

  it('createBatch / solveBatch: capacity and n checked; batches of another solver or disposed ones refused', () => {
    const capacity = fc.oneof(
      fc.integer({ min: 1, max: 3000 }).map((c) => ({ c: c as unknown, want: 'ok' as Outcome })),
      fc
        .constantFrom(0, -1, 1.5, NaN, Infinity, '10', null, undefined, 10n, Symbol('c'), 2 ** 53)
        .map((c) => ({ c: c as unknown, want: 'INVALID_ARGUMENT' as Outcome })),
      // Beyond what a wasm32 module can hold (or wrap around 2^32 bytes): refused, nothing allocated.
      fc.constantFrom(3e6, 6e6, 2 ** 31, 1e12).map((c) => ({ c: c as unknown, want: 'INVALID_ARGUMENT' as Outcome })),
    );
    const count = fc.oneof(fc.integer({ min: -5, max: 3010 }), fc.constantFrom(NaN, 1.5, Infinity, undefined, '3'));
    fc.assert(
      fc.property(capacity, count, batchProblems, ({ c, want }, n, problems) => {
        const memory = lt.memoryBytes;
        let batch: ReturnType<LambdaTwist['createBatch']> | undefined;
        expect(
          outcome(() => {
            batch = lt.createBatch(c as number);
          }),
        ).toBe(want);
        if (want !== 'ok') {
          expect(lt.memoryBytes).toBeLessThanOrEqual(Math.max(memory, 64 << 20));
          expectHealthy();
          return;
        }
        const cap = c as number;
        const m = Math.min(cap, problems.list.length);
        batch!.bearings.set(problems.bearings.subarray(0, 9 * m));
        batch!.points.set(problems.points.subarray(0, 9 * m));
        const valid = n === undefined || (Number.isSafeInteger(n) && (n as number) >= 0 && (n as number) <= cap);
        expect(outcome(() => lt.solveBatch(batch!, n as number))).toBe(valid ? 'ok' : 'WRONG_LENGTH');
        if (valid && m > 0) {
          lt.solveBatch(batch!, m);
          const copy = lt.solveP3PBatch(problems.bearings.subarray(0, 9 * m), problems.points.subarray(0, 9 * m));
          expect(Array.from(batch!.counts.subarray(0, m))).toEqual(Array.from(copy.counts));
          expect(Array.from(batch!.status.subarray(0, m))).toEqual(Array.from(copy.status));
        }
        expect(outcome(() => strict.solveBatch(batch!))).toBe('INVALID_ARGUMENT'); // not strict's batch
        batch!.dispose();
        expect(outcome(() => lt.solveBatch(batch!))).toBe('NOT_INITIALIZED');
        expect(outcome(() => batch!.poses)).toBe('NOT_INITIALIZED');
        expectHealthy();
      }),
      { numRuns: 100 },
    );
  });

  it('createBatchResult: a non-negative integer capacity, INVALID_ARGUMENT otherwise (also when too big to allocate)', () => {
    fc.assert(
      fc.property(
        fc.oneof(
          fc.integer({ min: 0, max: 5000 }),
          fc.constantFrom(-1, 0.5, NaN, '4', null, Symbol('n'), 1e12, 2 ** 50),
        ),
        (c) => {
          const ok = Number.isSafeInteger(c) && (c as number) >= 0 && (c as number) <= 5000;
          expect(outcome(() => createBatchResult(c as number))).toBe(ok ? 'ok' : 'INVALID_ARGUMENT');
        },
      ),
      { numRuns: 100 },
    );
  });
});

// --- generator, fourth points, accuracy, dataset bytes

const datasetArg = fc.oneof(
  fc
    .constantFrom('generic', 'narrow', 'near-degenerate', 'wide-depth', 'extreme-depth', 'narrow-far')
    .map((d) => ({ d: d as unknown, ok: true })),
  fc
    .constantFrom('Generic', '', 'narrow ', null, undefined, 0, 1, {}, Symbol('d'), ['generic'])
    .map((d) => ({ d, ok: false })),
);
const seedArg = fc.oneof(
  fc.oneof(fc.nat(), fc.constant(Number.MAX_SAFE_INTEGER)).map((s) => ({ s: s as unknown, ok: true })),
  fc.bigInt({ min: 0n, max: (1n << 64n) - 1n }).map((s) => ({ s: s as unknown, ok: true })),
  fc
    .constantFrom(-1, 0.5, NaN, Infinity, 2 ** 53, -1n, 1n << 64n, '1', null, undefined, Symbol('s'), {})
    .map((s) => ({ s, ok: false })),
);
const countArg = fc.oneof(
  fc.integer({ min: 0, max: 300 }).map((n) => ({ n: n as unknown, ok: true })),
  fc
    .constantFrom(-1, 0.5, NaN, Infinity, '5', null, undefined, 5n, Symbol('n'), 1e12, 2 ** 40)
    .map((n) => ({ n, ok: false })),
);

describe('generator, fourth points, accuracy and dataset bytes with random and malformed arguments', () => {
  it('generate / createSampleStream: INVALID_ARGUMENT for a bad dataset, count or seed; otherwise n unit-bearing samples', () => {
    fc.assert(
      fc.property(datasetArg, countArg, seedArg, ({ d, ok: dOk }, { n, ok: nOk }, { s, ok: sOk }) => {
        let out: Float64Array | undefined;
        expect(
          outcome(() => {
            out = ev.generate(d as never, n as number, s as number);
          }),
        ).toBe(dOk && nOk && sOk ? 'ok' : 'INVALID_ARGUMENT');
        if (out) {
          expect(out.length).toBe(30 * (n as number));
          for (let i = 0; i < (n as number); ++i)
            expect(Math.hypot(out[30 * i], out[30 * i + 1], out[30 * i + 2])).toBeCloseTo(1, 12);
        }
        const streamOutcome = outcome(() => {
          const stream = ev.createSampleStream(d as never, s as number);
          try {
            expect(outcome(() => stream.next(n as number))).toBe(nOk ? 'ok' : 'INVALID_ARGUMENT');
          } finally {
            stream.dispose();
          }
          expect(outcome(() => stream.next(1))).toBe('NOT_INITIALIZED');
        });
        expect(streamOutcome).toBe(dOk && sOk ? 'ok' : 'INVALID_ARGUMENT');
        expectHealthy();
      }),
      { numRuns: 200 },
    );
  });

  // Samples: generated, with NaN/Inf anywhere (truth included), wrong lengths or wrong types.
  const samplesArg = fc.oneof(
    {
      weight: 3,
      arbitrary: fc
        .tuple(
          fc.integer({ min: 0, max: 30 }),
          fc.array(fc.tuple(fc.nat(), fc.constantFrom(NaN, Infinity, -Infinity, 0, 1e300)), { maxLength: 6 }),
        )
        .map(([n, edits]) => {
          const v = samples.slice(0, 30 * n);
          for (const [i, bad] of edits) if (v.length) v[i % v.length] = bad;
          return { v: v as unknown, want: 'ok' as Outcome };
        }),
    },
    {
      weight: 1,
      arbitrary: fc
        .integer({ min: 1, max: 100 })
        .filter((k) => k % 30 !== 0)
        .map((k) => ({ v: new Float64Array(k) as unknown, want: 'WRONG_LENGTH' as Outcome })),
    },
    {
      weight: 1,
      arbitrary: fc
        .constantFrom<() => unknown>(
          () => Array.from(samples.subarray(0, 30)),
          () => new Float32Array(30),
          () => null,
          () => undefined,
          () => 'samples',
          () => ({ length: 30 }),
        )
        .map((f) => ({ v: f(), want: 'INVALID_ARGUMENT' as Outcome })),
    },
  );

  it('fourthPoints: 6 values per sample, the right code for bad arguments', () => {
    fc.assert(
      fc.property(datasetArg, seedArg, samplesArg, ({ d, ok: dOk }, { s, ok: sOk }, { v, want }) => {
        let out: Float64Array | undefined;
        const got = outcome(() => {
          out = ev.fourthPoints(d as never, s as number, v as Float64Array);
        });
        expect(got).toBe(!dOk || !sOk ? 'INVALID_ARGUMENT' : want);
        if (got === 'ok') expect(out!.length).toBe(6 * ((v as Float64Array).length / 30));
        expectHealthy();
      }),
      { numRuns: 200 },
    );
  });

  it('accuracy and createAccuracyRun: reports with consistent counts and no NaN, whatever the samples and poses hold', () => {
    const posesArg = fc.tuple(
      fc.array(fc.double(), { maxLength: 40 }),
      fc.array(fc.integer({ min: 0, max: 255 }), { maxLength: 40 }),
    );
    fc.assert(
      fc.property(
        samplesArg,
        posesArg,
        fc.string({ maxLength: 30 }),
        ({ v, want }, [poseValues, countValues], extra) => {
          let report: ReturnType<LambdaTwist['accuracy']> | undefined;
          expect(
            outcome(() => {
              report = ev.accuracy(v as Float64Array, lt);
            }),
          ).toBe(want);
          const run = ev.createAccuracyRun(lt);
          try {
            if (want !== 'ok') {
              expect(outcome(() => run.addSamples(v as Float64Array))).toBe(want);
              return;
            }
            const s = v as Float64Array;
            const n = s.length / 30;
            expect(report!.samples).toBe(n);
            expect(report!.successes + report!.failures).toBe(n);
            // Someone else's poses: any values, counts up to 255 (read as at most 4).
            const poses = new Float64Array(76 * n);
            poses.set(poseValues.slice(0, poses.length));
            const counts = new Uint8Array(n);
            counts.set(countValues.slice(0, n));
            run.addSamples(s);
            run.addPoses(s, poses, counts);
            expect(outcome(() => run.addPoses(s, poses.subarray(0, Math.max(0, poses.length - 1)), counts))).toBe(
              n > 0 ? 'WRONG_LENGTH' : 'ok',
            );
            expect(outcome(() => run.addPoses(s, Array.from(poses) as never, counts))).toBe('INVALID_ARGUMENT');
            const r = run.report();
            expect(r.samples).toBe(2 * n); // the two failed addPoses calls added nothing
            expect(r.successes + r.failures).toBe(r.samples);
            for (const x of [r.mean_solutions, r.max_error, ...Object.values(r.error_percentiles)])
              expect(Number.isNaN(x)).toBe(false);
            expect(run.errors().length).toBe(r.samples);
            expect(run.format(true, extra).startsWith(`{${extra}"samples":`)).toBe(true);
            expect(run.format(false).startsWith('samples')).toBe(true);
            expect(outcome(() => run.format(true, 5 as never))).toBe('INVALID_ARGUMENT');
          } finally {
            run.dispose();
          }
          for (const call of [
            () => run.addSamples(samples),
            () => run.report(),
            () => run.errors(),
            () => run.format(true),
          ]) {
            expect(outcome(call)).toBe('NOT_INITIALIZED');
          }
          expectHealthy();
        },
      ),
      { numRuns: 150 },
    );
  });

  it('samplesToBytes / bytesToSamples / samplesToProblems: bit-exact round trip, the right code for bad arguments', () => {
    fc.assert(
      fc.property(samplesArg, ({ v, want }) => {
        let bytes: Uint8Array | undefined;
        expect(
          outcome(() => {
            bytes = samplesToBytes(v as Float64Array);
          }),
        ).toBe(want);
        expect(outcome(() => samplesToProblems(v as Float64Array))).toBe(want);
        if (want !== 'ok') return;
        const s = v as Float64Array;
        const back = bytesToSamples(bytes!);
        expect(new Uint8Array(back.buffer)).toEqual(new Uint8Array(s.buffer, s.byteOffset, s.byteLength));
        expect(outcome(() => bytesToSamples(bytes!.subarray(1)))).toBe(bytes!.length > 0 ? 'WRONG_LENGTH' : 'ok');
        expect(outcome(() => bytesToSamples(Array.from(bytes!) as never))).toBe('INVALID_ARGUMENT');
      }),
      { numRuns: 150 },
    );
  });
});

// --- disposed solvers and instances side by side

describe('disposed solvers and several instances', () => {
  it('every call of a disposed solver throws NOT_INITIALIZED, and other instances are unaffected', async () => {
    const gone = await init();
    const goneEval = await initEval();
    const batch = gone.createBatch(4);
    const stream = goneEval.createSampleStream('generic', 1);
    const run = goneEval.createAccuracyRun(lt);
    const runOfGoneSolver = ev.createAccuracyRun(gone);
    gone.dispose();
    gone.dispose(); // twice is fine
    goneEval.dispose();
    goneEval.dispose();
    const one = samples.subarray(0, 30);
    const calls: Array<() => unknown> = [
      () => gone.solveP3P(X, X),
      () => gone.solveP3PInto(X, X, new Float64Array(76)),
      () => gone.solveP3PInto(new Float64Array(9), new Float64Array(9), new Float64Array(76)),
      () => gone.solveP3PBatch(new Float64Array(9), new Float64Array(9)),
      () => gone.createBatch(1),
      () => gone.solveBatch(batch),
      () => goneEval.generate('generic', 1, 1),
      () => goneEval.createSampleStream('generic', 1),
      () => stream.next(1),
      () => stream.next(0),
      () => goneEval.fourthPoints('generic', 1, one),
      () => goneEval.accuracy(one, lt),
      () => ev.accuracy(one, gone),
      () => goneEval.createAccuracyRun(),
      () => run.addSamples(one),
      () => run.report(),
      () => runOfGoneSolver.addSamples(one),
    ];
    fc.assert(
      fc.property(fc.array(fc.integer({ min: 0, max: calls.length - 1 }), { minLength: 1, maxLength: 20 }), (order) => {
        for (const i of order) expect(outcome(calls[i])).toBe('NOT_INITIALIZED');
        expectHealthy();
      }),
      { numRuns: 50 },
    );
  });

  // Whether a[from + v] and b[from + v] are the same float64 (Object.is) for v < count.
  const sameValues = (a: Float64Array, b: Float64Array, from: number, count: number) => {
    for (let v = from; v < from + count; ++v) if (!Object.is(a[v], b[v])) return false;
    return true;
  };

  it('two instances (SIMD and baseline) interleaving random good and bad calls give the answers of a fresh instance', async () => {
    const a = await init({ simd: true });
    const b = await init({ simd: false });
    const reference = samplesToProblems(samples);
    const truth = lt.solveP3PBatch(reference.bearings, reference.points);
    fc.assert(
      fc.property(
        fc.array(fc.tuple(fc.boolean(), sampleIndex, fc.constantFrom('good', 'nan', 'short', 'batch')), {
          minLength: 1,
          maxLength: 30,
        }),
        (ops) => {
          for (const [useA, s, kind] of ops) {
            const solver = useA ? a : b;
            const y = bearingsOf(s),
              x = pointsOf(s);
            if (kind === 'nan') {
              y[0] = NaN;
              expect(outcome(() => solver.solveP3P(y, x))).toBe('NON_FINITE');
              continue;
            }
            if (kind === 'short') {
              expect(outcome(() => solver.solveP3P(y.subarray(1), x))).toBe('WRONG_LENGTH');
              continue;
            }
            if (kind === 'batch') {
              const r = solver.solveP3PBatch(reference.bearings, reference.points);
              expect(Array.from(r.counts)).toEqual(Array.from(truth.counts));
              // only the slots of returned poses are defined (one expect: an expect per value
              // took most of this test's time)
              let differs = -1;
              for (let i = 0; i < 200 && differs < 0; ++i)
                if (!sameValues(r.poses, truth.poses, 76 * i, r.counts[i] * POSE_DOUBLES)) differs = i;
              expect(differs, 'the first sample whose poses differ from the fresh instance').toBe(-1);
              continue;
            }
            const out = new Float64Array(76);
            const n = solver.solveP3PInto(y, x, out);
            expect(n).toBe(truth.counts[s]);
            expect(sameValues(out, truth.poses.subarray(76 * s), 0, n * POSE_DOUBLES), `sample ${s}`).toBe(true);
          }
        },
      ),
      { numRuns: 100 },
    );
    a.dispose();
    expectHealthy(b);
    b.dispose();
  });

  it('init: bad options get INVALID_ARGUMENT or WASM_LOAD_FAILED, never another error', async () => {
    const bad: Array<[unknown, Outcome]> = [
      [{ simd: 'maybe' }, 'INVALID_ARGUMENT'],
      [{ simd: 1 }, 'INVALID_ARGUMENT'],
      [{ degenerate: 'sometimes' }, 'INVALID_ARGUMENT'],
      [null, 'ok'],
      [{ wasm: new Uint8Array(16) }, 'WASM_LOAD_FAILED'],
      [{ wasm: 42 }, 'WASM_LOAD_FAILED'],
      [{ wasm: new ArrayBuffer(0) }, 'WASM_LOAD_FAILED'],
      [{ wasm: new Uint8Array([0, 97, 115, 109, 1, 0, 0, 0]) }, 'WASM_LOAD_FAILED'], // a valid, empty module: not ours
    ];
    for (const [options, want] of bad) {
      let got: Outcome = 'ok';
      try {
        (await init(options as never)).dispose();
      } catch (e) {
        expect(e, String(e)).toBeInstanceOf(LambdaTwistError);
        got = (e as LambdaTwistError).code;
      }
      expect(got, JSON.stringify(options)).toBe(want);
    }
    expectHealthy();
  });
});

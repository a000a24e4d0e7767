// The public API: every input form, batch = single, errors with their codes, state intact.
import { beforeAll, describe, expect, it } from 'vitest';
import { execFileSync } from 'node:child_process';
import {
  P3P_STATUS,
  POSE_DOUBLES,
  POSE_Q,
  POSE_R,
  createBatchResult,
  init,
  simdSupported,
  type LambdaTwist,
} from '../../dist/index.js';
import { DATASETS, initEval, samplesToProblems, type Evaluation } from '../../dist/eval/index.js';
import { expectErrorCode, rotationOf } from './helpers.js';

let lt: LambdaTwist;
let ev: Evaluation;
beforeAll(async () => {
  lt = await init();
  ev = await initEval();
});

// Camera at the origin looking down +z: the bearings are the points themselves.
const X = [
  [0, 0, 5],
  [1, 0, 6],
  [0, 1, 4],
];

const expectError = expectErrorCode;
// Three points (or bearings) from their nine coordinates, point by point.
const three = (...v: number[]) => [v.slice(0, 3), v.slice(3, 6), v.slice(6, 9)];

function expectHealthy() {
  // A valid call still returns the right answer after any failure.
  const poses = lt.solveP3P(X, X);
  expect(poses.some((p) => Math.abs(p.R[0] - 1) < 1e-12 && Math.abs(p.t[2]) < 1e-12)).toBe(true);
}

describe('solveP3P', () => {
  it('loads the SIMD build where the engine has SIMD', () => {
    expect(simdSupported()).toBe(true);
    expect(lt.simd).toBe(true);
  });

  it('finds the identity pose, with R, t, q and centre consistent', () => {
    const poses = lt.solveP3P(X, X);
    expect(poses.length).toBeGreaterThanOrEqual(1);
    expect(lt.lastStatus).toBe('ok');
    const id = poses.find((p) => Math.abs(p.R[0] - 1) < 1e-12);
    expect(id).toBeDefined();
    expect(Array.from(id!.R)).toEqual(
      [1, 0, 0, 0, 1, 0, 0, 0, 1].map((v) => expect.closeTo(v, 12) as unknown as number),
    );
    expect(Math.abs(id!.q[0] - 1)).toBeLessThan(1e-12);
    for (const p of poses) {
      // Plain arrays of its own: a pose survives JSON and structuredClone as it is.
      for (const a of [p.R, p.t, p.q, p.center]) expect(Array.isArray(a)).toBe(true);
      expect(JSON.parse(JSON.stringify(p))).toEqual(p);
      expect(structuredClone(p)).toEqual(p);
      expect(p.R.length).toBe(9);
      expect(p.t.length).toBe(3);
      expect(p.q.length).toBe(4);
      expect(p.center.length).toBe(3);
      // centre = -R^T t
      for (let k = 0; k < 3; ++k) {
        const c = -(p.R[k] * p.t[0] + p.R[3 + k] * p.t[1] + p.R[6 + k] * p.t[2]);
        expect(p.center[k]).toBeCloseTo(c, 12);
      }
      expect(Math.hypot(...p.q)).toBeCloseTo(1, 14);
      expect(p.q[0]).toBeGreaterThanOrEqual(0);
    }
  });

  it('accepts nested arrays, flat arrays and Float64Arrays alike', () => {
    const a = lt.solveP3P(X, X);
    const b = lt.solveP3P(X.flat(), new Float64Array(X.flat()));
    const c = lt.solveP3P(new Float32Array(X.flat()), X);
    expect(b).toEqual(a);
    expect(c.length).toBe(a.length);
  });

  it('solves from pixels and intrinsics', () => {
    const K = { fx: 800, fy: 700, cx: 320, cy: 240 };
    const pixels = X.map(([x, y, z]) => [K.fx * (x / z) + K.cx, K.fy * (y / z) + K.cy]);
    const fromPixels = lt.solveP3P(pixels, X, K);
    const fromBearings = lt.solveP3P(X, X);
    expect(fromPixels.length).toBe(fromBearings.length);
    for (let k = 0; k < fromPixels.length; ++k) {
      for (let v = 0; v < 9; ++v) expect(fromPixels[k].R[v]).toBeCloseTo(fromBearings[k].R[v], 10);
    }
    expect(lt.solveP3P(pixels.flat(), X, K).length).toBe(fromPixels.length);
  });

  it('solveP3PInto writes flat poses without allocating', () => {
    const out = new Float64Array(76);
    const n = lt.solveP3PInto(X, X, out);
    const poses = lt.solveP3P(X, X);
    expect(n).toBe(poses.length);
    for (let k = 0; k < n; ++k) {
      expect(Array.from(out.subarray(k * POSE_DOUBLES + POSE_R, k * POSE_DOUBLES + POSE_R + 9))).toEqual(
        Array.from(poses[k].R),
      );
      expect(Array.from(out.subarray(k * POSE_DOUBLES + POSE_Q, k * POSE_DOUBLES + POSE_Q + 4))).toEqual(
        Array.from(poses[k].q),
      );
    }
    expectError(() => lt.solveP3PInto(X, X, new Float64Array(75)), 'WRONG_LENGTH');
  });

  it('solveP3PInto into poseView: the same poses without a copy; a view from before memory grew is refused', async () => {
    const own = await init(); // its own module: this test grows its memory
    const samples = ev.generate('generic', 200, 5);
    const { bearings, points } = samplesToProblems(samples);
    const out = new Float64Array(76);
    const view = own.poseView;
    expect(view.length).toBe(76);
    expect(own.poseView === view).toBe(true); // one view, not one per read
    for (let i = 0; i < 200; ++i) {
      const y = bearings.slice(9 * i, 9 * i + 9),
        x = points.slice(9 * i, 9 * i + 9);
      const n = own.solveP3PInto(y, x, out);
      expect(own.solveP3PInto(y, x, view)).toBe(n);
      for (let v = 0; v < n * POSE_DOUBLES; ++v) expect(Object.is(view[v], out[v])).toBe(true);
    }
    // The general path (plain arrays) into the view too.
    expect(own.solveP3PInto(Array.from(bearings.subarray(0, 9)), Array.from(points.subarray(0, 9)), view)).toBe(
      own.solveP3PInto(bearings.subarray(0, 9), points.subarray(0, 9), out),
    );
    const big = own.createBatch(200_000); // grows the module's memory
    expect(view.length).toBe(0);
    expectError(() => own.solveP3PInto(X, X, view), 'WRONG_LENGTH');
    const fresh = own.poseView;
    expect(fresh === view).toBe(false);
    expect(fresh.length).toBe(76);
    const n = own.solveP3PInto(X, X, fresh);
    expect(n).toBe(own.solveP3PInto(X, X, out));
    for (let v = 0; v < n * POSE_DOUBLES; ++v) expect(Object.is(fresh[v], out[v])).toBe(true);
    big.dispose();
    own.dispose();
    expectError(() => own.poseView, 'NOT_INITIALIZED');
  });
});

describe('bad input', () => {
  const cases: [string, () => unknown, string][] = [
    [
      'too few bearings',
      () =>
        lt.solveP3P(
          [
            [0, 0, 1],
            [1, 0, 1],
          ],
          X,
        ),
      'WRONG_LENGTH',
    ],
    ['flat bearings of 8', () => lt.solveP3P(new Float64Array(8), X), 'WRONG_LENGTH'],
    [
      'a point of 2',
      () =>
        lt.solveP3P(X, [
          [0, 0, 5],
          [1, 0],
          [0, 1, 4],
        ]),
      'WRONG_LENGTH',
    ],
    ['pixels of 3 with intrinsics', () => lt.solveP3P(X, X, { fx: 1, fy: 1, cx: 0, cy: 0 }), 'WRONG_LENGTH'],
    ['NaN in a bearing', () => lt.solveP3P([[0, NaN, 1], X[1], X[2]], X), 'NON_FINITE'],
    ['Infinity in a point', () => lt.solveP3P(X, [[0, 0, Infinity], X[1], X[2]]), 'NON_FINITE'],
    ['-Infinity in a flat point array', () => lt.solveP3P(X, [0, 0, 5, 1, 0, 6, 0, 1, -Infinity]), 'NON_FINITE'],
    ['a string', () => lt.solveP3P('abc' as never, X), 'INVALID_ARGUMENT'],
    ['null', () => lt.solveP3P(null as never, X), 'INVALID_ARGUMENT'],
    ['strings inside', () => lt.solveP3P([['0', '0', '1'], X[1], X[2]] as never, X), 'INVALID_ARGUMENT'],
    [
      'fx = 0',
      () =>
        lt.solveP3P(
          [
            [1, 2],
            [3, 4],
            [5, 6],
          ],
          X,
          { fx: 0, fy: 1, cx: 0, cy: 0 },
        ),
      'INVALID_ARGUMENT',
    ],
    [
      'NaN cx',
      () =>
        lt.solveP3P(
          [
            [1, 2],
            [3, 4],
            [5, 6],
          ],
          X,
          { fx: 1, fy: 1, cx: NaN, cy: 0 },
        ),
      'INVALID_ARGUMENT',
    ],
    ['batch of mismatched lengths', () => lt.solveP3PBatch(new Float64Array(18), new Float64Array(9)), 'WRONG_LENGTH'],
    ['batch not a multiple of 9', () => lt.solveP3PBatch(new Float64Array(10), new Float64Array(10)), 'WRONG_LENGTH'],
    ['batch of plain arrays', () => lt.solveP3PBatch([1] as never, [1] as never), 'INVALID_ARGUMENT'],
    [
      'batch result too small',
      () => lt.solveP3PBatch(new Float64Array(18), new Float64Array(18), createBatchResult(1)),
      'WRONG_LENGTH',
    ],
    ['unknown dataset', () => ev.generate('nope' as never, 1, 1), 'INVALID_ARGUMENT'],
    ['negative sample count', () => ev.generate('generic', -1, 1), 'INVALID_ARGUMENT'],
    ['fractional seed', () => ev.generate('generic', 1, 0.5), 'INVALID_ARGUMENT'],
    ['bigint seed out of range', () => ev.generate('generic', 1, 1n << 64n), 'INVALID_ARGUMENT'],
    ['accuracy of 29 values', () => ev.accuracy(new Float64Array(29), lt), 'WRONG_LENGTH'],
  ];
  it.each(cases)('%s', (_name, fn, code) => {
    expectError(fn, code);
    expectHealthy();
  });

  it('degenerate geometry gives [] and a status, or throws DEGENERATE when asked', async () => {
    const collinear = three(0, 0, 5, 1, 0, 6, 2, 0, 7);
    const coincident = three(0, 0, 5, 0, 0, 5, 0, 1, 4);
    const parallel = three(0, 0, 1, 0, 0, 2, 0, 1, 4);
    const zero = [[0, 0, 0], X[1], X[2]];
    expect(lt.solveP3P(X, collinear)).toEqual([]);
    expect(lt.lastStatus).toBe('collinear_points');
    expect(lt.solveP3P(X, coincident)).toEqual([]);
    expect(lt.lastStatus).toBe('coincident_points');
    expect(lt.solveP3P(parallel, X)).toEqual([]);
    expect(lt.lastStatus).toBe('parallel_bearings');
    expect(lt.solveP3P(zero, X)).toEqual([]);
    expect(lt.lastStatus).toBe('zero_bearing');
    expectHealthy();
    const strict = await init({ degenerate: 'throw' });
    expectError(() => strict.solveP3P(X, collinear), 'DEGENERATE');
    expect(strict.solveP3P(X, X).length).toBeGreaterThan(0);
    strict.dispose();
  });

  it('a disposed solver throws NOT_INITIALIZED', async () => {
    const other = await init();
    other.dispose();
    expectError(() => other.solveP3P(X, X), 'NOT_INITIALIZED');
    expectError(() => other.solveP3PBatch(new Float64Array(9), new Float64Array(9)), 'NOT_INITIALIZED');
    other.dispose(); // idempotent
    expectHealthy();
    const otherEval = await initEval();
    otherEval.dispose();
    expectError(() => otherEval.generate('generic', 1, 1), 'NOT_INITIALIZED');
    expect(ev.generate('generic', 1, 1).length).toBe(30);
  });

  it('each module is recognised: the evaluation module is not a solver, nor the solver an evaluation module', async () => {
    const url = (name: string) => new URL(`../../dist/${name}`, import.meta.url);
    await expect(init({ wasm: url('lambdatwist-eval.wasm'), simd: false })).rejects.toMatchObject({
      code: 'WASM_LOAD_FAILED',
    });
    await expect(initEval({ wasm: url('lambdatwist-baseline.wasm') })).rejects.toMatchObject({
      code: 'WASM_LOAD_FAILED',
    });
    const other = await initEval({ wasm: url('lambdatwist-eval.wasm') });
    expect(other.generate('narrow', 10, 3)).toEqual(ev.generate('narrow', 10, 3));
    expectError(() => other.createAccuracyRun().addSamples(other.generate('generic', 1, 1)), 'INVALID_ARGUMENT');
    expectError(() => other.createAccuracyRun({} as LambdaTwist), 'INVALID_ARGUMENT');
  });

  it('returned poses stay as they were across later solves (hundreds of them), and behave as plain objects', () => {
    const { bearings, points } = samplesToProblems(ev.generate('generic', 200, 31));
    const kept: { pose: ReturnType<LambdaTwist['solveP3P']>[number]; copy: number[] }[] = [];
    for (let i = 0; i < 200; ++i) {
      for (const pose of lt.solveP3P(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9))) {
        kept.push({ pose, copy: [...pose.R, ...pose.t, ...pose.q, ...pose.center] });
      }
    }
    expect(kept.length).toBeGreaterThan(3 * 53);
    for (const { pose, copy } of kept) expect([...pose.R, ...pose.t, ...pose.q, ...pose.center]).toEqual(copy);
    const p = kept[0].pose;
    expect(Object.keys(p)).toEqual(['R', 't', 'q', 'center']);
    expect({ ...p }.R).toBe(p.R);
    expect(JSON.parse(JSON.stringify(p)).t).toEqual([p.t[0], p.t[1], p.t[2]]);
    p.R[0] = 7; // writes stay in that pose
    expect(kept[1].pose.R[0]).toBe(kept[1].copy[0]);
    expect(kept[0].pose.t).toEqual(kept[0].copy.slice(9, 12));
  });

  it('init accepts the module as bytes, a file URL, a path or a compiled WebAssembly.Module', async () => {
    const { readFileSync } = await import('node:fs');
    const url = new URL('../../dist/lambdatwist-baseline.wasm', import.meta.url);
    const bytes = readFileSync(url);
    const module = new WebAssembly.Module(bytes);
    for (const wasm of [bytes, new Uint8Array(bytes).buffer, url, url.pathname, module]) {
      const other = await init({ wasm, simd: false });
      expect(other.solveP3P(X, X)).toEqual(lt.solveP3P(X, X));
      other.dispose();
    }
  });

  it('init reads the packaged modules without process.getBuiltinModule (Node before 20.16), through import()', () => {
    const index = new URL('../../dist/index.js', import.meta.url).href;
    const script = `delete process.getBuiltinModule;
const { init } = await import(${JSON.stringify(index)});
const X = ${JSON.stringify(X)};
const out = [];
for (const simd of [true, false]) out.push((await init({ simd })).solveP3P(X, X));
console.log(JSON.stringify(out));`;
    const out = execFileSync(process.execPath, ['--input-type=module', '-e', script], { encoding: 'utf8' });
    const expected = JSON.parse(JSON.stringify(lt.solveP3P(X, X)));
    expect(JSON.parse(out)).toEqual([expected, expected]);
  });

  it('init rejects a bad wasm source with WASM_LOAD_FAILED', async () => {
    await expect(init({ wasm: new Uint8Array([0, 1, 2, 3]) })).rejects.toMatchObject({ code: 'WASM_LOAD_FAILED' });
    await expect(init({ wasm: new URL('file:///nonexistent/lt.wasm') })).rejects.toMatchObject({
      code: 'WASM_LOAD_FAILED',
    });
    await expect(init({ simd: 'maybe' as never })).rejects.toMatchObject({ code: 'INVALID_ARGUMENT' });
  });
});

describe('solveP3PBatch', () => {
  it('equals single solves bit for bit, reuses its result arrays, and flags bad problems', () => {
    const n = 2000;
    const { bearings, points } = samplesToProblems(ev.generate('generic', n, 3));
    bearings[9 * 5 + 1] = NaN; // problem 5: non-finite
    points.set([1, 1, 1, 2, 2, 2, 3, 3, 3], 9 * 7); // problem 7: collinear
    const out = createBatchResult(n);
    const r = lt.solveP3PBatch(bearings, points, out);
    expect(r).toBe(out);
    expect(r.size).toBe(n);
    expect(r.counts[5]).toBe(0);
    expect(r.status[5]).toBe(2); // non_finite_input
    expect(r.counts[7]).toBe(0);
    expect(r.status[7]).toBe(6); // collinear_points
    let total = 0;
    const single = new Float64Array(76);
    for (let i = 0; i < n; ++i) {
      let count = 0;
      try {
        count = lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), single);
      } catch {
        expect(i).toBe(5);
      }
      expect(r.counts[i]).toBe(count);
      for (let v = 0; v < count * POSE_DOUBLES; ++v) expect(Object.is(r.poses[76 * i + v], single[v])).toBe(true);
      total += count;
    }
    expect(r.total).toBe(total);
    // Reuse with a smaller batch.
    lt.solveP3PBatch(bearings.subarray(0, 90), points.subarray(0, 90), out);
    expect(out.size).toBe(10);
  });

  it('an empty batch is fine', () => {
    const r = lt.solveP3PBatch(new Float64Array(0), new Float64Array(0));
    expect(r.size).toBe(0);
    expect(r.total).toBe(0);
  });
});

describe('two instances', () => {
  it('do not share state or memory', async () => {
    const a = await init();
    const b = await init({ simd: false });
    expect(b.simd).toBe(false);
    const pa = a.solveP3P(X, X);
    b.solveP3P(X, [
      [0, 0, 5],
      [1, 0, 6],
      [2, 0, 7],
    ]);
    expect(b.lastStatus).toBe('collinear_points');
    expect(a.lastStatus).toBe('ok');
    expect(b.solveP3P(X, X)).toEqual(pa);
    a.dispose();
    expect(b.solveP3P(X, X)).toEqual(pa);
    b.dispose();
  });
});

describe('generate and accuracy', () => {
  it('gives the same samples for a seed as a number or a bigint, and a prefix-stable stream', () => {
    const a = ev.generate('narrow', 100, 42);
    const b = ev.generate('narrow', 100, 42n);
    expect(b).toEqual(a);
    const s = ev.createSampleStream('narrow', 42);
    const first = s.next(30);
    const rest = s.next(70);
    s.dispose();
    expect(first).toEqual(a.subarray(0, 30 * 30));
    expect(rest).toEqual(a.subarray(30 * 30));
    expect(ev.generate('narrow', 100, 43)).not.toEqual(a);
    expectError(() => s.next(1), 'NOT_INITIALIZED');
  });

  it('scores samples and foreign poses with the core scorer', () => {
    const samples = ev.generate('generic', 5000, 9);
    const report = ev.accuracy(samples, lt);
    expect(report.samples).toBe(5000);
    expect(report.failures).toBe(0);
    expect(report.duplicates).toBe(0);
    // Feeding back the ground truth as a "peer" pose: all successes, error 0.
    const n = 5000;
    const poses = new Float64Array(76 * n);
    const counts = new Uint8Array(n).fill(1);
    for (let i = 0; i < n; ++i) {
      poses.set(samples.subarray(30 * i + 18, 30 * i + 27), 76 * i);
      poses.set(samples.subarray(30 * i + 27, 30 * i + 30), 76 * i + 9);
    }
    const run = ev.createAccuracyRun(lt);
    run.addPoses(samples, poses, counts);
    const r = run.report();
    run.dispose();
    expect(r.successes).toBe(n);
    expect(r.max_error).toBe(0);
  });
});

describe('createBatch / solveBatch (in module memory)', () => {
  it('solves in place, equals solveP3PBatch, survives memory growth, and checks its arguments', () => {
    const n = 3000;
    const samples = ev.generate('wide-depth', n, 8);
    const batch = lt.createBatch(n);
    expect(batch.capacity).toBe(n);
    for (let i = 0; i < n; ++i) {
      batch.bearings.set(samples.subarray(30 * i, 30 * i + 9), 9 * i);
      batch.points.set(samples.subarray(30 * i + 9, 30 * i + 18), 9 * i);
    }
    const copy = lt.solveP3PBatch(batch.bearings.slice(), batch.points.slice());
    const total = lt.solveBatch(batch);
    expect(total).toBe(copy.total);
    expect(batch.size).toBe(n);
    expect(Array.from(batch.counts)).toEqual(Array.from(copy.counts));
    // Only the slots of returned poses are defined.
    const usedEqual = (a: Float64Array, b: Float64Array) => {
      let bad = 0;
      for (let i = 0; i < n; ++i) {
        for (let v = 0; v < copy.counts[i] * POSE_DOUBLES; ++v) bad += Object.is(a[76 * i + v], b[76 * i + v]) ? 0 : 1;
      }
      return bad;
    };
    expect(usedEqual(batch.poses, copy.poses)).toBe(0);
    // Grow the module's memory: the batch's views are remade, its contents kept.
    const before = batch.poses.slice();
    const bufferBefore = batch.poses.buffer;
    const big = lt.createBatch(200_000);
    expect(batch.poses.buffer).not.toBe(bufferBefore);
    expect(usedEqual(batch.poses, before)).toBe(0);
    expect(lt.solveBatch(batch, 10)).toBe(Array.from(copy.counts.subarray(0, 10)).reduce((a, b) => a + b, 0));
    big.dispose();
    expectError(() => lt.solveBatch(batch, n + 1), 'WRONG_LENGTH');
    expectError(() => lt.solveBatch({} as never), 'INVALID_ARGUMENT');
    expectError(() => lt.createBatch(0), 'INVALID_ARGUMENT');
    batch.dispose();
    expectError(() => batch.bearings, 'NOT_INITIALIZED');
    expectHealthy();
  });

  it('the Float64Array fast path of solveP3PInto equals the general path bit for bit', () => {
    const samples = ev.generate('narrow', 500, 4);
    const a = new Float64Array(76),
      b = new Float64Array(76);
    for (let i = 0; i < 500; ++i) {
      const y = samples.slice(30 * i, 30 * i + 9),
        x = samples.slice(30 * i + 9, 30 * i + 18);
      const na = lt.solveP3PInto(y, x, a);
      const nb = lt.solveP3PInto(Array.from(y), Array.from(x), b);
      expect(na).toBe(nb);
      for (let v = 0; v < na * POSE_DOUBLES; ++v) expect(Object.is(a[v], b[v])).toBe(true);
    }
    const bad = new Float64Array(9);
    bad[4] = NaN;
    expectError(() => lt.solveP3PInto(bad, new Float64Array(9), a), 'NON_FINITE');
    expect(lt.lastStatus).toBe('non_finite_input');
    expectHealthy();
  });
});

function expectQuaternionOfR(q: ArrayLike<number>, R: ArrayLike<number>, what: string) {
  expect(Math.hypot(q[0], q[1], q[2], q[3]), what).toBeCloseTo(1, 13);
  expect(q[0], what).toBeGreaterThanOrEqual(0);
  const Rq = rotationOf(q);
  for (let k = 0; k < 9; ++k) expect(Math.abs(Rq[k] - R[k]), `${what} R[${k}]`).toBeLessThan(1e-12);
}

describe('values checked from JS', () => {
  it("fourthPoints: each fourth point reprojects onto its bearing under the sample's pose, at the dataset's depths", () => {
    const depth: Record<string, [number, number]> = {
      generic: [0.1, 10],
      narrow: [1, 50],
      'near-degenerate': [0.1, 10],
      'wide-depth': [0.1, 100],
    };
    const n = 500;
    for (const dataset of DATASETS) {
      const samples = ev.generate(dataset, n, 7);
      const fourth = ev.fourthPoints(dataset, 7, samples);
      expect(fourth.length).toBe(6 * n);
      expect(ev.fourthPoints(dataset, 7, samples)).toEqual(fourth);
      expect(ev.fourthPoints(dataset, 8, samples)).not.toEqual(fourth);
      let worst = 0;
      for (let i = 0; i < n; ++i) {
        const s = samples.subarray(30 * i, 30 * i + 30);
        const y4 = fourth.subarray(6 * i, 6 * i + 3),
          x4 = fourth.subarray(6 * i + 3, 6 * i + 6);
        const v = [0, 1, 2].map(
          (r) => s[18 + 3 * r] * x4[0] + s[19 + 3 * r] * x4[1] + s[20 + 3 * r] * x4[2] + s[27 + r],
        );
        expect(Math.hypot(...y4)).toBeCloseTo(1, 13);
        const along = v[0] * y4[0] + v[1] * y4[1] + v[2] * y4[2];
        expect(along, `${dataset} ${i}: in front`).toBeGreaterThan(0);
        const off = Math.hypot(v[0] - along * y4[0], v[1] - along * y4[1], v[2] - along * y4[2]) / Math.hypot(...v);
        worst = Math.max(worst, off);
        const range = depth[dataset]; // a dataset added later: reprojection and depth > 0 only
        if (range) {
          expect(v[2], `${dataset} ${i}: depth`).toBeGreaterThanOrEqual(range[0] * (1 - 1e-9));
          expect(v[2], `${dataset} ${i}: depth`).toBeLessThanOrEqual(range[1] * (1 + 1e-9));
        }
        // Not one of the sample's own points.
        for (let p = 0; p < 3; ++p)
          expect(Math.hypot(x4[0] - s[9 + 3 * p], x4[1] - s[10 + 3 * p], x4[2] - s[11 + 3 * p])).toBeGreaterThan(0);
      }
      expect(worst, dataset).toBeLessThan(1e-12);
    }
    expect(Object.keys(depth).every((d) => (DATASETS as readonly string[]).includes(d))).toBe(true);
  });

  it('q is the quaternion of R (w first, w >= 0) for solveP3P, the batch, estimateAbsolutePose and solveP4P', () => {
    const n = 2000;
    const samples = ev.generate('generic', n, 12);
    const { bearings, points } = samplesToProblems(samples);
    let checked = 0;
    for (let i = 0; i < n; ++i) {
      for (const p of lt.solveP3P(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9))) {
        expectQuaternionOfR(p.q, p.R, `sample ${i}`);
        ++checked;
      }
    }
    expect(checked).toBeGreaterThan(1.5 * n);
    const batch = lt.solveP3PBatch(bearings, points);
    for (let i = 0; i < n; ++i) {
      for (let k = 0; k < batch.counts[i]; ++k) {
        const at = (4 * i + k) * POSE_DOUBLES;
        expectQuaternionOfR(
          batch.poses.subarray(at + POSE_Q, at + POSE_Q + 4),
          batch.poses.subarray(at + POSE_R, at + POSE_R + 9),
          `batch ${i}/${k}`,
        );
      }
    }
    // A robust estimate and a P4P pose: camera 4 units back from the points, turned 30 degrees about y.
    const a = Math.PI / 6;
    const R = [Math.cos(a), 0, Math.sin(a), 0, 1, 0, -Math.sin(a), 0, Math.cos(a)];
    const t = [0.2, -0.1, 4];
    const cam = { fx: 500, fy: 500, cx: 320, cy: 240 };
    const X = new Float64Array(3 * 20),
      px = new Float64Array(2 * 20);
    for (let j = 0; j < 20; ++j) {
      const P = [Math.sin(j), Math.cos(3 * j), Math.sin(5 * j + 1)];
      X.set(P, 3 * j);
      const v = [0, 1, 2].map((r) => R[3 * r] * P[0] + R[3 * r + 1] * P[1] + R[3 * r + 2] * P[2] + t[r]);
      px.set([(cam.fx * v[0]) / v[2] + cam.cx, (cam.fy * v[1]) / v[2] + cam.cy], 2 * j);
    }
    const est = lt.estimateAbsolutePose(px, X, cam);
    for (let k = 0; k < 9; ++k) expect(est.pose.R[k]).toBeCloseTo(R[k], 9);
    expectQuaternionOfR(est.pose.q, est.pose.R, 'estimateAbsolutePose');
    expectQuaternionOfR(est.pose.q, R, 'estimateAbsolutePose vs the true R');
    const p4 = lt.solveP4P(px.subarray(0, 8), X.subarray(0, 12), cam);
    expectQuaternionOfR(p4.q, p4.R, 'solveP4P');
    // The true rotation's quaternion, by hand: 30 degrees about y is (cos 15, 0, sin 15, 0).
    for (const [k, v] of [Math.cos(a / 2), 0, Math.sin(a / 2), 0].entries()) expect(est.pose.q[k]).toBeCloseTo(v, 9);
  });

  // Orthogonal bearings: |l_i y_i - l_j y_j|^2 = l_i^2 + l_j^2 = a_ij, so l_1^2 = (a12 + a13 - a23) / 2,
  // negative for a triangle obtuse at x1: valid input with no pose at all.
  it('no_solution: valid input with no pose gives [] and lastStatus no_solution (also with degenerate: throw), status 1 in a batch', async () => {
    const y = three(1, 0, 0, 0, 1, 0, 0, 0, 1);
    const obtuse = three(0, 0, 0, 1, 0, 0, -1, 0.1, 0); // a23 = 4.01 > a12 + a13 = 2.01
    const acute = three(0, 0, 0, 1, 0, 0, 0.5, 1, 0);
    expect(lt.solveP3P(y, obtuse)).toEqual([]);
    expect(lt.lastStatus).toBe('no_solution');
    const out = new Float64Array(76);
    expect(lt.solveP3PInto(y, obtuse, out)).toBe(0);
    expect(lt.lastStatus).toBe('no_solution');
    // The contrast: an acute triangle has a pose, each point on its bearing.
    const poses = lt.solveP3P(y, acute);
    expect(lt.lastStatus).toBe('ok');
    expect(poses.length).toBeGreaterThanOrEqual(1);
    for (const p of poses) {
      for (let i = 0; i < 3; ++i) {
        const v = [0, 1, 2].map(
          (r) => p.R[3 * r] * acute[i][0] + p.R[3 * r + 1] * acute[i][1] + p.R[3 * r + 2] * acute[i][2] + p.t[r],
        );
        expect(v[i]).toBeGreaterThan(0);
        expect(Math.hypot(...v.filter((_, k) => k !== i))).toBeLessThan(1e-12);
      }
    }
    // Not degenerate input: degenerate 'throw' still returns [].
    const strict = await init({ degenerate: 'throw' });
    expect(strict.solveP3P(y, obtuse)).toEqual([]);
    expect(strict.lastStatus).toBe('no_solution');
    strict.dispose();
    const flat = (v: number[][]) => v.flat();
    const r = lt.solveP3PBatch(
      new Float64Array([...flat(y), ...flat(y), ...flat(y)]),
      new Float64Array([...flat(acute), ...flat(obtuse), ...flat(acute)]),
    );
    expect(Array.from(r.status)).toEqual([
      P3P_STATUS.indexOf('ok'),
      P3P_STATUS.indexOf('no_solution'),
      P3P_STATUS.indexOf('ok'),
    ]);
    expect(P3P_STATUS[r.status[1]]).toBe('no_solution');
    expect(r.counts[1]).toBe(0);
    expectHealthy();
  });
});

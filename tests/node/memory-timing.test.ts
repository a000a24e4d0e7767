// Memory stays flat; timing checked only as ratios within one test or against bounds far above
// the measured figures (this machine: ~0.5 us per single solve, ~0.4 us per batch problem).
import { describe, expect, it } from 'vitest';
import { init, samplesToProblems } from '../../dist/index.js';

function problems(lt: Awaited<ReturnType<typeof init>>, n: number) {
  return samplesToProblems(lt.generate('generic', n, 5));
}

describe('memory', () => {
  it('does not grow over 10^6 single solves or repeated batches', async () => {
    const lt = await init();
    const { bearings, points } = problems(lt, 10_000);
    lt.solveP3PBatch(bearings, points);  // the batch buffers are allocated once, here
    const out = new Float64Array(76);
    const before = lt.memoryBytes;
    for (let i = 0; i < 1_000_000; ++i) {
      const k = i % 10_000;
      lt.solveP3PInto(bearings.subarray(9 * k, 9 * k + 9), points.subarray(9 * k, 9 * k + 9), out);
    }
    for (let i = 0; i < 200; ++i) lt.solveP3PBatch(bearings, points);
    for (let i = 0; i < 100_000; ++i) lt.solveP3P(bearings.subarray(0, 9), points.subarray(0, 9));
    for (let i = 0; i < 100; ++i) lt.accuracy(lt.generate('narrow', 1000, i));
    expect(lt.memoryBytes).toBe(before);
    lt.dispose();
  });
});

describe('timing', () => {
  it('batch costs less per problem than single solves, and neither is pathologically slow', async () => {
    const lt = await init();
    const n = 20_000;
    const { bearings, points } = problems(lt, n);
    const out = new Float64Array(76);
    const result = lt.solveP3PBatch(bearings, points);
    const single = () => {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i) lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
      return (performance.now() - t0) / n;
    };
    const batch = () => {
      const t0 = performance.now();
      lt.solveP3PBatch(bearings, points, result);
      return (performance.now() - t0) / n;
    };
    single();
    batch();  // warm up both paths
    const s = Math.min(single(), single(), single());
    const b = Math.min(batch(), batch(), batch());
    expect(b).toBeLessThan(1.5 * s);
    // ms per solve: measured ~5e-4; 10x above that catches a per-call allocation or re-instantiation.
    expect(s).toBeLessThan(5e-3);
    expect(b).toBeLessThan(5e-3);
    lt.dispose();
  });

  it('the two-lane SIMD batch beats the scalar batch in the same module (measured ~1.5x; asserted > 1.15x)', async () => {
    const lt = await init({ simd: true });
    const n = 20_000;
    const { bearings, points } = problems(lt, n);
    const result = lt.solveP3PBatch(bearings, points);
    const time = (scalar: boolean) => {
      const t0 = performance.now();
      lt.solveP3PBatch(bearings, points, result, { scalar });
      return performance.now() - t0;
    };
    time(true);
    time(false);  // warm up both paths
    // Interleaved, best of 7 each: a load spike hits both alike.
    let lanes = Infinity;
    let scalar = Infinity;
    for (let k = 0; k < 7; ++k) {
      scalar = Math.min(scalar, time(true));
      lanes = Math.min(lanes, time(false));
    }
    expect(scalar / lanes).toBeGreaterThan(1.15);
    lt.dispose();
  });

  it('SIMD and baseline builds run at comparable speed (neither is 3x slower)', async () => {
    const a = await init({ simd: true });
    const c = await init({ simd: false });
    const { bearings, points } = problems(a, 20_000);
    const time = (lt: typeof a) => {
      lt.solveP3PBatch(bearings, points);
      const t0 = performance.now();
      lt.solveP3PBatch(bearings, points);
      return performance.now() - t0;
    };
    const ts = Math.min(time(a), time(a), time(a));
    const tb = Math.min(time(c), time(c), time(c));
    expect(ts).toBeLessThan(3 * tb);
    expect(tb).toBeLessThan(3 * ts);
    a.dispose();
    c.dispose();
  });
});

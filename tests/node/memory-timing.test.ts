// Memory stays flat; timing only with wide margins. The wide-margin rule for timing checks
// here: a bound sits at least 1.5x beyond the worst figure measured on this 2-core machine,
// idle or loaded by other tenants (both figures in the title), on the side a regression moves
// it, and the title says what is asserted. Load slows the vector code more than the scalar
// code, so the ratios move a lot: the two-lane batch's time over the scalar batch's was 0.6
// idle (docs/design.md, Batch solver), 0.74-0.86 at load 2 and up to 1.0 with two busy loops
// beside it; so these bounds catch only gross regressions (a path 2-3x slower, a per-call
// re-instantiation), and the speedups themselves are the measured tables of docs/design.md and
// docs/benchmarks.md, not assertions that would flake.
import { beforeAll, describe, expect, it } from 'vitest';
import { init } from '../../dist/index.js';
import {
  createMarkerScenario,
  initEval,
  markerTrialView,
  samplesToProblems,
  type Evaluation,
} from '../../dist/eval/index.js';

let ev: Evaluation;
beforeAll(async () => {
  ev = await initEval();
});

function problems(_lt: Awaited<ReturnType<typeof init>>, n: number) {
  return samplesToProblems(ev.generate('generic', n, 5));
}

describe('memory', () => {
  it('does not grow over 10^6 single solves or repeated batches', async () => {
    const lt = await init();
    const { bearings, points } = problems(lt, 10_000);
    lt.solveP3PBatch(bearings, points); // the batch buffers are allocated once, here
    const out = new Float64Array(76);
    const before = lt.memoryBytes;
    for (let i = 0; i < 1_000_000; ++i) {
      const k = i % 10_000;
      lt.solveP3PInto(bearings.subarray(9 * k, 9 * k + 9), points.subarray(9 * k, 9 * k + 9), out);
    }
    for (let i = 0; i < 200; ++i) lt.solveP3PBatch(bearings, points);
    for (let i = 0; i < 100_000; ++i) lt.solveP3P(bearings.subarray(0, 9), points.subarray(0, 9));
    for (let i = 0; i < 100; ++i) ev.accuracy(ev.generate('narrow', 1000, i), lt);
    expect(lt.memoryBytes).toBe(before);
    lt.dispose();
  });
});

describe('timing', () => {
  // Measured (ns per problem, generic, best of 3): idle (docs/benchmarks.md) single 570, batch
  // 285; at load 2 single 590-650, batch 540-580; with two busy loops beside it single up to 1,850,
  // batch up to 1,660 (batch / single 0.5 to 0.97).
  it('a batch problem costs under 1.5x a single solve (measured 0.5-0.97x), neither over 5 us (measured 0.29-1.9 us)', async () => {
    const lt = await init();
    const n = 20_000;
    const { bearings, points } = problems(lt, n);
    const out = new Float64Array(76);
    const result = lt.solveP3PBatch(bearings, points);
    const single = () => {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i)
        lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
      return (performance.now() - t0) / n;
    };
    const batch = () => {
      const t0 = performance.now();
      lt.solveP3PBatch(bearings, points, result);
      return (performance.now() - t0) / n;
    };
    single();
    batch(); // warm up both paths
    const s = Math.min(single(), single(), single());
    const b = Math.min(batch(), batch(), batch());
    expect(b).toBeLessThan(1.5 * s);
    // ms per problem: 5 us is 2.6x the worst loaded figure; a re-instantiation or copy of the
    // module per call (tens of us) fails it.
    expect(s).toBeLessThan(5e-3);
    expect(b).toBeLessThan(5e-3);
    lt.dispose();
  });

  // The JS path's own cost: the same 2,000 problems, held as Float64Array(9) each,
  // through solveP3PInto and solveP3P, against the module's one-at-a-time solve in module memory
  // (the scalar batch). Measured idle 1.10-1.15x and 1.6-1.9x with the poses' arrays as views on a
  // shared block, 1.0-1.2x and 1.4-1.7x with plain arrays (2026-12-17, three runs); before the thin
  // call (4 arrays of their own per pose, element copies) solveP3P took 4.5x.
  it("solveP3PInto takes under 1.8x the module's own solve and solveP3P under 3.2x (measured 1.0-1.2x and 1.4-1.7x)", async () => {
    const lt = await init({ simd: true });
    const n = 2000;
    const { bearings, points } = problems(lt, n);
    const ys = Array.from({ length: n }, (_, i) => bearings.slice(9 * i, 9 * i + 9));
    const xs = Array.from({ length: n }, (_, i) => points.slice(9 * i, 9 * i + 9));
    const batch = lt.createBatch(n);
    batch.bearings.set(bearings);
    batch.points.set(points);
    const out = new Float64Array(76);
    let sink = 0;
    const time = (fn: () => void) => {
      const t0 = performance.now();
      for (let r = 0; r < 10; ++r) fn();
      return performance.now() - t0;
    };
    const module = () => {
      lt.solveBatch(batch, n, { scalar: true });
    };
    const into = () => {
      for (let i = 0; i < n; ++i) sink += lt.solveP3PInto(ys[i], xs[i], out);
    };
    const objects = () => {
      for (let i = 0; i < n; ++i) sink += lt.solveP3P(ys[i], xs[i]).length;
    };
    for (const fn of [module, into, objects]) time(fn); // warm up
    const best = { module: Infinity, into: Infinity, objects: Infinity };
    for (let k = 0; k < 7; ++k) {
      // interleaved, best of 7 each
      best.module = Math.min(best.module, time(module));
      best.into = Math.min(best.into, time(into));
      best.objects = Math.min(best.objects, time(objects));
    }
    expect(sink).toBeGreaterThan(0);
    expect(best.into / best.module).toBeLessThan(1.8);
    expect(best.objects / best.module).toBeLessThan(3.2);
    batch.dispose();
    lt.dispose();
  });

  it("the two-lane SIMD batch takes under 1.5x the scalar batch's time in the same module (measured 0.53-1.0x)", async () => {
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
    time(false); // warm up both paths
    // Interleaved, best of 7 each: a load spike hits both alike.
    let lanes = Infinity;
    let scalar = Infinity;
    for (let k = 0; k < 7; ++k) {
      scalar = Math.min(scalar, time(true));
      lanes = Math.min(lanes, time(false));
    }
    // 1.5 is 1.5x the worst measured ratio (1.0 with two busy loops beside it).
    expect(lanes / scalar).toBeLessThan(1.5);
    lt.dispose();
  });

  it("the SIMD module's batch takes under 1.3x the baseline module's (measured 0.58-0.86x), and the baseline under 2.6x the SIMD one (measured 1.16-1.72x)", async () => {
    const a = await init({ simd: true });
    const c = await init({ simd: false });
    const { bearings, points } = problems(a, 20_000);
    const time = (lt: typeof a) => {
      lt.solveP3PBatch(bearings, points);
      const t0 = performance.now();
      lt.solveP3PBatch(bearings, points);
      return performance.now() - t0;
    };
    let ts = Infinity;
    let tb = Infinity;
    for (let k = 0; k < 5; ++k) {
      // interleaved
      ts = Math.min(ts, time(a));
      tb = Math.min(tb, time(c));
    }
    expect(ts).toBeLessThan(1.3 * tb);
    expect(tb).toBeLessThan(2.6 * ts);
    a.dispose();
    c.dispose();
  });

  // The square marker's speed (lambdatwist bench-marker reports it against POSIT and solveP4P,
  // as figures): the bench scenario's own corners at sigma 1 px, each call timed alone as the
  // bench does, the median of a pass, the paths interleaved, best of 5 passes. The bounds are the
  // bench's former gates (10 us a call, estimateAbsolutePose's median at most 2x solveP4P's) widened
  // by this file's rule to 1.5x beyond the figures seen on this machine loaded (the medians of
  // docs/benchmarks.md's square-marker table are lower): an allocation or a re-instantiation per
  // call, or a RANSAC that no longer stops early on four corners, fails them.
  it("solveSquareMarker's median call under 60 us, and estimateAbsolutePose's on the same four corners under 3x solveP4P's", async () => {
    const lt = await init({ simd: true });
    const scenario = await createMarkerScenario();
    const n = 500;
    const trials = scenario.generate(1, 1, 0, n);
    const corners = Array.from({ length: n }, (_, k) => markerTrialView(trials, k).corners);
    const { fx, fy, cx, cy } = scenario.camera;
    const camera = { fx, fy, cx, cy };
    const h = scenario.size / 2;
    const object = Float64Array.from([-h, h, 0, h, h, 0, h, -h, 0, -h, -h, 0]);
    const options = { threshold: 4 };
    let sink = 0;
    const paths = {
      square: (k: number) => lt.solveSquareMarker(corners[k], scenario.size, camera).length,
      p4p: (k: number) => lt.solveP4P(corners[k], object, camera).t[2],
      ransac: (k: number) => {
        try {
          return lt.estimateAbsolutePose(corners[k], object, camera, options).pose.t[2];
        } catch {
          return 0; // NO_MODEL: the call's time still counts
        }
      },
    };
    // The median us of a call over the n trials.
    const us = new Float64Array(n);
    const median = (f: (k: number) => number) => {
      for (let k = 0; k < n; ++k) {
        const t0 = performance.now();
        sink += f(k);
        us[k] = (performance.now() - t0) * 1e3;
      }
      return us.sort()[n >> 1];
    };
    type Path = keyof typeof paths;
    for (const f of Object.values(paths)) for (let r = 0; r < 4; ++r) median(f); // warm up
    const best = { square: Infinity, p4p: Infinity, ransac: Infinity };
    for (let r = 0; r < 5; ++r)
      for (const [name, f] of Object.entries(paths)) best[name as Path] = Math.min(best[name as Path], median(f));
    expect(sink).toBeGreaterThan(0);
    expect(best.square, `solveSquareMarker ${best.square.toFixed(1)} us`).toBeLessThan(60);
    expect(best.ransac / best.p4p, `${best.ransac.toFixed(1)} vs ${best.p4p.toFixed(1)} us`).toBeLessThan(3);
    scenario.dispose();
    lt.dispose();
  });
});

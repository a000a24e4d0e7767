// Web Workers in Chromium: four module workers, each with its own module instance, solving the
// same problems at once (with rejected bad calls in between) get the main thread's answers bit
// for bit, and each worker's batch equals its single solves.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { openSolverPage } from './solver-page.js';

let session: Awaited<ReturnType<typeof openSolverPage>>;
beforeAll(async () => {
  session = await openSolverPage();
});
afterAll(async () => {
  await session?.close();
});

interface Solved {
  simd: boolean;
  counts: number[];
  poses: number[];
  rejected: number;
  batchMismatches: number;
}

describe('Web Workers in Chromium', () => {
  it("four workers solving concurrently get the main thread's poses bit for bit", async () => {
    const args = { n: 3000, seed: 11 };
    const main = await session.page.evaluate(
      (a) => (window as unknown as { lt_run(n: string, a: unknown): Solved }).lt_run('solveAll', a),
      args,
    );
    const workers = await session.page.evaluate(
      (a) =>
        (window as unknown as { lt_workers(w: number, n: string, a: unknown): Promise<Solved[]> }).lt_workers(
          4,
          'solveAll',
          a,
        ),
      args,
    );
    expect(main.simd).toBe(true);
    expect(main.rejected).toBe(Math.ceil(args.n / 7));
    expect(main.batchMismatches).toBe(0);
    expect(main.counts.reduce((s, c) => s + c, 0)).toBeGreaterThan(args.n);
    expect(workers.length).toBe(4);
    for (const w of workers) {
      expect(w.simd).toBe(true);
      expect(w.rejected).toBe(main.rejected);
      expect(w.batchMismatches).toBe(0);
      expect(w.counts).toEqual(main.counts);
      // Bit for bit (structured clone keeps -0 and every double exactly).
      let mismatches = 0;
      for (let v = 0; v < main.poses.length; ++v) if (!Object.is(w.poses[v], main.poses[v])) ++mismatches;
      expect(mismatches).toBe(0);
    }
    expect(session.errors).toEqual([]);
  });
});

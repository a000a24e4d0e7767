// Soak in Chromium: 10^6 single solves (SOAK=full; npm test runs 10^5) on the page's main
// thread: the wasm memory, sampled every 10 %, does not change.
import { describe, expect, it } from 'vitest';
import { openSolverPage } from '../browser/solver-page.js';
import { FULL, report } from './figures.js';

const N = FULL ? 1_000_000 : 100_000;

describe('soak (Chromium)', () => {
  it(
    `${N} single solves: wasm memory flat`,
    async () => {
      const session = await openSolverPage();
      try {
        const r = await session.page.evaluate(
          (n) =>
            (
              window as unknown as {
                lt_run(name: string, a: unknown): { memory: number[]; seconds: number; heap: number | null };
              }
            ).lt_run('soak', { n }),
          N,
        );
        report('chromium', {
          solves: N,
          seconds: Math.round(r.seconds * 10) / 10,
          wasmBytesFirst: r.memory[0],
          wasmBytesLast: r.memory[r.memory.length - 1],
          jsHeapBytesAfter: r.heap,
        });
        expect(r.memory.length).toBe(11);
        for (const m of r.memory) expect(m).toBe(r.memory[0]);
        expect(session.errors).toEqual([]);
      } finally {
        await session.close();
      }
    },
    FULL ? 3_600_000 : 300_000,
  );
});

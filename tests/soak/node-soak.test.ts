// Soak in Node: 10^7 single solves and 10^4 batches of 10^4 (SOAK=full; npm test runs 10^6 and
// 10^2), with rejected bad calls and allocating solveP3P calls mixed in. After a warm-up that
// allocates every buffer once, the wasm memory must not change at all and the process RSS must
// stay within 64 MB of its first reading (a leak of one pose per solve would be 600 MB per 10^6).
import { describe, expect, it } from 'vitest';
import { init, type LambdaTwist } from '../../dist/index.js';
import { initEval, samplesToProblems } from '../../dist/eval/index.js';
import { FULL, report } from './figures.js';

const SINGLES = FULL ? 10_000_000 : 1_000_000;
const BATCHES = FULL ? 10_000 : 100;
const BATCH = 10_000;
const RSS_SLACK = 64 << 20; // (the full run took 991 s here with three fuzzers on the same 2 cores)

interface Reading {
  wasm: number;
  rss: number;
  heap: number;
}
const read = (lt: LambdaTwist): Reading => ({
  wasm: lt.memoryBytes,
  rss: process.memoryUsage.rss(),
  heap: process.memoryUsage().heapUsed,
});

describe('soak (Node)', () => {
  it(
    `${SINGLES} single solves and ${BATCHES} batches of ${BATCH}: wasm memory and RSS flat`,
    async () => {
      const lt = await init();
      const ev = await initEval();
      const { bearings, points } = samplesToProblems(ev.generate('generic', BATCH, 21));
      const out = new Float64Array(76);
      const result = lt.solveP3PBatch(bearings, points);
      const batch = lt.createBatch(BATCH);
      const nan = new Float64Array(9).fill(NaN);
      let poses = 0,
        rejected = 0;

      const singles = (from: number, to: number) => {
        for (let i = from; i < to; ++i) {
          const k = i % BATCH;
          const y = bearings.subarray(9 * k, 9 * k + 9),
            x = points.subarray(9 * k, 9 * k + 9);
          if (i % 100 === 1) {
            try {
              lt.solveP3PInto(nan, x, out);
            } catch {
              ++rejected;
            }
          }
          poses += i % 10 === 0 ? lt.solveP3P(y, x).length : lt.solveP3PInto(y, x, out);
        }
      };
      const batches = (from: number, to: number) => {
        for (let b = from; b < to; ++b) {
          if (b % 2 === 0) {
            poses += lt.solveP3PBatch(bearings, points, result).total;
          } else {
            batch.bearings.set(bearings);
            batch.points.set(points);
            poses += lt.solveBatch(batch);
          }
        }
      };

      singles(0, BATCH); // warm-up: every path once
      batches(0, 2);
      const t0 = performance.now();
      const first = read(lt);
      const readings: Reading[] = [first];
      for (let c = 0; c < 10; ++c) {
        singles((c * SINGLES) / 10, ((c + 1) * SINGLES) / 10);
        readings.push(read(lt));
      }
      const singlesSeconds = (performance.now() - t0) / 1000;
      for (let c = 0; c < 10; ++c) {
        batches((c * BATCHES) / 10, ((c + 1) * BATCHES) / 10);
        readings.push(read(lt));
      }
      const last = readings[readings.length - 1];
      const mb = (v: number) => Math.round((v / 2 ** 20) * 10) / 10;
      report('node', {
        singles: SINGLES,
        batches: BATCHES,
        batchSize: BATCH,
        poses,
        rejected,
        singlesSeconds: Math.round(singlesSeconds),
        totalSeconds: Math.round((performance.now() - t0) / 1000),
        wasmBytesFirst: first.wasm,
        wasmBytesLast: last.wasm,
        rssMBFirst: mb(first.rss),
        rssMBLast: mb(last.rss),
        rssMBMax: mb(Math.max(...readings.map((r) => r.rss))),
        heapMBFirst: mb(first.heap),
        heapMBLast: mb(last.heap),
      });
      expect(rejected).toBe(Math.ceil((SINGLES + BATCH - 1) / 100));
      expect(poses).toBeGreaterThan(SINGLES + BATCHES * BATCH);
      for (const r of readings) {
        expect(r.wasm).toBe(first.wasm);
        expect(r.rss - first.rss).toBeLessThan(RSS_SLACK);
      }
      batch.dispose();
      lt.dispose();
    },
    FULL ? 7_200_000 : 300_000,
  );
});

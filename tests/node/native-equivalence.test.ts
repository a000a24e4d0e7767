// The wasm module computes what the native build computes: same pose counts, same values, for
// the scalar solver and the SIMD batch path (two problems per vector), native and wasm alike.
import { describe, expect, it } from 'vitest';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { POSE_DOUBLES, init } from '../../dist/index.js';
import { DATASETS, initEval, samplesToProblems } from '../../dist/eval/index.js';
import { readFloat64, runNative, tempDir } from './helpers.js';

// Samples per dataset: 100,000 in npm test; npm run test:fast (LAMBDATWIST_TEST_FAST) the first
// 20,000 of them (sample k does not depend on the count), a fifth of this file's time there.
const N = process.env.LAMBDATWIST_TEST_FAST ? 20_000 : 100_000;
const PER = 1 + 4 * POSE_DOUBLES;

describe.each(DATASETS)('%s', (dataset) => {
  it(`matches lambdatwist-native on ${N} samples (SIMD and baseline builds, batch and scalar paths)`, async () => {
    const dir = tempDir();
    const file = path.join(dir, 'native.bin');
    runNative(['solve', '--dataset', dataset, '--samples', String(N), '--seed', '1', '--output', file]);
    const native = readFloat64(file);
    expect(native.length).toBe(N * PER);
    // The native SIMD batch (AVX2 or SSE2 here) writes the same file, byte for byte.
    const batchFile = path.join(dir, 'native-batch.bin');
    runNative([
      'solve',
      '--dataset',
      dataset,
      '--samples',
      String(N),
      '--seed',
      '1',
      '--output',
      batchFile,
      '--path',
      'batch',
    ]);
    expect(Buffer.compare(readFileSync(file), readFileSync(batchFile))).toBe(0);

    const ev = await initEval();
    const { bearings, points } = samplesToProblems(ev.generate(dataset, N, 1));
    for (const [simd, scalar] of [
      [true, false],
      [true, true],
      [false, false],
    ]) {
      const lt = await init({ simd });
      const result = lt.solveP3PBatch(bearings, points, undefined, { scalar });
      let maxDiff = 0;
      let bitIdentical = 0;
      let values = 0;
      // One expect for the counts (an expect per sample took most of this test's time).
      let firstCountMismatch = -1;
      for (let i = 0; i < N; ++i) {
        const count = native[PER * i];
        if (result.counts[i] !== count) {
          if (firstCountMismatch < 0) firstCountMismatch = i;
          continue;
        }
        for (let v = 0; v < count * POSE_DOUBLES; ++v) {
          const a = native[PER * i + 1 + v];
          const b = result.poses[4 * POSE_DOUBLES * i + v];
          maxDiff = Math.max(maxDiff, Math.abs(a - b));
          bitIdentical += Object.is(a, b) ? 1 : 0;
          ++values;
        }
      }
      expect(firstCountMismatch, `first sample whose pose count differs (simd ${simd}, scalar ${scalar})`).toBe(-1);
      expect(maxDiff).toBeLessThanOrEqual(1e-12);
      // Same floating-point semantics in both builds (no FMA, portable cube root and log).
      expect(bitIdentical).toBe(values);
      lt.dispose();
    }
  });
});

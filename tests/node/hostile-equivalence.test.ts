// The input the solver's quick checks turn away, and the rare exact cases, give the same answer
// in wasm as natively: bad input (the same status), tiny or huge bearings and points (which the
// solver rescales: the same poses), and the cubic's exactly vanishing end coefficients. In the
// SIMD module p3p() runs on the batch solver's lanes (cpp/src/math/lanes.hpp), where these take
// a path of their own (prepare_flat, then the lanes on the prepared problem), in every lane
// position of the two-lane batch.
import { describe, expect, it } from 'vitest';
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import { POSE_DOUBLES, init } from '../../dist/index.js';
import { initEval } from '../../dist/eval/index.js';
import { readFloat64, runNative, tempDir } from './helpers.js';

const SAMPLE = 30; // the dataset file's doubles per sample (docs/formats.md)
const VARIANTS = 14;

// Sample s's bearings at 0..8, points at 9..17 (R, t after them are not read by `solve`).
function spoil(s: Float64Array, variant: number): void {
  const y = (i: number) => s.subarray(3 * i, 3 * i + 3),
    x = (i: number) => s.subarray(9 + 3 * i, 12 + 3 * i);
  const scale = (v: Float64Array, k: number) => {
    for (let c = 0; c < 3; ++c) v[c] *= k;
  };
  switch (variant) {
    case 0:
      y(1)[2] = NaN;
      break;
    case 1:
      x(2)[0] = Infinity;
      break;
    case 2:
      y(0).fill(0);
      break;
    case 3:
      y(2).set(y(0));
      break; // parallel bearings
    case 4:
      x(1).set(x(0));
      break; // coincident points
    case 5:
      for (let c = 0; c < 3; ++c) x(2)[c] = 0.25 * x(0)[c] + 0.75 * x(1)[c];
      break; // collinear
    case 6:
      scale(y(0), 1e-200);
      break; // tiny bearing: normalised after a rescale
    case 7:
      scale(y(1), 1e200);
      break; // huge bearing
    case 8:
      for (let i = 0; i < 3; ++i) scale(x(i), 1e160);
      break; // points rescaled down
    case 9:
      for (let i = 0; i < 3; ++i) scale(x(i), 1e-160);
      break; // points rescaled up
    case 10:
      for (let i = 0; i < 3; ++i) for (let c = 0; c < 3; ++c) x(i)[c] = x(i)[c] * 1e-3 + (c === 0 ? 1e4 : 0);
      break; // far from the origin: the depth re-check
    case 11:
      scale(y(1), -1);
      break; // likely no pose in front
    case 12:
    case 13: {
      // mirrored views: c3 = 0, c0 = 0 exactly
      const shift = s[0]; // any value: a different problem per sample
      const pts =
        variant === 12
          ? [
              [-1, shift, 5],
              [1, shift, 5],
              [0, 3 + shift, 6],
            ]
          : [
              [-1, shift, 5],
              [0, 1 + shift, 6],
              [1, shift, 5],
            ];
      pts.forEach((p, i) => {
        x(i).set(p);
        const n = Math.sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
        y(i).set(p.map((v) => v / n));
      });
      break;
    }
  }
}

describe('hostile input', () => {
  it("gives the native solver's poses bit for bit and the same statuses (SIMD one at a time and batch, every lane position; baseline)", async () => {
    const ev = await initEval();
    const base = ev.generate('generic', 256, 4);
    // Each variant in each position of a group of four (two SIMD batch pairs), plus ragged tails.
    const samples: Float64Array[] = [];
    let next = 0;
    const take = () => base.slice(SAMPLE * (next % 256), SAMPLE * (next++ % 256) + SAMPLE);
    const variantOf: number[] = [];
    for (let v = 0; v < VARIANTS; ++v)
      for (let slot = 0; slot < 4; ++slot)
        for (let p = 0; p < 4; ++p) {
          const s = take();
          if (p === slot) spoil(s, v);
          samples.push(s);
          variantOf.push(p === slot ? v : -1);
        }
    for (let v = 0; v < VARIANTS; ++v) {
      // pairs of hostile problems of two kinds
      const a = take(),
        b = take();
      spoil(a, v);
      spoil(b, (v + 5) % VARIANTS);
      samples.push(a, b);
      variantOf.push(v, (v + 5) % VARIANTS);
    }
    const n = samples.length;
    const flat = new Float64Array(n * SAMPLE);
    for (const [i, s] of samples.entries()) flat.set(s, SAMPLE * i);
    const dir = tempDir();
    writeFileSync(path.join(dir, 'in.bin'), flat);
    runNative(['solve', '--input', path.join(dir, 'in.bin'), '--output', path.join(dir, 'out.bin')]);
    const native = readFloat64(path.join(dir, 'out.bin'));
    const PER = 1 + 4 * POSE_DOUBLES;
    expect(native.length).toBe(n * PER);

    const bearings = new Float64Array(9 * n),
      points = new Float64Array(9 * n);
    for (let i = 0; i < n; ++i) {
      bearings.set(samples[i].subarray(0, 9), 9 * i);
      points.set(samples[i].subarray(9, 18), 9 * i);
    }
    const statuses: Uint8Array[] = [];
    for (const [simd, scalar] of [
      [true, true],
      [true, false],
      [false, false],
    ] as const) {
      const lt = await init({ simd });
      const r = lt.solveP3PBatch(bearings, points, undefined, { scalar });
      let mismatched = 0;
      for (let i = 0; i < n; ++i) {
        let same = r.counts[i] === native[PER * i];
        for (let v = 0; same && v < r.counts[i] * POSE_DOUBLES; ++v)
          same = Object.is(r.poses[4 * POSE_DOUBLES * i + v], native[PER * i + 1 + v]);
        if (!same) ++mismatched;
      }
      expect(mismatched, `simd ${simd} scalar ${scalar}`).toBe(0);
      statuses.push(Uint8Array.from(r.status));
      lt.dispose();
    }
    expect(statuses[0]).toEqual(statuses[2]);
    expect(statuses[1]).toEqual(statuses[2]);
    // The variants do what they are for: 0-5 rejected, 6-10 and 12-13 solved (rescaled or exact
    // zeros), and the lanes saw each in every position.
    const seen = new Set<string>();
    for (let i = 0; i < n; ++i) {
      const v = variantOf[i];
      if (v < 0) continue;
      seen.add(`${v}:${i % 2}`);
      if (v <= 5) expect(statuses[2][i], `variant ${v}`).toBeGreaterThanOrEqual(2);
      else if (v !== 11) {
        expect(statuses[2][i], `variant ${v}`).toBe(0);
        expect(native[PER * i], `variant ${v}`).toBeGreaterThan(0);
      }
    }
    expect(seen.size).toBe(2 * VARIANTS);
  });
});

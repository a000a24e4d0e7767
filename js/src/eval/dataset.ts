// The dataset file format and the data generator's names.
import { describe, LambdaTwistError, requireType } from '../errors.js';

/** Datasets of the core's generator (see the README for each protocol). */
export type DatasetName = 'generic' | 'narrow' | 'near-degenerate' | 'wide-depth' | 'extreme-depth' | 'narrow-far';
export const DATASETS: readonly DatasetName[] = [
  'generic',
  'narrow',
  'near-degenerate',
  'wide-depth',
  'extreme-depth',
  'narrow-far',
];

/** float64 values per sample: y1 y2 y3, x1 x2 x3, R (row-major), t. */
export const SAMPLE_DOUBLES = 30;
export const SAMPLE_BYTES = SAMPLE_DOUBLES * 8;

export function datasetIndex(name: string): number {
  const i = DATASETS.indexOf(name as DatasetName);
  if (i < 0)
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `unknown dataset ${describe(name)} (expected ${DATASETS.join(', ')})`,
    );
  return i;
}

const littleEndianHost = new Uint8Array(new Float64Array([1]).buffer)[7] === 0x3f;

/** Samples to the file format's bytes (little-endian float64). */
export function samplesToBytes(samples: Float64Array): Uint8Array {
  requireType(samples, Float64Array, 'samples');
  if (samples.length % SAMPLE_DOUBLES !== 0) {
    throw new LambdaTwistError('WRONG_LENGTH', `${samples.length} values is not a multiple of ${SAMPLE_DOUBLES}`);
  }
  const bytes = new Uint8Array(samples.length * 8);
  if (littleEndianHost) {
    bytes.set(new Uint8Array(samples.buffer, samples.byteOffset, samples.byteLength));
  } else {
    const view = new DataView(bytes.buffer);
    for (let i = 0; i < samples.length; ++i) view.setFloat64(8 * i, samples[i], true);
  }
  return bytes;
}

/** The file format's bytes to samples; the length must be a multiple of 240 bytes. */
export function bytesToSamples(bytes: Uint8Array): Float64Array {
  requireType(bytes, Uint8Array, 'bytes');
  if (bytes.length % SAMPLE_BYTES !== 0) {
    throw new LambdaTwistError(
      'WRONG_LENGTH',
      `size ${bytes.length} bytes is not a multiple of ${SAMPLE_BYTES} (30 float64 per sample)`,
    );
  }
  const out = new Float64Array(bytes.length / 8);
  if (littleEndianHost) {
    new Uint8Array(out.buffer).set(bytes);
  } else {
    const view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    for (let i = 0; i < out.length; ++i) out[i] = view.getFloat64(8 * i, true);
  }
  return out;
}

/** The bearings and points of samples (9 values each per sample), ready for solveP3PBatch. */
export function samplesToProblems(samples: Float64Array): { n: number; bearings: Float64Array; points: Float64Array } {
  requireType(samples, Float64Array, 'samples');
  if (samples.length % SAMPLE_DOUBLES !== 0) {
    throw new LambdaTwistError('WRONG_LENGTH', `${samples.length} values is not a multiple of ${SAMPLE_DOUBLES}`);
  }
  const n = samples.length / SAMPLE_DOUBLES;
  const bearings = new Float64Array(9 * n);
  const points = new Float64Array(9 * n);
  for (let i = 0; i < n; ++i) {
    bearings.set(samples.subarray(SAMPLE_DOUBLES * i, SAMPLE_DOUBLES * i + 9), 9 * i);
    points.set(samples.subarray(SAMPLE_DOUBLES * i + 9, SAMPLE_DOUBLES * i + 18), 9 * i);
  }
  return { n, bearings, points };
}

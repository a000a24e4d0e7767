import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { afterAll, beforeAll, expect } from 'vitest';
import { init, type LambdaTwist, LambdaTwistError, type LambdaTwistErrorCode } from '../../dist/index.js';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
export const nativeTool = path.join(root, 'build', 'native', 'cpp', 'lambdatwist-native');
export const cli = path.join(root, 'dist', 'cli', 'cli.js');

export function tempDir(): string {
  return mkdtempSync(path.join(tmpdir(), 'lambdatwist-'));
}

export function runNative(args: string[]): string {
  return execFileSync(nativeTool, args, { encoding: 'utf8', maxBuffer: 1 << 28 });
}

export function runCli(args: string[]): string {
  return execFileSync(process.execPath, [cli, ...args], { encoding: 'utf8', maxBuffer: 1 << 28 });
}

export function readFloat64(file: string): Float64Array {
  const b = readFileSync(file);
  const out = new Float64Array(b.length / 8);
  new Uint8Array(out.buffer).set(b);
  return out;
}

/**
 * A SIMD and a baseline instance for the tests of the file (or describe block) this is called in:
 * made before them and handed to `set`, disposed of after them.
 */
export function simdAndBaseline(set: (simd: LambdaTwist, baseline: LambdaTwist) => void): void {
  let made: LambdaTwist[] = [];
  beforeAll(async () => {
    made = [await init(), await init({ simd: false })];
    set(made[0], made[1]);
  });
  afterAll(() => {
    for (const m of made) m.dispose();
  });
}

/** Asserts that fn throws a LambdaTwistError with this code. */
export function expectErrorCode(fn: () => unknown, code: string): void {
  try {
    fn();
  } catch (e) {
    expect(e).toBeInstanceOf(LambdaTwistError);
    expect((e as LambdaTwistError).code).toBe(code);
    return;
  }
  throw new Error(`expected LambdaTwistError ${code}`);
}

export type Outcome = 'ok' | LambdaTwistErrorCode;

/** Runs fn; returns 'ok' or the LambdaTwistError's code. Anything else thrown fails the test. */
export function outcome(fn: () => unknown): Outcome {
  try {
    fn();
    return 'ok';
  } catch (e) {
    if (!(e instanceof LambdaTwistError)) throw new Error(`not a LambdaTwistError: ${String(e)}`, { cause: e });
    return e.code;
  }
}

/**
 * The codes a call throws on malformed or unsolvable input (every call with points; those that
 * take a camera also INVALID_CAMERA).
 */
export const INPUT_ERROR_CODES: readonly LambdaTwistErrorCode[] = [
  'INVALID_ARGUMENT',
  'WRONG_LENGTH',
  'NON_FINITE',
  'TOO_FEW_POINTS',
  'DEGENERATE',
  'NO_MODEL',
];

/**
 * Runs fn: 'ok' once check has passed on its result, or the code of the LambdaTwistError it
 * threw, which must be one of `codes`. Anything else thrown fails the test.
 */
export function checkedOutcome<T>(fn: () => T, check: (r: T) => void, codes: ReadonlySet<string>): Outcome {
  let r: T | undefined;
  const got = outcome(() => {
    r = fn();
  });
  if (got !== 'ok') {
    expect(codes.has(got), got).toBe(true);
    return got;
  }
  check(r as T);
  return 'ok';
}

// A small seeded generator for test scenes (the benchmark has its own in the core): uniform in [0, 1).
export function rng(seed: number) {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x6d2b79f5) >>> 0;
    let t = s;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

/** The rotation matrix (row-major) of a unit quaternion (w, x, y, z). */
export function rotationOf(q: ArrayLike<number>): number[] {
  const [w, x, y, z] = [q[0], q[1], q[2], q[3]];
  return [
    1 - 2 * (y * y + z * z),
    2 * (x * y - w * z),
    2 * (x * z + w * y),
    2 * (x * y + w * z),
    1 - 2 * (x * x + z * z),
    2 * (y * z - w * x),
    2 * (x * z - w * y),
    2 * (y * z + w * x),
    1 - 2 * (x * x + y * y),
  ];
}

/** v scaled to unit length. */
export function unit(v: readonly number[]): number[] {
  const n = Math.hypot(...v);
  return v.map((x) => x / n);
}

/** The rotation matrix (row-major) by `angle` radians about a unit `axis` (Rodrigues' formula). */
export function axisAngle(axis: ArrayLike<number>, angle: number): number[] {
  const [x, y, z] = [axis[0], axis[1], axis[2]];
  const c = Math.cos(angle),
    s = Math.sin(angle),
    k = 1 - c;
  return [
    c + x * x * k,
    x * y * k - z * s,
    x * z * k + y * s,
    y * x * k + z * s,
    c + y * y * k,
    y * z * k - x * s,
    z * x * k - y * s,
    z * y * k + x * s,
    c + z * z * k,
  ];
}

// What the bench suites share: running a command of the CLI, lambdatwist bench with only the
// tables a test wants, an environment without the Python peers, the byte comparison of a scenario with lambdatwist-native's files, and
// the checks every bench command's arguments get.
import { type SpawnSyncReturns, spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { expect } from 'vitest';
import { cli, runNative, tempDir } from './helpers.js';

/** A row of a bench's JSON: its figures by name, and its solver, label and note. */
export type RowJson = Record<string, number | string | null | undefined> & {
  solver: string;
  name: string;
  note: string;
};

/** `lambdatwist <command> ...args` (its stdout and stderr as text), in env if given. */
export function runCommand(command: string, args: string[], env?: NodeJS.ProcessEnv): SpawnSyncReturns<string> {
  return spawnSync(process.execPath, [cli, command, ...args], {
    encoding: 'utf8',
    maxBuffer: 1 << 26,
    env: env ?? process.env,
  });
}

/** A runner of `lambdatwist <command> ...args`, as runCommand. */
export function benchCommand(command: string): (args: string[], env?: NodeJS.ProcessEnv) => SpawnSyncReturns<string> {
  return (args, env) => runCommand(command, args, env);
}

/** An environment in which the Python peers cannot start: no python3 on the PATH and no environment made yet. */
export function noPeersEnv(): NodeJS.ProcessEnv {
  const empty = path.join(tempDir(), 'bin');
  mkdirSync(empty);
  return { ...process.env, PATH: empty, LAMBDATWIST_PEERS_VENV: path.join(tempDir(), 'venv') };
}

/** The trial counts of lambdatwist bench's tables after the P3P ones: 0 (the default) skips one. */
export interface BenchTables {
  pnp?: number;
  slow?: number;
  marker?: number;
  track?: number;
  calib?: number;
}

/** lambdatwist bench's options for these tables (each unnamed one skipped). */
export function tableArgs(t: BenchTables): string[] {
  return [
    ...['--pnp-trials', String(t.pnp ?? 0)],
    ...(t.slow === undefined ? [] : ['--slow-trials', String(t.slow)]),
    ...['--marker-trials', String(t.marker ?? 0)],
    ...['--track-sequences', String(t.track ?? 0)],
    ...['--calib-problems', String(t.calib ?? 0)],
  ];
}

/**
 * lambdatwist bench --json --quiet into a new directory: a one-row P3P table (200 samples of the
 * generic dataset, unless `p3p` names other options) and the tables asked for. Asserts that it
 * exits 0; returns its JSON and the directory.
 */
export function runBenchJson(
  tables: BenchTables,
  p3p: string[] = ['--dataset', 'generic', '--samples', '200', '--repeat', '1', '--solvers', 'lt-wasm-simd-batch'],
): { result: ReturnType<typeof JSON.parse>; out: string } {
  const out = tempDir();
  const r = runCommand('bench', [...p3p, ...tableArgs(tables), '--json', '--out', out, '--quiet']);
  expect(r.status, r.stderr).toBe(0);
  return { result: JSON.parse(r.stdout), out };
}

/** A bench's file of its own in the --out directory, parsed. */
export function readJson(out: string, file: string): ReturnType<typeof JSON.parse> {
  return JSON.parse(readFileSync(path.join(out, file), 'utf8'));
}

/**
 * A table of lambdatwist bench in its --out directory: its report.html section (titled `title`)
 * after the P3P figures, with the bar chart `chart`, and bench-<key>.json equal to `json`, its
 * part of the bench's JSON.
 */
export function expectTableOutputs(out: string, key: string, title: string, chart: string, json: unknown): void {
  const html = readFileSync(path.join(out, 'report.html'), 'utf8');
  expect(html.indexOf(title)).toBeGreaterThan(html.indexOf('Fig. 2a'));
  expect(html).toContain(`bars('${chart}'`);
  expect(readJson(out, `bench-${key}.json`)).toEqual(json);
}

export function bytesOf(a: Float64Array): Uint8Array {
  return new Uint8Array(a.buffer, a.byteOffset, a.byteLength);
}

/** Runs lambdatwist-native with `args` and `--output <dir>/<name>`; asserts that it wrote `data`'s bytes. */
export function expectNativeFile(args: string[], dir: string, name: string, data: Float64Array, what: string): void {
  const file = path.join(dir, name);
  runNative([...args, '--output', file]);
  expect(Buffer.compare(readFileSync(file), Buffer.from(bytesOf(data))), what).toBe(0);
}

/** Each argument list makes `lambdatwist <command>` exit 2 with a message. */
export function expectBadArguments(command: string, lists: string[][]): void {
  for (const args of lists) {
    const r = runCommand(command, args);
    expect(r.status, args.join(' ')).toBe(2);
    expect(r.stderr).toMatch(/lambdatwist:/);
  }
}

/** R (row-major) times a rotation about the marker's x axis by deg. */
export function tiltedAboutX(R: ArrayLike<number>, deg: number): Float64Array {
  const a = (deg * Math.PI) / 180,
    c = Math.cos(a),
    s = Math.sin(a);
  const out = new Float64Array(9);
  for (let r = 0; r < 3; ++r) {
    out[3 * r] = R[3 * r];
    out[3 * r + 1] = R[3 * r + 1] * c + R[3 * r + 2] * s;
    out[3 * r + 2] = -R[3 * r + 1] * s + R[3 * r + 2] * c;
  }
  return out;
}

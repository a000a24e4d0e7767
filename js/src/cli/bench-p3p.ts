// lambdatwist bench: the paper's Tables 1 and 2 and Fig. 2 for lambdatwist (wasm, native) and
// its peers (opencv.js; OpenCV and PoseLib from PyPI), on the same samples, scored by the one
// scorer of the C++ core.
import { spawn, spawnSync, type ChildProcessWithoutNullStreams } from 'node:child_process';
import { createInterface } from 'node:readline';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { availableParallelism, homedir, tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { SAMPLE_DOUBLES, samplesToBytes, samplesToProblems, type DatasetName } from '../eval/dataset.js';
import { createBatchResult, init, POSE_DOUBLES, type LambdaTwist } from '../solver.js';
import { initEval, type Evaluation } from '../eval/evaluation.js';

const here = path.dirname(fileURLToPath(import.meta.url));
const packageRoot = path.resolve(here, '..', '..');
const PROBLEM_POSES = 4 * POSE_DOUBLES;
const WARMUP = 20_000;
// Fig. 2b times each solve alone; a sample of this many is enough for the distribution.
const PER_SAMPLE_TIMES = 20_000;

export const SOLVERS = [
  'lt-wasm-simd-single',
  'lt-wasm-simd-batch',
  'lt-wasm-simd-batch-scalar',
  'lt-wasm-baseline-single',
  'lt-wasm-baseline-batch',
  'lt-native',
  'lt-native-batch',
  'poselib-native',
  'opencvjs-ap3p',
  'opencvjs-p3p',
  'opencv-ap3p',
  'opencv-p3p',
  'poselib-p3p',
] as const;
export type SolverName = (typeof SOLVERS)[number];

const LABELS: Record<SolverName, string> = {
  'lt-wasm-simd-single': 'lambdatwist wasm SIMD, single',
  'lt-wasm-simd-batch': 'lambdatwist wasm SIMD, batch (2 lanes)',
  'lt-wasm-simd-batch-scalar': 'lambdatwist wasm SIMD module, scalar batch',
  'lt-wasm-baseline-single': 'lambdatwist wasm baseline, single',
  'lt-wasm-baseline-batch': 'lambdatwist wasm baseline, batch',
  'lt-native': 'lambdatwist native (C++)',
  'lt-native-batch': 'lambdatwist native (C++), SIMD batch',
  'poselib-native': 'PoseLib p3p (Ding), C++, same flags',
  'opencvjs-ap3p': 'opencv.js solvePnP AP3P (Ke), 4 pts',
  'opencvjs-p3p': 'opencv.js solvePnP P3P, 4 pts',
  'opencv-ap3p': 'OpenCV solveP3P AP3P (Ke), Python',
  'opencv-p3p': 'OpenCV solveP3P P3P (Ding), Python',
  'poselib-p3p': 'PoseLib p3p (Ding), Python',
};

export interface BenchOptions {
  /** Datasets with their sample counts, or an input file (then `datasets` holds one entry naming it). */
  datasets: { name: DatasetName; samples: number }[];
  input?: string;
  seed: number;
  repeat: number;
  solvers: SolverName[];
  /** Samples for the slow peers (opencv.js and the Python rows): the first ones of each set. */
  peerSamples: number | ((dataset: DatasetName) => number);
  /** Progress callback: (label, done, total). */
  progress?: (label: string, done: number, total: number) => void;
  /** Called with each row as it is finished. */
  onRow?: (row: BenchRow) => void;
}

export interface BenchRow {
  name: string;
  solver: SolverName;
  dataset: string;
  samples: number;
  mean_ns: number | null;
  median_ns: number | null;
  min_ns: number | null;
  max_ns: number | null;
  successes: number | null;
  failures: number | null;
  /** Samples with no pose within 1e-6 rad and 1e-6 of the scene's extent (the core's scale-free criterion). */
  scale_free_failures: number | null;
  unique: number | null;
  duplicates: number | null;
  invalid: number | null;
  mean_solutions: number | null;
  note: string;
  /** Fig. 2a: fraction of samples per log10(error) bin, ERROR_BINS, then failures. */
  error_hist?: number[];
  /** Fig. 2b: fraction of samples per log10(ns) bin, TIME_BINS. */
  time_hist?: number[];
  /** Failures among the samples the slow peers ran on (lambdatwist rows, when those are fewer). */
  failures_on_peer_samples?: { samples: number; failures: number };
  /** Per-sample errors (internal: dropped from the output). */
  errors?: Float64Array;
}

export interface BenchResult {
  seed: number;
  repeat: number;
  machine: { node: string; platform: string; cpu: string };
  versions: Record<string, string>;
  rows: BenchRow[];
}

export const ERROR_BINS = { from: -18, to: -6, step: 0.25 };
export const TIME_BINS = { from: 1.5, to: 5.5, step: 0.05 };

function histogram(values: ArrayLike<number>, bins: { from: number; to: number; step: number }, withFailures: boolean) {
  const n = Math.round((bins.to - bins.from) / bins.step);
  const h = new Array(n + (withFailures ? 1 : 0)).fill(0);
  for (let i = 0; i < values.length; ++i) {
    const v = values[i];
    if (withFailures && !(v <= 1e-6)) {
      h[n] += 1;
      continue;
    }
    const l = v > 0 ? Math.log10(v) : bins.from;
    const b = Math.min(n - 1, Math.max(0, Math.floor((l - bins.from) / bins.step)));
    h[b] += 1;
  }
  return h.map((c) => c / Math.max(1, values.length));
}

function passStats(passes: number[]) {
  const sorted = [...passes].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return {
    mean_ns: passes.reduce((a, b) => a + b, 0) / passes.length,
    median_ns: sorted.length % 2 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]),
    min_ns: sorted[0],
    max_ns: sorted[sorted.length - 1],
  };
}

function emptyRow(solver: SolverName, dataset: string, samples: number, note: string): BenchRow {
  return {
    name: LABELS[solver],
    solver,
    dataset,
    samples,
    mean_ns: null,
    median_ns: null,
    min_ns: null,
    max_ns: null,
    successes: null,
    failures: null,
    scale_free_failures: null,
    unique: null,
    duplicates: null,
    invalid: null,
    mean_solutions: null,
    note,
  };
}

/**
 * Scores poses (76 values per sample, up to 4 per sample, R and t read) with the core's scorer,
 * after the paper's post-processing: invalid poses (lambda <= 0, not in SO(3) to 1e-6, NaN)
 * are counted and removed before the error is taken.
 */
export function scorePoses(ev: Evaluation, samples: Float64Array, poses: Float64Array, counts: Uint8Array) {
  const run = ev.createAccuracyRun();
  try {
    run.addPoses(samples, poses, counts);
    return { report: run.report(), errors: run.errors() };
  } finally {
    run.dispose();
  }
}

// Scores poses (76 per sample) with the core's scorer and fills a row.
function scoredRow(
  ev: Evaluation,
  solver: SolverName,
  dataset: string,
  samples: Float64Array,
  poses: Float64Array,
  counts: Uint8Array,
  passes: number[],
  note: string,
  times?: ArrayLike<number>,
): BenchRow {
  const { report: r, errors } = scorePoses(ev, samples, poses, counts);
  const row: BenchRow = {
    ...emptyRow(solver, dataset, r.samples, note),
    ...(passes.length ? passStats(passes) : {}),
    successes: r.successes,
    failures: r.failures,
    scale_free_failures: r.scale_free_failures,
    unique: r.unique,
    duplicates: r.duplicates,
    invalid: r.invalid,
    mean_solutions: r.mean_solutions,
  };
  row.error_hist = histogram(errors, ERROR_BINS, true);
  row.errors = errors;
  if (times) row.time_hist = histogram(times, TIME_BINS, false);
  return row;
}

/**
 * One row of the table, run in three steps so that the bench can interleave the timed passes of
 * every row (pass 1 of each, then pass 2, ...): a machine whose load changes then slows every
 * row alike. `pass` times one pass (ns per solve); `finish` collects the poses untimed, scores
 * them and builds the row(s) from the passes.
 */
interface RowJob {
  label: string;
  pass(): number | Promise<number>;
  finish(passes: number[]): BenchRow[] | Promise<BenchRow[]>;
}

function lambdatwistJobs(
  ev: Evaluation,
  lt: LambdaTwist,
  simd: boolean,
  want: (s: SolverName) => boolean,
  dataset: string,
  samples: Float64Array,
): RowJob[] {
  const jobs: RowJob[] = [];
  const { n, bearings, points } = samplesToProblems(samples);
  const tag = simd ? 'simd' : 'baseline';
  const singleName = `lt-wasm-${tag}-single` as SolverName;
  const batchName = `lt-wasm-${tag}-batch` as SolverName;
  if (want(singleName)) {
    const out = new Float64Array(PROBLEM_POSES);
    // One untimed warm-up pass, so that every timed pass runs optimised code.
    for (let i = 0; i < Math.min(n, WARMUP); ++i) {
      lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
    }
    jobs.push({
      label: `${dataset}: ${LABELS[singleName]}`,
      pass() {
        const t0 = performance.now();
        for (let i = 0; i < n; ++i)
          lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
        return ((performance.now() - t0) * 1e6) / n;
      },
      finish(passes) {
        // The poses for scoring, and the first samples' times (Fig. 2b) around the call alone,
        // from one pass (as the peers' rows).
        const poses = new Float64Array(PROBLEM_POSES * n);
        const counts = new Uint8Array(n);
        const times = new Float64Array(Math.min(n, PER_SAMPLE_TIMES));
        for (let i = 0; i < n; ++i) {
          const t0 = i < times.length ? process.hrtime.bigint() : 0n;
          const c = lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
          if (i < times.length) times[i] = Number(process.hrtime.bigint() - t0);
          counts[i] = c;
          poses.set(out.subarray(0, c * POSE_DOUBLES), PROBLEM_POSES * i);
        }
        return [
          scoredRow(
            ev,
            singleName,
            dataset,
            samples,
            poses,
            counts,
            passes,
            'solveP3PInto per problem, from JS',
            times,
          ),
        ];
      },
    });
  }
  const batches: [SolverName, boolean][] = [[batchName, false]];
  if (simd) batches.push(['lt-wasm-simd-batch-scalar', true]);
  for (const [name, scalar] of batches) {
    if (!want(name)) continue;
    const chunk = 10_000;
    const result = createBatchResult(chunk);
    const options = { scalar };
    lt.solveP3PBatch(
      bearings.subarray(0, 9 * Math.min(n, chunk)),
      points.subarray(0, 9 * Math.min(n, chunk)),
      result,
      options,
    ); // warm-up
    const how = scalar ? 'one problem at a time' : simd ? 'two problems per SIMD vector' : 'scalar loop (no SIMD)';
    jobs.push({
      label: `${dataset}: ${LABELS[name]}`,
      pass() {
        const t0 = performance.now();
        for (let i = 0; i < n; i += chunk) {
          const m = Math.min(chunk, n - i);
          lt.solveP3PBatch(bearings.subarray(9 * i, 9 * (i + m)), points.subarray(9 * i, 9 * (i + m)), result, options);
        }
        return ((performance.now() - t0) * 1e6) / n;
      },
      finish(passes) {
        const poses = new Float64Array(PROBLEM_POSES * n);
        const counts = new Uint8Array(n);
        for (let i = 0; i < n; i += chunk) {
          // untimed: collect the poses for scoring
          const m = Math.min(chunk, n - i);
          lt.solveP3PBatch(bearings.subarray(9 * i, 9 * (i + m)), points.subarray(9 * i, 9 * (i + m)), result, options);
          poses.set(result.poses.subarray(0, PROBLEM_POSES * m), PROBLEM_POSES * i);
          counts.set(result.counts.subarray(0, m), i);
        }
        return [
          scoredRow(ev, name, dataset, samples, poses, counts, passes, `solveP3PBatch, ${chunk} per call, ${how}`),
        ];
      },
    });
  }
  return jobs;
}

// A row that could not run: no passes, its reason as the note.
function emptyJob(solver: SolverName, dataset: string, n: number, note: string): RowJob {
  return {
    label: `${dataset}: ${LABELS[solver]}`,
    pass: () => NaN,
    finish: () => [emptyRow(solver, dataset, n, note)],
  };
}

// A tool of the native build: the environment variable's path if set, else the build's.
function builtTool(fromEnv: string | undefined, name: string): string | null {
  const candidates = [fromEnv, path.join(packageRoot, 'build', 'native', 'cpp', name)].filter((p): p is string => !!p);
  return candidates.find((p) => existsSync(p)) ?? null;
}

export function nativeTool(): string | null {
  return builtTool(process.env.LAMBDATWIST_NATIVE, 'lambdatwist-native');
}

// lambdatwist-peers: PoseLib's P3P compiled beside the core (cpp/CMakeLists.txt), where a PoseLib
// tree was found at build time. Where it was not, the row says how to add it.
export const POSELIB_ABSENT =
  'not built: no PoseLib source tree (github.com/PoseLib/PoseLib, BSD-3) at configure time; to add this row: ' +
  'cmake -S . -B build/native -DPOSELIB_DIR=<PoseLib checkout> && npm run build:native';
export function peersTool(): string | null {
  return builtTool(process.env.LAMBDATWIST_PEERS, 'lambdatwist-peers');
}

export function readF64(file: string): Float64Array {
  const b = readFileSync(file);
  const out = new Float64Array(b.length / 8);
  new Uint8Array(out.buffer).set(b);
  return out;
}

/**
 * A child process that answers one JSON object per line on stdout (the --serve modes of
 * bench/peers.py and bench/pnp_peers.py). `next` is the next object, or throws with the last
 * line of its stderr once it has exited.
 */
export class JsonLineProcess {
  private readonly child: ChildProcessWithoutNullStreams;
  private readonly lines: AsyncIterator<string>;
  private stderr = '';
  // How the process ended (after its stderr is read to the end: its last line says why).
  private readonly closed: Promise<string>;

  constructor(
    command: string,
    args: string[],
    private readonly name: string,
  ) {
    this.child = spawn(command, args, { stdio: ['pipe', 'pipe', 'pipe'] });
    this.child.stderr.on('data', (d) => {
      this.stderr += d;
    });
    this.closed = new Promise((resolve) => {
      this.child.on('error', (e) => resolve(e.message));
      this.child.on('close', (code, signal) => resolve(signal ? `killed by ${signal}` : `exit ${code}`));
    });
    this.lines = createInterface({ input: this.child.stdout })[Symbol.asyncIterator]();
  }

  async next<T = Record<string, unknown>>(): Promise<T> {
    const r = await this.lines.next();
    if (r.done) {
      const how = await this.closed;
      throw new Error(`${this.name} failed (${how}): ${this.stderr.trim().split('\n').slice(-1)[0]}`);
    }
    return JSON.parse(r.value) as T;
  }

  send(line: string): void {
    this.child.stdin.write(`${line}\n`);
  }

  /** Sends a last line and closes the process's stdin. */
  end(line: string): void {
    this.child.stdin.end(`${line}\n`);
  }
}

// A `solve` output file (lambdatwist-native's layout: per problem the count, then 4 poses).
function readSolveFile(file: string, n: number): { poses: Float64Array; counts: Uint8Array } {
  const raw = readF64(file);
  const per = 1 + PROBLEM_POSES;
  const poses = new Float64Array(PROBLEM_POSES * n);
  const counts = new Uint8Array(n);
  for (let i = 0; i < n; ++i) {
    counts[i] = raw[per * i];
    poses.set(raw.subarray(per * i + 1, per * (i + 1)), PROBLEM_POSES * i);
  }
  return { poses, counts };
}

function nativeJob(
  ev: Evaluation,
  solver: 'lt-native' | 'lt-native-batch',
  dataset: string,
  samples: Float64Array,
  file: string,
  work: string,
): RowJob {
  const tool = nativeTool();
  const n = samples.length / SAMPLE_DOUBLES;
  if (!tool) return emptyJob(solver, dataset, n, 'not built (npm run build:native)');
  const pathArgs = ['--path', solver === 'lt-native' ? 'single' : 'batch'];
  let isa = '?';
  let failure = '';
  return {
    label: `${dataset}: ${LABELS[solver]}`,
    pass() {
      // one timed pass of the native tool on the same file
      const b = spawnSync(tool, ['bench', '--input', file, '--repeat', '1', '--json', ...pathArgs], {
        encoding: 'utf8',
      });
      if (b.status !== 0) {
        failure = `bench failed: ${b.stderr.trim()}`;
        return NaN;
      }
      const t = JSON.parse(b.stdout);
      isa = t.isa ?? isa;
      return t.median_ns;
    },
    finish(passes) {
      if (failure) return [emptyRow(solver, dataset, n, failure)];
      const out = path.join(work, 'native.poses');
      const s = spawnSync(tool, ['solve', '--input', file, '--output', out, ...pathArgs], { encoding: 'utf8' });
      if (s.status !== 0) return [emptyRow(solver, dataset, n, `solve failed: ${s.stderr.trim()}`)];
      const { poses, counts } = readSolveFile(out, n);
      const how = solver === 'lt-native' ? 'p3p() per problem' : `p3p_batch (${isa})`;
      return [
        scoredRow(
          ev,
          solver,
          dataset,
          samples,
          poses,
          counts,
          passes,
          `lambdatwist-native bench on the same file, one pass per round, ${how}`,
        ),
      ];
    },
  };
}

// PoseLib's Ding et al. natively: its poses through the core's scorer, its time from passes
// interleaved with lambdatwist's p3p() on the same file (one of each per round; the ratio of the
// medians in the note).
function poselibNativeJob(ev: Evaluation, dataset: string, samples: Float64Array, file: string, work: string): RowJob {
  const tool = peersTool();
  const n = samples.length / SAMPLE_DOUBLES;
  if (!tool) {
    return emptyJob('poselib-native', dataset, n, POSELIB_ABSENT);
  }
  const ours: number[] = [];
  let failure = '';
  return {
    label: `${dataset}: ${LABELS['poselib-native']}`,
    pass() {
      const b = spawnSync(tool, ['bench', '--input', file, '--passes', '1', '--json'], { encoding: 'utf8' });
      if (b.status !== 0) {
        failure = `bench failed: ${b.stderr.trim()}`;
        return NaN;
      }
      const t = JSON.parse(b.stdout);
      ours.push(t.lambdatwist_median_ns);
      return t.poselib_median_ns;
    },
    finish(passes) {
      if (failure) return [emptyRow('poselib-native', dataset, n, failure)];
      const out = path.join(work, 'poselib.poses');
      const s = spawnSync(tool, ['solve', '--input', file, '--output', out], { encoding: 'utf8' });
      if (s.status !== 0) return [emptyRow('poselib-native', dataset, n, `solve failed: ${s.stderr.trim()}`)];
      const { poses, counts } = readSolveFile(out, n);
      const theirs = passStats(passes).median_ns;
      const mine = passStats(ours).median_ns;
      const note =
        `lambdatwist-peers, ${passes.length} rounds of one PoseLib and one lambdatwist p3p() pass: ` +
        `median ${theirs.toFixed(1)} vs ${mine.toFixed(1)} ns, ratio lambdatwist/PoseLib ${(mine / theirs).toFixed(3)}`;
      return [scoredRow(ev, 'poselib-native', dataset, samples, poses, counts, passes, note)];
    },
  };
}

export interface OpenCv {
  Mat: new () => { delete(): void; data64F: Float64Array };
  matFromArray(rows: number, cols: number, type: number, data: ArrayLike<number>): { delete(): void };
  solvePnP(
    obj: unknown,
    img: unknown,
    K: unknown,
    dist: unknown,
    rvec: unknown,
    tvec: unknown,
    guess: boolean,
    flags: number,
  ): boolean;
  Rodrigues(src: unknown, dst: unknown): void;
  CV_64F: number;
  SOLVEPNP_AP3P: number;
  SOLVEPNP_P3P: number;
  SOLVEPNP_EPNP: number;
  USAC_DEFAULT?: number;
  solvePnPRansac(
    obj: unknown,
    img: unknown,
    K: unknown,
    dist: unknown,
    rvec: unknown,
    tvec: unknown,
    guess: boolean,
    iterations: number,
    threshold: number,
    confidence: number,
    inliers: unknown,
    flags: number,
  ): boolean;
}

export async function loadOpenCv(): Promise<OpenCv | string> {
  try {
    const name = '@techstark/opencv-js';
    const mod = (await import(/* @vite-ignore */ name)) as { default?: unknown };
    let cv = (mod.default ?? mod) as OpenCv & { onRuntimeInitialized?: () => void; then?: unknown };
    if (cv instanceof Promise) cv = await cv;
    else if (typeof cv.solvePnP !== 'function') {
      await new Promise<void>((resolve) => {
        cv.onRuntimeInitialized = resolve;
      });
    }
    return cv;
  } catch (e) {
    return `not installed (npm install -D @techstark/opencv-js): ${(e as Error).message.split('\n')[0]}`;
  }
}

function opencvJsJob(
  ev: Evaluation,
  cv: OpenCv,
  solver: 'opencvjs-ap3p' | 'opencvjs-p3p',
  dataset: DatasetName | 'input',
  label: string,
  samples: Float64Array,
  seed: number,
): RowJob {
  const n = samples.length / SAMPLE_DOUBLES;
  // The fourth point, from the same pose and protocol (generic's for an input file).
  const fourth = ev.fourthPoints(dataset === 'input' ? 'generic' : dataset, seed, samples);
  const flag = solver === 'opencvjs-ap3p' ? cv.SOLVEPNP_AP3P : cv.SOLVEPNP_P3P;
  const K = cv.matFromArray(3, 3, cv.CV_64F, [1, 0, 0, 0, 1, 0, 0, 0, 1]);
  const dist = cv.matFromArray(4, 1, cv.CV_64F, [0, 0, 0, 0]);
  const poses = new Float64Array(PROBLEM_POSES * n);
  const counts = new Uint8Array(n);
  const objData = new Float64Array(12);
  const imgData = new Float64Array(8);
  let failedCalls = 0;
  // keep: store the pose for scoring; timed: return the ns of the call without that store (the
  // per-sample times, Fig. 2b, come from the pass that keeps the poses: one pass fewer).
  const solveOne = (i: number, keep: boolean, timed = false): number => {
    const t0 = timed ? process.hrtime.bigint() : 0n;
    for (let p = 0; p < 4; ++p) {
      const y = p < 3 ? samples.subarray(30 * i + 3 * p, 30 * i + 3 * p + 3) : fourth.subarray(6 * i, 6 * i + 3);
      const x =
        p < 3 ? samples.subarray(30 * i + 9 + 3 * p, 30 * i + 12 + 3 * p) : fourth.subarray(6 * i + 3, 6 * i + 6);
      objData[3 * p] = x[0];
      objData[3 * p + 1] = x[1];
      objData[3 * p + 2] = x[2];
      imgData[2 * p] = y[0] / y[2];
      imgData[2 * p + 1] = y[1] / y[2];
    }
    // The Mat handling a JS user writes: build, solve, convert, read, delete.
    const obj = cv.matFromArray(4, 3, cv.CV_64F, objData);
    const img = cv.matFromArray(4, 2, cv.CV_64F, imgData);
    const rvec = new cv.Mat();
    const tvec = new cv.Mat();
    const R = new cv.Mat();
    let ok = false;
    try {
      ok = cv.solvePnP(obj, img, K, dist, rvec, tvec, false, flag);
      if (ok) cv.Rodrigues(rvec, R);
    } catch {
      ok = false;
    }
    let kept = 0n;
    if (keep) {
      const k0 = timed ? process.hrtime.bigint() : 0n;
      if (ok) {
        poses.set(R.data64F.subarray(0, 9), PROBLEM_POSES * i);
        poses.set(tvec.data64F.subarray(0, 3), PROBLEM_POSES * i + 9);
        counts[i] = 1;
      } else {
        ++failedCalls;
      }
      if (timed) kept = process.hrtime.bigint() - k0;
    }
    obj.delete();
    img.delete();
    rvec.delete();
    tvec.delete();
    R.delete();
    return timed ? Number(process.hrtime.bigint() - t0 - kept) : 0;
  };
  for (let i = 0; i < Math.min(n, WARMUP / 10); ++i) solveOne(i, false); // warm-up
  return {
    label: `${label}: ${LABELS[solver]}`,
    pass() {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i) solveOne(i, false);
      return ((performance.now() - t0) * 1e6) / n;
    },
    finish(passes) {
      const times = new Float64Array(Math.min(n, PER_SAMPLE_TIMES));
      for (let i = 0; i < n; ++i) {
        // the poses for scoring, and the first samples' times
        const ns = solveOne(i, true, i < times.length);
        if (i < times.length) times[i] = ns;
      }
      K.delete();
      dist.delete();
      const note = `one pose from 4 points; R by Rodrigues (costs a few failures near 180 deg); times include Mat handling${failedCalls ? `; ${failedCalls} calls returned no pose` : ''}`;
      return [scoredRow(ev, solver, label, samples, poses, counts, passes, note, times)];
    },
  };
}

export const PEER_REQUIREMENTS = ['opencv-python-headless==5.1.0.95', 'poselib==2.0.5', 'numpy'];

function venvDir(): string {
  if (process.env.LAMBDATWIST_PEERS_VENV) return process.env.LAMBDATWIST_PEERS_VENV;
  if (existsSync(path.join(packageRoot, 'CMakeLists.txt'))) return path.join(packageRoot, 'build', 'peers-venv');
  return path.join(homedir(), '.cache', 'lambdatwist', 'peers-venv');
}

// Creates the virtual environment on first use; returns its python, or why it cannot. Several
// processes may ask at once (npm test runs two test files at a time): the first takes a lock
// (a directory beside the venv: mkdir is atomic) and builds it, the others wait for the lock to
// go, then find the finished venv.
export function peerPython(progress: BenchOptions['progress']): { python: string } | { error: string } {
  const dir = venvDir();
  const python = path.join(dir, 'bin', 'python');
  const marker = path.join(dir, 'lambdatwist-peers.txt');
  const ready = () => existsSync(marker) && readFileSync(marker, 'utf8') === PEER_REQUIREMENTS.join('\n');
  if (ready()) return { python };
  const lock = `${dir}.lock`;
  mkdirSync(path.dirname(dir), { recursive: true });
  const sleeper = new Int32Array(new SharedArrayBuffer(4));
  for (;;) {
    try {
      mkdirSync(lock);
      break;
    } catch {
      // A lock older than 15 min is left by a process that died: take it over.
      const age = existsSync(lock) ? Date.now() - statSync(lock).mtimeMs : 0;
      if (age > 15 * 60_000) rmSync(lock, { recursive: true, force: true });
      else Atomics.wait(sleeper, 0, 0, 250);
    }
  }
  try {
    if (ready()) return { python };
    return createPeerVenv(dir, python, marker, progress);
  } finally {
    rmSync(lock, { recursive: true, force: true });
  }
}

// pip 22.3 and later installs into another interpreter's environment (--python): then the venv
// is made without a pip of its own, whose install (ensurepip) took ~5 of the ~11 CPU-seconds here.
function hostPipTakesPython(): boolean {
  const v = spawnSync('python3', ['-m', 'pip', '--version'], { encoding: 'utf8' });
  const m = v.status === 0 ? /^pip (\d+)\.(\d+)/.exec(v.stdout) : null;
  return m !== null && (Number(m[1]) > 22 || (Number(m[1]) === 22 && Number(m[2]) >= 3));
}

function createPeerVenv(
  dir: string,
  python: string,
  marker: string,
  progress: BenchOptions['progress'],
): { python: string } | { error: string } {
  progress?.('creating the Python peers environment', 0, 1);
  const hostPip = hostPipTakesPython();
  const sys = spawnSync('python3', ['-m', 'venv', ...(hostPip ? ['--without-pip'] : []), dir], { encoding: 'utf8' });
  if (sys.status !== 0)
    return {
      error: `python3 -m venv failed (apt-get install python3-venv): ${(sys.stderr || String(sys.error)).trim()}`,
    };
  const install = ['install', '--quiet', '--disable-pip-version-check', ...PEER_REQUIREMENTS];
  const pip = hostPip
    ? spawnSync('python3', ['-m', 'pip', '--python', python, ...install], { encoding: 'utf8' })
    : spawnSync(python, ['-m', 'pip', ...install], { encoding: 'utf8' });
  if (pip.status !== 0)
    return {
      error: `pip install ${PEER_REQUIREMENTS.join(' ')} failed (PyPI unreachable?): ${pip.stderr.trim().split('\n').slice(-1)[0]}`,
    };
  writeFileSync(marker, PEER_REQUIREMENTS.join('\n'));
  progress?.('creating the Python peers environment', 1, 1);
  return { python };
}

// The Python peers in one process (bench/peers.py --serve), one timed pass of each per round
// on request, so that their passes interleave with the other rows'.
async function pythonJob(
  ev: Evaluation,
  peers: SolverName[],
  dataset: string,
  samples: Float64Array,
  file: string,
  work: string,
  versions: Record<string, string>,
  progress: BenchOptions['progress'],
): Promise<RowJob> {
  const n = samples.length / SAMPLE_DOUBLES;
  const failAll = (why: string): RowJob => ({
    label: `${dataset}: Python peers`,
    pass: () => NaN,
    finish: () => peers.map((p) => emptyRow(p, dataset, n, why)),
  });
  const env = peerPython(progress);
  if ('error' in env) return failAll(env.error);
  const peer = new JsonLineProcess(
    env.python,
    [
      path.join(packageRoot, 'bench', 'peers.py'),
      '--input',
      file,
      '--out-prefix',
      path.join(work, 'peer'),
      '--solvers',
      peers.join(','),
      '--limit',
      String(n),
      '--serve',
    ],
    'peers.py',
  );
  try {
    await peer.next(); // ready
  } catch (e) {
    return failAll((e as Error).message);
  }
  const perPass = new Map<string, number[]>(peers.map((p) => [p, []]));
  return {
    label: `${dataset}: Python peers`,
    async pass() {
      peer.send('pass');
      // A peer process that died shows in finish(), as every row's note.
      const r = await peer.next<{ pass_ns: Record<string, number> }>().catch(() => ({ pass_ns: {} }));
      for (const [k, v] of Object.entries(r.pass_ns)) perPass.get(k)?.push(v);
      return NaN; // the row's passes are kept per peer
    },
    async finish() {
      peer.end('finish');
      let out: { versions: Record<string, string>; peers: { name: SolverName; error?: string; prefix?: string }[] };
      try {
        out = await peer.next();
      } catch (e) {
        return peers.map((p) => emptyRow(p, dataset, n, (e as Error).message));
      }
      Object.assign(versions, out.versions);
      return out.peers.map((p) => {
        if (p.error || !p.prefix) return emptyRow(p.name, dataset, n, p.error ?? 'no output');
        const poses = readF64(`${p.prefix}.poses`);
        const counts = new Uint8Array(readFileSync(`${p.prefix}.counts`));
        const times = readF64(`${p.prefix}.times`);
        const note = p.name.startsWith('opencv')
          ? 'times include the Python binding; R by Rodrigues (costs a few failures near 180 deg)'
          : 'times include the Python binding';
        return scoredRow(ev, p.name, dataset, samples, poses, counts, perPass.get(p.name) ?? [], note, times);
      });
    },
  };
}

/** Node, platform and CPU model of this machine (for the bench's outputs). */
export function machineInfo() {
  const cpu = existsSync('/proc/cpuinfo')
    ? (/model name\s*:\s*(.*)/.exec(readFileSync('/proc/cpuinfo', 'utf8'))?.[1] ?? '')
    : '';
  return { node: process.version, platform: `${process.platform}-${process.arch}`, cpu, cores: availableParallelism() };
}

export async function runBench(
  options: BenchOptions,
  getSamples: (dataset: DatasetName, n: number) => Float64Array,
): Promise<BenchResult> {
  const lt = await init({ simd: true });
  const base = await init({ simd: false });
  const ev = await initEval();
  const want = (s: SolverName) => options.solvers.includes(s);
  const versions: Record<string, string> = {
    lambdatwist: JSON.parse(readFileSync(path.join(packageRoot, 'package.json'), 'utf8')).version,
  };
  const { cores: _cores, ...machine } = machineInfo();
  const result: BenchResult = { seed: options.seed, repeat: options.repeat, versions, rows: [], machine };
  const cvWanted = want('opencvjs-ap3p') || want('opencvjs-p3p');
  const cv = cvWanted ? await loadOpenCv() : 'not requested';
  const work = mkdtempSync(path.join(tmpdir(), 'lambdatwist-bench-'));
  try {
    for (const { name, samples: count } of options.datasets) {
      const samples = getSamples(name, count);
      const label = options.input ? 'input' : name;
      const n = samples.length / SAMPLE_DOUBLES;
      const file = path.join(work, `${label}.bin`);
      writeFileSync(file, samplesToBytes(samples));
      const cap = typeof options.peerSamples === 'function' ? options.peerSamples(name) : options.peerSamples;
      const peerN = Math.min(n, cap);
      const peerSamples = samples.subarray(0, peerN * SAMPLE_DOUBLES);
      const peerFile = path.join(work, `${label}.peers.bin`);
      writeFileSync(peerFile, samplesToBytes(peerSamples));

      const progress = options.progress;
      const ds = options.input ? `input ${path.basename(options.input)}` : name;
      const jobs: RowJob[] = [
        ...lambdatwistJobs(ev, lt, true, want, ds, samples),
        ...lambdatwistJobs(ev, base, false, want, ds, samples),
      ];
      for (const s of ['lt-native', 'lt-native-batch'] as const)
        if (want(s)) jobs.push(nativeJob(ev, s, ds, samples, file, work));
      if (want('poselib-native')) jobs.push(poselibNativeJob(ev, ds, samples, file, work));
      for (const s of ['opencvjs-ap3p', 'opencvjs-p3p'] as const) {
        if (!want(s)) continue;
        jobs.push(
          typeof cv === 'string'
            ? emptyJob(s, ds, peerN, cv)
            : opencvJsJob(ev, cv, s, options.input ? 'input' : name, ds, peerSamples, options.seed),
        );
      }
      const py = (['opencv-ap3p', 'opencv-p3p', 'poselib-p3p'] as const).filter(want);
      if (py.length) jobs.push(await pythonJob(ev, [...py], ds, peerSamples, peerFile, work, versions, progress));
      // Pass k of every row, then pass k + 1: a change in the machine's load hits every row alike.
      const passes = jobs.map(() => [] as number[]);
      for (let k = 0; k < options.repeat; ++k) {
        for (let j = 0; j < jobs.length; ++j) {
          progress?.(
            `${jobs[j].label} (pass ${k + 1} of ${options.repeat})`,
            k * jobs.length + j,
            options.repeat * jobs.length,
          );
          passes[j].push(await jobs[j].pass());
        }
      }
      for (let j = 0; j < jobs.length; ++j) {
        const rows = await jobs[j].finish(passes[j]);
        result.rows.push(...rows);
        for (const row of rows) options.onRow?.(row);
      }
      // The peers' failure counts are over their (first) samples: give ours over the same ones.
      for (const row of result.rows) {
        if (row.dataset !== ds || !row.errors) continue;
        if (row.samples > peerN && peerN > 0) {
          let f = 0;
          for (let i = 0; i < peerN; ++i) f += row.errors[i] <= 1e-6 ? 0 : 1;
          row.failures_on_peer_samples = { samples: peerN, failures: f };
        }
        delete row.errors;
      }
    }
    if (typeof cv !== 'string') {
      try {
        const req = createRequire(import.meta.url);
        versions['opencv.js'] = JSON.parse(
          readFileSync(req.resolve('@techstark/opencv-js/package.json'), 'utf8'),
        ).version;
      } catch {
        // the version is informative only
      }
    }
  } finally {
    rmSync(work, { recursive: true, force: true });
    lt.dispose();
    base.dispose();
    ev.dispose();
  }
  return result;
}

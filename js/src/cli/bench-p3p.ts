// lambdatwist bench: the paper's Tables 1 and 2 and Fig. 2 for lambdatwist (wasm, native) and
// its peers (opencv.js; OpenCV and PoseLib from PyPI), on the same samples, scored by the one
// scorer of the C++ core. A group of the harness is a dataset; a round is one timed pass of
// every row over all its samples.
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { SAMPLE_DOUBLES, samplesToBytes, samplesToProblems, type DatasetName } from '../eval/dataset.js';
import { initEval, type Evaluation } from '../eval/evaluation.js';
import { createBatchResult, init, POSE_DOUBLES, type LambdaTwist } from '../solver.js';
import { esc, htmlTable, num, textTable, versionsText, type Column } from './harness/format.js';
import { noJob, passJob, runGroups, warmUp, type BenchProgress, type Job } from './harness/harness.js';
import { NATIVE_ABSENT, nativeTool, peersTool, POSELIB_ABSENT, readF64, runTool } from './harness/native.js';
import { cameraMats, deleteMats, type OpenCv } from './harness/opencvjs.js';
import { JsonLineProcess, peerPython } from './harness/python.js';
import { BenchSession } from './harness/session.js';
import { binLabels, histogram, passStats } from './harness/stats.js';

const PROBLEM_POSES = 4 * POSE_DOUBLES;
// Untimed solves before the timed passes (the opencv.js rows a tenth of them).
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
const PYTHON_PEERS = ['opencv-ap3p', 'opencv-p3p', 'poselib-p3p'] as const;

export interface BenchOptions {
  /** Datasets with their sample counts, or an input file (then `datasets` holds one entry naming it). */
  datasets: { name: DatasetName; samples: number }[];
  input?: string;
  seed: number;
  repeat: number;
  solvers: SolverName[];
  /** Samples for the slow peers (opencv.js and the Python rows): the first ones of each set. */
  peerSamples: number | ((dataset: DatasetName) => number);
  progress?: BenchProgress;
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
}

export interface BenchResult {
  seed: number;
  repeat: number;
  versions: Record<string, string>;
  rows: BenchRow[];
  machine: { node: string; platform: string; cpu: string };
}

export const ERROR_BINS = { from: -18, to: -6, step: 0.25 };
export const TIME_BINS = { from: 1.5, to: 5.5, step: 0.05 };
// The paper's criterion: a sample fails when no pose is within this error (Table 1, Fig. 2a).
const FAILURE = 1e-6;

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

/** What every row of one dataset shares: the samples, their file, and the slow peers' first ones. */
interface Dataset {
  ev: Evaluation;
  /** The dataset's name in the rows (or "input FILE"). */
  label: string;
  samples: Float64Array;
  n: number;
  file: string;
  /** The slow peers' samples: the first peerN, and their file. */
  peerN: number;
  peerSamples: Float64Array;
  peerFile: string;
}

// Scores poses (76 per sample) with the core's scorer and fills a row; with fewer samples for
// the slow peers, the row's failures among those too.
function scoredRow(
  d: Dataset,
  solver: SolverName,
  samples: Float64Array,
  poses: Float64Array,
  counts: Uint8Array,
  passes: number[],
  note: string,
  times?: ArrayLike<number>,
): BenchRow {
  const { report: r, errors } = scorePoses(d.ev, samples, poses, counts);
  const row: BenchRow = {
    ...emptyRow(solver, d.label, r.samples, note),
    ...(passes.length ? passStats(passes) : {}),
    successes: r.successes,
    failures: r.failures,
    scale_free_failures: r.scale_free_failures,
    unique: r.unique,
    duplicates: r.duplicates,
    invalid: r.invalid,
    mean_solutions: r.mean_solutions,
  };
  row.error_hist = histogram(errors, ERROR_BINS, FAILURE);
  if (times) row.time_hist = histogram(times, TIME_BINS);
  if (r.samples > d.peerN && d.peerN > 0) {
    let f = 0;
    for (let i = 0; i < d.peerN; ++i) f += errors[i] <= FAILURE ? 0 : 1;
    row.failures_on_peer_samples = { samples: d.peerN, failures: f };
  }
  return row;
}

const label = (d: Dataset, solver: SolverName) => `${d.label}: ${LABELS[solver]}`;

function lambdatwistJobs(d: Dataset, lt: LambdaTwist, simd: boolean, want: (s: SolverName) => boolean) {
  const jobs: Job<BenchRow>[] = [];
  const { n, samples } = d;
  const { bearings, points } = samplesToProblems(samples);
  const tag = simd ? 'simd' : 'baseline';
  const singleName = `lt-wasm-${tag}-single` as SolverName;
  const batchName = `lt-wasm-${tag}-batch` as SolverName;
  if (want(singleName)) {
    const out = new Float64Array(PROBLEM_POSES);
    warmUp(
      n,
      (i) => lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out),
      Math.min(n, WARMUP),
    );
    const pass = () => {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i)
        lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
      return ((performance.now() - t0) * 1e6) / n;
    };
    jobs.push(
      passJob(label(d, singleName), pass, (passes) => {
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
        return [scoredRow(d, singleName, samples, poses, counts, passes, 'solveP3PInto per problem, from JS', times)];
      }),
    );
  }
  const batches: [SolverName, boolean][] = [[batchName, false]];
  if (simd) batches.push(['lt-wasm-simd-batch-scalar', true]);
  for (const [name, scalar] of batches) {
    if (!want(name)) continue;
    const chunk = 10_000;
    const result = createBatchResult(chunk);
    const options = { scalar };
    const solveChunk = (i: number, m: number) =>
      lt.solveP3PBatch(bearings.subarray(9 * i, 9 * (i + m)), points.subarray(9 * i, 9 * (i + m)), result, options);
    solveChunk(0, Math.min(n, chunk)); // the warm-up: one call of a whole chunk
    const how = scalar ? 'one problem at a time' : simd ? 'two problems per SIMD vector' : 'scalar loop (no SIMD)';
    const pass = () => {
      const t0 = performance.now();
      for (let i = 0; i < n; i += chunk) solveChunk(i, Math.min(chunk, n - i));
      return ((performance.now() - t0) * 1e6) / n;
    };
    jobs.push(
      passJob(label(d, name), pass, (passes) => {
        const poses = new Float64Array(PROBLEM_POSES * n);
        const counts = new Uint8Array(n);
        for (let i = 0; i < n; i += chunk) {
          // untimed: collect the poses for scoring
          const m = Math.min(chunk, n - i);
          solveChunk(i, m);
          poses.set(result.poses.subarray(0, PROBLEM_POSES * m), PROBLEM_POSES * i);
          counts.set(result.counts.subarray(0, m), i);
        }
        return [scoredRow(d, name, samples, poses, counts, passes, `solveP3PBatch, ${chunk} per call, ${how}`)];
      }),
    );
  }
  return jobs;
}

// A row that could not run: no passes, its reason as the note.
const emptyJob = (d: Dataset, solver: SolverName, n: number, note: string) =>
  noJob(label(d, solver), () => [emptyRow(solver, d.label, n, note)]);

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

/**
 * A row of a native tool: each round one timed pass of `bench` on the dataset's file (`time`
 * reads its JSON), then `solve` for the poses, scored here. A tool that failed makes the row's note.
 */
function toolJob(
  d: Dataset,
  solver: SolverName,
  work: string,
  tool: string,
  o: {
    bench: string[];
    solve: string[];
    time: (json: Record<string, unknown>) => number;
    note: (passes: number[]) => string;
  },
): Job<BenchRow> {
  let failure = '';
  const pass = () => {
    const b = runTool(tool, ['bench', '--input', d.file, ...o.bench]);
    if ('error' in b) {
      failure ||= `bench failed: ${b.error}`;
      return NaN;
    }
    return o.time(JSON.parse(b.stdout));
  };
  return passJob(label(d, solver), pass, (passes) => {
    if (failure) return [emptyRow(solver, d.label, d.n, failure)];
    const out = path.join(work, `${solver}.poses`);
    const s = runTool(tool, ['solve', '--input', d.file, '--output', out, ...o.solve]);
    if ('error' in s) return [emptyRow(solver, d.label, d.n, `solve failed: ${s.error}`)];
    const { poses, counts } = readSolveFile(out, d.n);
    return [scoredRow(d, solver, d.samples, poses, counts, passes, o.note(passes))];
  });
}

function nativeJob(d: Dataset, solver: 'lt-native' | 'lt-native-batch', work: string): Job<BenchRow> {
  const tool = nativeTool();
  if (!tool) return emptyJob(d, solver, d.n, NATIVE_ABSENT);
  const pathArgs = ['--path', solver === 'lt-native' ? 'single' : 'batch'];
  let isa = '?';
  return toolJob(d, solver, work, tool, {
    bench: ['--repeat', '1', '--json', ...pathArgs],
    solve: pathArgs,
    time: (t) => {
      if (typeof t.isa === 'string') isa = t.isa;
      return Number(t.median_ns);
    },
    note: () =>
      `lambdatwist-native bench on the same file, one pass per round, ${solver === 'lt-native' ? 'p3p() per problem' : `p3p_batch (${isa})`}`,
  });
}

// PoseLib's Ding et al. natively: its poses through the core's scorer, its time from passes
// interleaved with lambdatwist's p3p() on the same file (one of each per round; the ratio of the
// medians in the note).
function poselibNativeJob(d: Dataset, work: string): Job<BenchRow> {
  const tool = peersTool();
  if (!tool) return emptyJob(d, 'poselib-native', d.n, POSELIB_ABSENT);
  const ours: number[] = [];
  return toolJob(d, 'poselib-native', work, tool, {
    bench: ['--passes', '1', '--json'],
    solve: [],
    time: (t) => {
      ours.push(Number(t.lambdatwist_median_ns));
      return Number(t.poselib_median_ns);
    },
    note: (passes) => {
      const theirs = passStats(passes).median_ns;
      const mine = passStats(ours).median_ns;
      return (
        `lambdatwist-peers, ${passes.length} rounds of one PoseLib and one lambdatwist p3p() pass: ` +
        `median ${theirs.toFixed(1)} vs ${mine.toFixed(1)} ns, ratio lambdatwist/PoseLib ${(mine / theirs).toFixed(3)}`
      );
    },
  });
}

function opencvJsJob(
  d: Dataset,
  cv: OpenCv,
  solver: 'opencvjs-ap3p' | 'opencvjs-p3p',
  dataset: DatasetName | 'input',
  seed: number,
): Job<BenchRow> {
  const samples = d.peerSamples;
  const n = d.peerN;
  // The fourth point, from the same pose and protocol (generic's for an input file).
  const fourth = d.ev.fourthPoints(dataset === 'input' ? 'generic' : dataset, seed, samples);
  const flag = solver === 'opencvjs-ap3p' ? cv.SOLVEPNP_AP3P : cv.SOLVEPNP_P3P;
  const [K, dist] = cameraMats(cv, 1, 1, 0, 0);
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
    deleteMats([obj, img, rvec, tvec, R]);
    return timed ? Number(process.hrtime.bigint() - t0 - kept) : 0;
  };
  warmUp(n, (i) => solveOne(i, false), Math.min(n, WARMUP / 10));
  const pass = () => {
    const t0 = performance.now();
    for (let i = 0; i < n; ++i) solveOne(i, false);
    return ((performance.now() - t0) * 1e6) / n;
  };
  return passJob(label(d, solver), pass, (passes) => {
    const times = new Float64Array(Math.min(n, PER_SAMPLE_TIMES));
    for (let i = 0; i < n; ++i) {
      // the poses for scoring, and the first samples' times
      const ns = solveOne(i, true, i < times.length);
      if (i < times.length) times[i] = ns;
    }
    deleteMats([K, dist]);
    const note = `one pose from 4 points; R by Rodrigues (costs a few failures near 180 deg); times include Mat handling${failedCalls ? `; ${failedCalls} calls returned no pose` : ''}`;
    return [scoredRow(d, solver, samples, poses, counts, passes, note, times)];
  });
}

// The Python peers in one process (bench/peers.py --serve), one timed pass of each per round
// on request, so that their passes interleave with the other rows'.
async function pythonJob(
  d: Dataset,
  peers: SolverName[],
  work: string,
  versions: Record<string, string>,
  progress: BenchProgress | undefined,
): Promise<Job<BenchRow>> {
  const n = d.peerN;
  const rows = (why: string) => peers.map((p) => emptyRow(p, d.label, n, why));
  const failAll = (why: string) => noJob(`${d.label}: Python peers`, () => rows(why));
  const env = peerPython(progress);
  if ('error' in env) return failAll(env.error);
  const peer = JsonLineProcess.script(env.python, 'peers.py', [
    '--input',
    d.peerFile,
    '--out-prefix',
    path.join(work, 'peer'),
    '--solvers',
    peers.join(','),
    '--limit',
    String(n),
    '--serve',
  ]);
  try {
    await peer.next(); // ready
  } catch (e) {
    return failAll((e as Error).message);
  }
  const perPass = new Map<string, number[]>(peers.map((p) => [p, []]));
  return {
    label: `${d.label}: Python peers`,
    async round() {
      peer.send('pass');
      // A peer process that died shows in finish(), as every row's note.
      const r = await peer.next<{ pass_ns: Record<string, number> }>().catch(() => ({ pass_ns: {} }));
      for (const [k, v] of Object.entries(r.pass_ns)) perPass.get(k)?.push(v);
    },
    async finish() {
      peer.end('finish');
      let out: { versions: Record<string, string>; peers: { name: SolverName; error?: string; prefix?: string }[] };
      try {
        out = await peer.next();
      } catch (e) {
        return rows((e as Error).message);
      }
      Object.assign(versions, out.versions);
      return out.peers.map((p) => {
        if (p.error || !p.prefix) return emptyRow(p.name, d.label, n, p.error ?? 'no output');
        const poses = readF64(`${p.prefix}.poses`);
        const counts = new Uint8Array(readFileSync(`${p.prefix}.counts`));
        const times = readF64(`${p.prefix}.times`);
        const note = p.name.startsWith('opencv')
          ? 'times include the Python binding; R by Rodrigues (costs a few failures near 180 deg)'
          : 'times include the Python binding';
        return scoredRow(d, p.name, d.peerSamples, poses, counts, perPass.get(p.name) ?? [], note, times);
      });
    },
  };
}

export async function runBench(
  options: BenchOptions,
  getSamples: (dataset: DatasetName, n: number) => Float64Array,
): Promise<BenchResult> {
  return BenchSession.run('bench', options.progress, async (session) => {
    const lt = await session.simd();
    const base = session.own(await init({ simd: false }));
    const ev = session.own(await initEval());
    const want = (s: SolverName) => options.solvers.includes(s);
    const { work, versions } = session;
    const { node, platform, cpu } = session.machine;
    const cv = want('opencvjs-ap3p') || want('opencvjs-p3p') ? await session.opencv() : 'not requested';
    const datasetJobs = async (name: DatasetName, count: number) => {
      const samples = getSamples(name, count);
      const file = path.join(work, `${options.input ? 'input' : name}.bin`);
      writeFileSync(file, samplesToBytes(samples));
      const n = samples.length / SAMPLE_DOUBLES;
      const cap = typeof options.peerSamples === 'function' ? options.peerSamples(name) : options.peerSamples;
      const peerN = Math.min(n, cap);
      const peerSamples = samples.subarray(0, peerN * SAMPLE_DOUBLES);
      const peerFile = file.replace(/\.bin$/, '.peers.bin');
      writeFileSync(peerFile, samplesToBytes(peerSamples));
      const label = options.input ? `input ${path.basename(options.input)}` : name;
      const d: Dataset = { ev, label, samples, n, file, peerN, peerSamples, peerFile };
      const jobs = [...lambdatwistJobs(d, lt, true, want), ...lambdatwistJobs(d, base, false, want)];
      for (const s of ['lt-native', 'lt-native-batch'] as const) if (want(s)) jobs.push(nativeJob(d, s, work));
      if (want('poselib-native')) jobs.push(poselibNativeJob(d, work));
      for (const s of ['opencvjs-ap3p', 'opencvjs-p3p'] as const) {
        if (!want(s)) continue;
        jobs.push(
          typeof cv === 'string'
            ? emptyJob(d, s, peerN, cv)
            : opencvJsJob(d, cv, s, options.input ? 'input' : name, options.seed),
        );
      }
      const py = PYTHON_PEERS.filter(want);
      if (py.length) jobs.push(await pythonJob(d, [...py], work, versions, options.progress));
      return jobs;
    };
    const rows = await runGroups(options.datasets, {
      rounds: options.repeat,
      unit: 'pass',
      order: SOLVERS,
      progress: options.progress,
      jobs: ({ name, samples }) => datasetJobs(name, samples),
      onRow: (_, row) => options.onRow?.(row),
    });
    return {
      seed: options.seed,
      repeat: options.repeat,
      versions,
      rows: rows.flat(),
      machine: { node, platform, cpu },
    };
  });
}

const ns = (v: number | null) => num(v ?? undefined, 1);
const int = (v: number | null) => (v === null ? '-' : String(v));
// "(N in the first M)": a row's failures on the slow peers' samples.
const onPeerSamples = (row: BenchRow) =>
  row.failures_on_peer_samples
    ? ` (${row.failures_on_peer_samples.failures} in the first ${row.failures_on_peer_samples.samples})`
    : '';

function datasets(r: BenchResult): string[] {
  return [...new Set(r.rows.map((row) => row.dataset))];
}

export function formatText(r: BenchResult): string {
  const lines: string[] = [];
  for (const ds of datasets(r)) {
    const rows = r.rows.filter((row) => row.dataset === ds);
    // A text table of the dataset's rows under the solver's name.
    const table = (columns: Column<BenchRow>[], o: { headTail?: string; tail: (x: BenchRow) => string }) =>
      textTable(rows, { nameHeader: 'solver', minWidth: 6, columns, ...o });
    lines.push(
      `\nTable 1: ${ds} (seed ${r.seed}; mean ns per solve, one timer around the whole loop, mean of ${r.repeat} passes)`,
    );
    const table1: Column<BenchRow>[] = [
      ['samples', (x) => String(x.samples), 8],
      ['mean ns', (x) => ns(x.mean_ns), 9],
      ['successes', (x) => int(x.successes), 10],
      ['failures', (x) => int(x.failures), 9],
      ['scale-free', (x) => int(x.scale_free_failures), 10],
      ['unique', (x) => int(x.unique), 9],
      ['dups', (x) => int(x.duplicates), 6],
      ['invalid', (x) => int(x.invalid), 8],
    ];
    lines.push(
      ...table(table1, {
        tail: (x) => (x.failures_on_peer_samples ? ` ${onPeerSamples(x)}` : x.mean_ns === null ? `  ${x.note}` : ''),
      }),
    );
    lines.push(`\nTable 2: ${ds} (ns per solve: median, min, max of the per-pass means over ${r.repeat} passes)`);
    const table2: Column<BenchRow>[] = [
      ['median', (x) => ns(x.median_ns), 9],
      ['min', (x) => ns(x.min_ns), 9],
      ['max', (x) => ns(x.max_ns), 9],
    ];
    lines.push(...table(table2, { headTail: '  note', tail: (x) => `  ${x.note}` }));
  }
  lines.push(`\nmachine: ${r.machine.cpu || 'unknown CPU'}, ${r.machine.platform}, Node ${r.machine.node}`);
  lines.push(`versions: ${versionsText(r.versions)}`);
  return `${lines.join('\n')}\n`;
}

export function formatJson(r: BenchResult): string {
  // Plot data stays out of the JSON rows (it is in report.html).
  const rows = r.rows.map(({ error_hist: _e, time_hist: _t, ...row }) => row);
  return `${JSON.stringify({ ...r, rows })}\n`;
}

/** The P3P bench's part of report.html: per dataset Tables 1-2 and Fig. 2a/2b. */
export function formatHtmlSection(r: BenchResult): string {
  const errorLabels = binLabels(ERROR_BINS, true);
  const timeLabels = binLabels(TIME_BINS, false);
  const sections = datasets(r).map((ds, d) => {
    const rows = r.rows.filter((row) => row.dataset === ds);
    const t1 = htmlTable(rows, [
      ['solver', (x) => x.name],
      ['samples', (x) => String(x.samples)],
      ['mean ns', (x) => ns(x.mean_ns)],
      ['successes', (x) => int(x.successes)],
      ['failures', (x) => int(x.failures) + onPeerSamples(x)],
      ['scale-free failures', (x) => int(x.scale_free_failures)],
      ['unique', (x) => int(x.unique)],
      ['duplicates', (x) => int(x.duplicates)],
      ['invalid', (x) => int(x.invalid)],
      ['note', (x) => x.note],
    ]);
    const t2 = htmlTable(rows, [
      ['solver', (x) => x.name],
      ['median ns', (x) => ns(x.median_ns)],
      ['min ns', (x) => ns(x.min_ns)],
      ['max ns', (x) => ns(x.max_ns)],
    ]);
    const errSets = rows.filter((x) => x.error_hist).map((x) => ({ label: x.name, data: x.error_hist }));
    const timeSets = rows.filter((x) => x.time_hist).map((x) => ({ label: x.name, data: x.time_hist }));
    return `<section><h2>${esc(ds)}</h2>
<h3>Table 1 (mean of ${r.repeat} passes, one timer around the whole loop)</h3>${t1}
<h3>Table 2 (per-pass means over ${r.repeat} passes)</h3>${t2}
<div class="plots"><figure><canvas id="err${d}"></canvas><figcaption>Fig. 2a: likelihood of log10 pose error (failures, error &gt; 1e-6 or no pose, at the right)</figcaption></figure>
<figure><canvas id="time${d}"></canvas><figcaption>Fig. 2b: distribution of per-sample time, log10 ns (single solves, each timed alone)</figcaption></figure></div>
<script>plot('err${d}', ${JSON.stringify(errorLabels)}, ${JSON.stringify(errSets)}, 'log10 error');
plot('time${d}', ${JSON.stringify(timeLabels)}, ${JSON.stringify(timeSets)}, 'log10 ns');</script></section>`;
  });
  const m = r.machine;
  const intro = `<p>seed ${r.seed}, ${r.repeat} passes; ${esc(m.cpu)}, ${esc(m.platform)}, Node ${esc(m.node)};
${esc(versionsText(r.versions))}</p>`;
  return [intro, ...sections].join('\n');
}

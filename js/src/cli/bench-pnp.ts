// lambdatwist bench-pnp: the issue-7 scenario (robust pose from noisy matches with outliers) for
// lambdatwist's robust estimator (wasm, native) and its peers (opencv.js solvePnPRansac; PyPI
// PoseLib and OpenCV), every estimate scored by the core's PnP scorer.
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { loadavg, tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { LambdaTwistError } from '../errors.js';
import { JsonLineProcess, loadOpenCv, machineInfo, nativeTool, peerPython, readF64, type OpenCv } from './bench-p3p.js';
import {
  createPnpScenario,
  trialView,
  writeEstimate,
  type PnpCase,
  type PnpReport,
  type PnpScenario,
} from '../eval/pnp-scenario.js';
import { init, type LambdaTwist } from '../solver.js';

const packageRoot = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');

/** A number with `digits` decimals; null (no finite value) is 'inf', undefined (not measured) '-'. */
export const num = (v: number | null | undefined, digits: number) =>
  v === null ? 'inf' : v === undefined ? '-' : v.toFixed(digits);

/** The issue's options for every estimator: 4 px threshold; the RANSAC loops 0.9999 / 10000. */
export const PNP_THRESHOLD = 4;
export const PNP_CONFIDENCE = 0.9999;
export const PNP_MAX_ITERATIONS = 10000;
// Untimed calls before the timed ones (JS rows), so that the module and the JIT are warm: up
// to this many, or until this long has been spent.
const WARMUP_CALLS = 20;
const WARMUP_MS = 500;

export function warmUp(count: number, solve: (k: number) => void, calls = WARMUP_CALLS): void {
  const t0 = performance.now();
  for (let i = 0; i < calls && performance.now() - t0 < WARMUP_MS; ++i) solve(i % count);
}

export const PNP_SOLVERS = [
  'lt-wasm',
  'lt-native',
  'opencvjs-ap3p',
  'opencvjs-epnp',
  'opencvjs-usac',
  'poselib',
  'poselib-min0',
  'opencv-ap3p',
  'opencv-sqpnp',
  'opencv-usac',
] as const;
export type PnpSolverName = (typeof PNP_SOLVERS)[number];
const PYTHON_PEERS: readonly PnpSolverName[] = [
  'poselib',
  'poselib-min0',
  'opencv-ap3p',
  'opencv-sqpnp',
  'opencv-usac',
];

export const PNP_LABELS: Record<PnpSolverName, string> = {
  'lt-wasm': 'lambdatwist wasm SIMD',
  'lt-native': 'lambdatwist native (C++)',
  'opencvjs-ap3p': 'opencv.js solvePnPRansac AP3P',
  'opencvjs-epnp': 'opencv.js solvePnPRansac EPnP',
  'opencvjs-usac': 'opencv.js solvePnPRansac USAC_DEFAULT',
  poselib: 'PoseLib estimate_absolute_pose (Python)',
  'poselib-min0': 'PoseLib, min_iterations = 0 (Python)',
  'opencv-ap3p': 'OpenCV solvePnPRansac AP3P (Python)',
  'opencv-sqpnp': 'OpenCV solvePnPRansac SQPnP (Python)',
  'opencv-usac': 'OpenCV solvePnPRansac UsacParams() (Python)',
};

export interface PnpRow extends Partial<PnpReport> {
  name: string;
  solver: PnpSolverName;
  trials: number;
  note: string;
}

export interface PnpCaseResult {
  name: string;
  points: number;
  outlier_fraction: number;
  planar: boolean;
  rows: PnpRow[];
}

/** The machine a bench ran on, with its load average before and after. */
export type BenchMachine = {
  node: string;
  platform: string;
  cpu: string;
  cores: number;
  loadavg_start: number[];
  loadavg_end: number[];
};
export type BenchProgress = (label: string, done: number, total: number) => void;

export interface PnpBenchResult {
  seed: number;
  trials: number;
  slow_trials: number;
  threshold_px: number;
  machine: BenchMachine;
  versions: Record<string, string>;
  cases: PnpCaseResult[];
  targets: PnpTarget[];
}

/** One of the issue's "figures it must reach", checked on this run's rows. */
export interface PnpTarget {
  case: string;
  target: string;
  value: string;
  met: boolean | null; // null: a row it needs did not run
}

export interface PnpBenchOptions {
  /** Trials per case. */
  trials: number;
  /** Trials per case for the slow rows (SLOW_PNP_SOLVERS): the first ones. */
  slowTrials: number;
  seed: number;
  solvers: PnpSolverName[];
  progress?: BenchProgress;
  /** Called with each row as its case is finished. */
  onRow?: (caseName: string, row: PnpRow) => void;
}

/** Rows at hundreds of ms per call on the 75 % case: by default they run fewer trials. */
export const SLOW_PNP_SOLVERS: readonly PnpSolverName[] = [
  'opencvjs-ap3p',
  'opencvjs-epnp',
  'opencv-ap3p',
  'opencv-sqpnp',
];

function emptyRow(solver: PnpSolverName, trials: number, note: string): PnpRow {
  return { name: PNP_LABELS[solver], solver, trials, note };
}

function scoredRow(
  scenario: PnpScenario,
  c: PnpCase,
  solver: PnpSolverName,
  trials: Float64Array,
  estimates: Float64Array,
  note: string,
): PnpRow {
  return { name: PNP_LABELS[solver], solver, ...scenario.score(c.index, trials, estimates), note };
}

/**
 * One row of a case, run in rounds so that the bench interleaves every row's calls: round r
 * solves the r-th fifth of each row's trials for every row in turn, then round r + 1. `run`
 * solves trials [from, to) and keeps their estimates; `finish` scores them.
 */
interface PnpJob {
  solver: PnpSolverName;
  /** Trials this row runs (the first ones of the case). */
  count: number;
  run(from: number, to: number): void | Promise<void>;
  finish(): PnpRow;
}

function ltWasmJob(lt: LambdaTwist, scenario: PnpScenario, c: PnpCase, trials: Float64Array, count: number): PnpJob {
  const camera = { fx: scenario.camera.fx, fy: scenario.camera.fy, cx: scenario.camera.cx, cy: scenario.camera.cy };
  const options = { threshold: PNP_THRESHOLD };
  const estimates = new Float64Array(count * c.estimateDoubles);
  let noModel = 0;
  const solve = (k: number, keep: boolean) => {
    const t = trialView(c, trials, k);
    const t0 = performance.now();
    let result = null;
    try {
      result = lt.estimateAbsolutePose(t.pixels, t.points, camera, options);
    } catch (e) {
      if (!(e instanceof LambdaTwistError)) throw e;
    }
    const ms = performance.now() - t0;
    if (!keep) return;
    if (!result) ++noModel;
    writeEstimate(c, estimates, k, result ? result.pose : null, ms, result?.inliers);
  };
  warmUp(count, (k) => solve(k, false));
  return {
    solver: 'lt-wasm',
    count,
    run(from, to) {
      for (let k = from; k < to; ++k) solve(k, true);
    },
    finish: () =>
      scoredRow(
        scenario,
        c,
        'lt-wasm',
        trials.subarray(0, count * c.trialDoubles),
        estimates,
        `estimateAbsolutePose (threshold 4 px, defaults), timed around the call from JS${noModel ? `; ${noModel} calls threw` : ''}`,
      ),
  };
}

// Trials [from, to) of a case as a trial file (for the native tool and the Python peers).
function writeTrials(file: string, c: PnpCase, trials: Float64Array, from: number, to: number): void {
  const part = trials.subarray(from * c.trialDoubles, to * c.trialDoubles);
  writeFileSync(file, new Uint8Array(part.buffer, part.byteOffset, part.byteLength));
}

function ltNativeJob(scenario: PnpScenario, c: PnpCase, trials: Float64Array, work: string, count: number): PnpJob {
  const tool = nativeTool();
  const estimates = new Float64Array(count * c.estimateDoubles);
  let failure = tool ? '' : 'not built (npm run build:native)';
  return {
    solver: 'lt-native',
    count,
    run(from, to) {
      if (failure || to <= from) return;
      const file = path.join(work, `native-${c.index}.trials`);
      const out = path.join(work, `native-${c.index}.estimates`);
      writeTrials(file, c, trials, from, to);
      const r = spawnSync(tool!, ['bench-pnp', '--case', String(c.index), '--input', file, '--output', out, '--json'], {
        encoding: 'utf8',
      });
      if (r.status !== 0) failure = `lambdatwist-native bench-pnp failed: ${(r.stderr || String(r.error)).trim()}`;
      else estimates.set(readF64(out), from * c.estimateDoubles);
    },
    finish: () =>
      failure
        ? emptyRow('lt-native', count, failure)
        : scoredRow(
            scenario,
            c,
            'lt-native',
            trials.subarray(0, count * c.trialDoubles),
            estimates,
            'lambdatwist-native bench-pnp on the same trials (one file per round), timed around the C++ call',
          ),
  };
}

interface CvMat {
  delete(): void;
  data64F: Float64Array;
  data32S: Int32Array;
  rows: number;
  cols: number;
}

function opencvJsJob(
  cv: OpenCv,
  scenario: PnpScenario,
  c: PnpCase,
  solver: 'opencvjs-ap3p' | 'opencvjs-epnp' | 'opencvjs-usac',
  trials: Float64Array,
  count: number,
  note: string,
): PnpJob {
  const flag = {
    'opencvjs-ap3p': cv.SOLVEPNP_AP3P,
    'opencvjs-epnp': cv.SOLVEPNP_EPNP,
    'opencvjs-usac': cv.USAC_DEFAULT,
  }[solver];
  if (typeof flag !== 'number') return emptyJob(solver, count, 'this opencv.js build lacks the flag');
  const k = scenario.camera;
  const K = cv.matFromArray(3, 3, cv.CV_64F, [k.fx, 0, k.cx, 0, k.fy, k.cy, 0, 0, 1]);
  const dist = cv.matFromArray(4, 1, cv.CV_64F, [0, 0, 0, 0]);
  const estimates = new Float64Array(count * c.estimateDoubles);
  const mask = new Uint8Array(c.points);
  let failed = 0;
  const solve = (i: number, keep: boolean) => {
    const t = trialView(c, trials, i);
    const obj = cv.matFromArray(c.points, 3, cv.CV_64F, t.points) as unknown as CvMat;
    const img = cv.matFromArray(c.points, 2, cv.CV_64F, t.pixels) as unknown as CvMat;
    const rvec = new cv.Mat() as unknown as CvMat;
    const tvec = new cv.Mat() as unknown as CvMat;
    const inliers = new cv.Mat() as unknown as CvMat;
    const R = new cv.Mat() as unknown as CvMat;
    let ok = false;
    const t0 = performance.now();
    try {
      ok = cv.solvePnPRansac(
        obj,
        img,
        K,
        dist,
        rvec,
        tvec,
        false,
        PNP_MAX_ITERATIONS,
        PNP_THRESHOLD,
        PNP_CONFIDENCE,
        inliers,
        flag,
      );
    } catch {
      ok = false;
    }
    const ms = performance.now() - t0;
    if (keep) {
      if (ok && rvec.rows * rvec.cols === 3) {
        cv.Rodrigues(rvec, R);
        mask.fill(0);
        const idx = inliers.data32S;
        for (let j = 0; j < idx.length; ++j) if (idx[j] >= 0 && idx[j] < c.points) mask[idx[j]] = 1;
        writeEstimate(c, estimates, i, { R: R.data64F, t: tvec.data64F }, ms, mask);
      } else {
        ++failed;
        writeEstimate(c, estimates, i, null, ms);
      }
    }
    for (const m of [obj, img, rvec, tvec, inliers, R]) m.delete();
  };
  warmUp(count, (i) => solve(i, false));
  const how =
    solver === 'opencvjs-usac'
      ? 'flags = USAC_DEFAULT'
      : `flags = SOLVEPNP_${solver === 'opencvjs-ap3p' ? 'AP3P' : 'EPNP'}`;
  return {
    solver,
    count,
    run(from, to) {
      for (let i = from; i < to; ++i) solve(i, true);
    },
    finish() {
      K.delete();
      dist.delete();
      return scoredRow(
        scenario,
        c,
        solver,
        trials.subarray(0, count * c.trialDoubles),
        estimates,
        `${how}, 10000 iterations, confidence 0.9999, 4 px; timed around the call (Mats built before)${failed ? `; ${failed} calls returned no pose` : ''}${note}`,
      );
    },
  };
}

function emptyJob(solver: PnpSolverName, count: number, note: string): PnpJob {
  return { solver, count, run: () => undefined, finish: () => emptyRow(solver, count, note) };
}

// bench/pnp_peers.py --serve: one process for the whole bench (PnP or marker table); a command
// per round of trials.
export class PythonPeers {
  private readonly process: JsonLineProcess;
  versions: Record<string, string> = {};

  constructor(python: string) {
    this.process = new JsonLineProcess(
      python,
      [path.join(packageRoot, 'bench', 'pnp_peers.py'), '--serve'],
      'pnp_peers.py',
    );
  }

  async start(): Promise<void> {
    this.versions = (await this.process.next<{ versions: Record<string, string> }>()).versions;
  }

  async run<P = { name: PnpSolverName; error?: string; estimates?: string }>(cmd: {
    input: string;
    camera: number[];
    out_prefix: string;
    solvers: string[];
    points?: number;
    mode?: 'marker';
    size?: number;
    warmup?: number;
  }): Promise<P[]> {
    this.process.send(JSON.stringify(cmd));
    return (await this.process.next<{ peers: P[] }>()).peers;
  }

  stop(): void {
    this.process.end('');
  }

  /** The peers' process, started (the virtual environment created on first use), or why it cannot run. */
  static async open(progress?: BenchProgress): Promise<PythonPeers | string> {
    const env = peerPython(progress);
    if ('error' in env) return env.error;
    const server = new PythonPeers(env.python);
    await server.start();
    return server;
  }
}

// The Python peers of a case whose rows run `count` trials: one command per round.
function pythonJobs(
  server: PythonPeers | string,
  scenario: PnpScenario,
  c: PnpCase,
  peers: PnpSolverName[],
  trials: Float64Array,
  work: string,
  count: number,
  note: string,
): PnpJob[] {
  if (typeof server === 'string') return peers.map((p) => emptyJob(p, count, `the Python peers cannot run: ${server}`));
  const estimates = new Map(peers.map((p) => [p, new Float64Array(count * c.estimateDoubles)]));
  const errors = new Map<PnpSolverName, string>();
  const k = scenario.camera;
  const jobs = peers.map(
    (p, i): PnpJob => ({
      solver: p,
      count,
      // The first peer's job runs the round for all of them (one command); the others' are no-ops.
      async run(from, to) {
        if (i !== 0 || to <= from) return;
        const file = path.join(work, `peer-${c.index}-${count}.trials`);
        writeTrials(file, c, trials, from, to);
        const out = await server.run({
          input: file,
          points: c.points,
          camera: [k.fx, k.fy, k.cx, k.cy, k.width, k.height],
          out_prefix: path.join(work, `peer-${c.index}-${count}`),
          solvers: peers,
        });
        for (const r of out) {
          if (r.error || !r.estimates) errors.set(r.name, r.error ?? 'no output');
          else estimates.get(r.name)?.set(readF64(r.estimates), from * c.estimateDoubles);
        }
      },
      finish() {
        if (errors.has(p)) return emptyRow(p, count, errors.get(p)!);
        const how = p.startsWith('poselib')
          ? `max_reproj_error 4 px${p === 'poselib-min0' ? ', min_iterations 0' : ''}, other RansacOptions defaults; timed around the call, binding included`
          : `${p === 'opencv-usac' ? 'UsacParams() with threshold 4, confidence 0.9999, maxIterations 10000' : '10000 iterations, confidence 0.9999, 4 px'}; timed around the call, binding included`;
        return scoredRow(scenario, c, p, trials.subarray(0, count * c.trialDoubles), estimates.get(p)!, how + note);
      },
    }),
  );
  return jobs;
}

/** What a bench run leaves behind: the Python peers' process, its work directory, its wasm instances. */
export function closeBench(server: PythonPeers | string, work: string, ...modules: { dispose(): void }[]): void {
  if (typeof server !== 'string') server.stop();
  rmSync(work, { recursive: true, force: true });
  for (const m of modules) m.dispose();
}

// Rounds per case: each row's trials in fifths, interleaved across rows.
const ROUNDS = 5;

export async function runPnpBench(options: PnpBenchOptions): Promise<PnpBenchResult> {
  const want = (s: PnpSolverName) => options.solvers.includes(s);
  const scenario = await createPnpScenario();
  const lt = await init({ simd: true });
  const versions: Record<string, string> = {
    lambdatwist: JSON.parse(readFileSync(path.join(packageRoot, 'package.json'), 'utf8')).version,
  };
  const machine = { ...machineInfo(), loadavg_start: loadavg(), loadavg_end: [] as number[] };
  const cvWanted = PNP_SOLVERS.some((s) => s.startsWith('opencvjs') && want(s));
  const cv = cvWanted ? await loadOpenCv() : 'not requested';
  if (typeof cv !== 'string') {
    try {
      versions['opencv.js'] = JSON.parse(
        readFileSync(createRequire(import.meta.url).resolve('@techstark/opencv-js/package.json'), 'utf8'),
      ).version;
    } catch {
      // the version is informative only
    }
  }
  const work = mkdtempSync(path.join(tmpdir(), 'lambdatwist-bench-pnp-'));
  const result: PnpBenchResult = {
    seed: options.seed,
    trials: options.trials,
    slow_trials: options.slowTrials,
    threshold_px: PNP_THRESHOLD,
    machine,
    versions,
    cases: [],
    targets: [],
  };
  const py = PYTHON_PEERS.filter(want);
  const server = py.length ? await PythonPeers.open(options.progress) : 'not requested';
  if (typeof server !== 'string') Object.assign(versions, server.versions);
  try {
    for (const c of scenario.cases) {
      const count = options.trials;
      const slow = Math.min(count, options.slowTrials);
      const countOf = (s: PnpSolverName) => (SLOW_PNP_SOLVERS.includes(s) ? slow : count);
      const noteOf = (s: PnpSolverName) =>
        countOf(s) < count ? `; the first ${countOf(s)} of the ${count} trials (a slow row; --full runs all)` : '';
      const trials = scenario.generate(c.index, options.seed, 0, count);
      const jobs: PnpJob[] = [];
      if (want('lt-wasm')) jobs.push(ltWasmJob(lt, scenario, c, trials, count));
      if (want('lt-native')) jobs.push(ltNativeJob(scenario, c, trials, work, count));
      for (const s of ['opencvjs-ap3p', 'opencvjs-epnp', 'opencvjs-usac'] as const) {
        if (!want(s)) continue;
        jobs.push(
          typeof cv === 'string'
            ? emptyJob(s, countOf(s), cv)
            : opencvJsJob(cv, scenario, c, s, trials, countOf(s), noteOf(s)),
        );
      }
      for (const group of [
        py.filter((s) => !SLOW_PNP_SOLVERS.includes(s)),
        py.filter((s) => SLOW_PNP_SOLVERS.includes(s)),
      ]) {
        if (group.length)
          jobs.push(...pythonJobs(server, scenario, c, group, trials, work, countOf(group[0]), noteOf(group[0])));
      }
      for (let r = 0; r < ROUNDS; ++r) {
        options.progress?.(`${c.name}: round ${r + 1} of ${ROUNDS}`, r, ROUNDS);
        for (const j of jobs) await j.run(Math.floor((r * j.count) / ROUNDS), Math.floor(((r + 1) * j.count) / ROUNDS));
      }
      const rows = jobs
        .map((j) => j.finish())
        .sort((a, b) => PNP_SOLVERS.indexOf(a.solver) - PNP_SOLVERS.indexOf(b.solver));
      for (const row of rows) options.onRow?.(c.name, row);
      result.cases.push({
        name: c.name,
        points: c.points,
        outlier_fraction: c.outlierFraction,
        planar: c.planar,
        rows,
      });
    }
  } finally {
    closeBench(server, work, lt, scenario);
  }
  machine.loadavg_end = loadavg();
  result.targets = pnpTargets(result.cases);
  return result;
}

/**
 * The issue's targets for the wasm estimator: success at least PoseLib's (min_iterations = 0)
 * and median rotation error at most PoseLib's + 0.01 deg on every case; median ms no higher than
 * PoseLib's on every case and at least 10x below opencv.js AP3P at 50% and 75% outliers; planar
 * success at least 99%.
 */
export function pnpTargets(cases: PnpCaseResult[]): PnpTarget[] {
  const out: PnpTarget[] = [];
  for (const c of cases) {
    const row = (s: PnpSolverName) => c.rows.find((r) => r.solver === s && r.success !== undefined);
    const lt = row('lt-wasm');
    const pl = row('poselib-min0');
    const cvjs = row('opencvjs-ap3p');
    const add = (target: string, value: string, met: boolean | null) => out.push({ case: c.name, target, value, met });
    const have = lt && pl;
    add(
      'success >= PoseLib (min_iterations 0)',
      `${num(lt?.success, 3)} vs ${num(pl?.success, 3)}`,
      have ? lt.success! >= pl.success! : null,
    );
    const rot = (r: PnpRow | undefined) => (r?.median_rot_deg === null ? Infinity : r?.median_rot_deg);
    add(
      'median rotation error <= PoseLib + 0.01 deg',
      `${num(lt?.median_rot_deg, 3)} vs ${num(pl?.median_rot_deg, 3)}`,
      have ? rot(lt)! <= rot(pl)! + 0.01 : null,
    );
    add(
      'median ms (wasm) <= PoseLib',
      `${num(lt?.median_ms, 3)} vs ${num(pl?.median_ms, 3)}`,
      have ? lt.median_ms! <= pl.median_ms! : null,
    );
    if (!c.planar && (c.outlier_fraction === 0.5 || c.outlier_fraction === 0.75)) {
      add(
        'median ms (wasm) >= 10x below opencv.js AP3P',
        `${num(lt?.median_ms, 3)} vs ${num(cvjs?.median_ms, 3)}`,
        lt && cvjs ? 10 * lt.median_ms! <= cvjs.median_ms! : null,
      );
    }
    if (c.planar) add('planar success >= 99%', num(lt?.success, 3), lt ? lt.success! >= 0.99 : null);
  }
  return out;
}

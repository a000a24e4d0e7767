// The evaluation API (lambdatwist/eval): the core's dataset generator, fourth-point generator
// and Table 1 scorer, in their own wasm module (dist/lambdatwist-eval.wasm), which an app that
// only solves never downloads. The CLI, the bench and the tests use it. Every solver's poses,
// lambdatwist's included, are scored by the same code as in lambdatwist-native.
import { createBatchResult, type BatchResult, type LambdaTwist } from '../solver.js';
import { describe, jsArray, LambdaTwistError, requireType } from '../errors.js';
import { cachedModule, loadModule, ModuleMemory, type ModuleExports, type WasmSource } from '../loader.js';
import { POSE_DOUBLES } from '../pose.js';
import { datasetIndex, SAMPLE_DOUBLES, samplesToProblems, type DatasetName } from './dataset.js';

const PROBLEM_POSES = 4 * POSE_DOUBLES;

/** The evaluation module's exports (wasm/build.mjs MODULES.eval). */
export interface EvalExports extends ModuleExports {
  lt_sample_doubles(): number;
  lt_generator_new(dataset: number, seedLo: number, seedHi: number): number;
  lt_generator_next(gen: number, n: number, out: number): void;
  lt_generator_delete(gen: number): void;
  lt_accuracy_new(): number;
  lt_accuracy_add_poses(acc: number, samples: number, n: number, poses: number, counts: number): void;
  lt_accuracy_report(acc: number, json: number, extra: number, out: number, cap: number): number;
  lt_accuracy_delete(acc: number): void;
  lt_accuracy_count(acc: number): number;
  lt_accuracy_errors(acc: number, out: number): void;
  lt_fourth_points(dataset: number, seedLo: number, seedHi: number, samples: number, n: number, out: number): void;
}

export const EVAL_REQUIRED = ['lt_sample_doubles', 'lt_generator_new', 'lt_accuracy_new'] as const;

/** The paper's Table 1 metrics, as the core's scorer reports them (same keys as lambdatwist-native). */
export interface AccuracyReport {
  samples: number;
  successes: number;
  failures: number;
  /** Samples with no pose within 1e-6 rad and 1e-6 of the scene's extent from the camera (scale-free). */
  scale_free_failures: number;
  solutions: number;
  mean_solutions: number;
  unique: number;
  duplicates: number;
  invalid: number;
  /** null where that many samples have no valid pose. */
  error_percentiles: { p50: number | null; p90: number | null; p99: number | null; 'p99.9': number | null };
  max_error: number | null;
}

/** A stream of samples from the core's generator (identical to lambdatwist-native's). */
export interface SampleStream {
  /** The next n samples, 30 float64 each (the dataset file layout). */
  next(n: number): Float64Array;
  dispose(): void;
}

/** Table 1 metrics accumulated over samples, with the core's scorer. */
export interface AccuracyRun {
  /** Solves each sample with the run's solver (createAccuracyRun(solver)) and scores the poses. */
  addSamples(samples: Float64Array): void;
  /** Scores someone else's poses (only R and t are read) against the samples. */
  addPoses(samples: Float64Array, poses: Float64Array, counts: Uint8Array): void;
  report(): AccuracyReport;
  /** Per-sample pose error in the order added (+Infinity where no valid pose). */
  errors(): Float64Array;
  /** The report exactly as lambdatwist-native prints it: text, or JSON with `extra` after "{". */
  format(json: boolean, extra?: string): string;
  dispose(): void;
}

export interface EvalOptions {
  /** Where to load the evaluation module from (default: lambdatwist-eval.wasm next to the package's files). */
  wasm?: WasmSource;
}

export interface Evaluation {
  /** Bytes of the evaluation module's memory (for leak checks). */
  readonly memoryBytes: number;
  /** n samples of a dataset (30 float64 each), identical to lambdatwist-native generate. */
  generate(dataset: DatasetName, n: number, seed: number | bigint): Float64Array;
  createSampleStream(dataset: DatasetName, seed: number | bigint): SampleStream;
  /**
   * A fourth correspondence per sample from the same pose and the dataset's protocol (6 values
   * each: y4, x4), for solvers that need four points. Deterministic for (dataset, seed).
   */
  fourthPoints(dataset: DatasetName, seed: number | bigint, samples: Float64Array): Float64Array;
  /** Table 1 metrics of `solver` (lambdatwist's P3P, through its batch path) on these samples. */
  accuracy(samples: Float64Array, solver: LambdaTwist): AccuracyReport;
  /** A run that scores poses; with a solver, addSamples solves the samples with it first. */
  createAccuracyRun(solver?: LambdaTwist): AccuracyRun;
  /** Frees the module; every later call throws NOT_INITIALIZED. */
  dispose(): void;
}

function seedWords(seed: number | bigint): [number, number] {
  if (typeof seed === 'bigint') {
    if (seed < 0n || seed >= 1n << 64n)
      throw new LambdaTwistError('INVALID_ARGUMENT', `seed ${describe(seed)} is outside [0, 2^64)`);
    return [Number(seed & 0xffffffffn), Number(seed >> 32n)];
  }
  if (!Number.isSafeInteger(seed) || seed < 0) {
    throw new LambdaTwistError(
      'INVALID_ARGUMENT',
      `seed must be a non-negative safe integer or a bigint, got ${describe(seed)}`,
    );
  }
  return [seed % 2 ** 32, Math.floor(seed / 2 ** 32)];
}

function checkCount(n: number, what: string): void {
  if (!Number.isSafeInteger(n) || n < 0)
    throw new LambdaTwistError('INVALID_ARGUMENT', `${what} must be a non-negative integer, got ${describe(n)}`);
}

function checkSamples(samples: Float64Array): number {
  requireType(samples, Float64Array, 'samples');
  if (samples.length % SAMPLE_DOUBLES !== 0) {
    throw new LambdaTwistError('WRONG_LENGTH', 'samples must be a Float64Array of 30 values per sample');
  }
  return samples.length / SAMPLE_DOUBLES;
}

class EvaluationModule extends ModuleMemory<EvalExports> implements Evaluation {
  constructor(wasm: EvalExports, grown: { value: boolean }) {
    super(wasm, grown, 'evaluation');
    if (wasm.lt_pose_doubles() !== POSE_DOUBLES || wasm.lt_sample_doubles() !== SAMPLE_DOUBLES) {
      throw new LambdaTwistError('WASM_LOAD_FAILED', 'the evaluation module does not match this version of the JS API');
    }
  }

  get memoryBytes(): number {
    return this.wasm.memory.buffer.byteLength;
  }

  createSampleStream(dataset: DatasetName, seed: number | bigint): SampleStream {
    this.live();
    const index = datasetIndex(dataset);
    const [lo, hi] = seedWords(seed);
    const gen = this.wasm.lt_generator_new(index, lo >>> 0, hi >>> 0);
    let alive = true;
    const self = this;
    return {
      next(n: number): Float64Array {
        if (!alive) throw new LambdaTwistError('NOT_INITIALIZED', 'this sample stream was disposed');
        self.live();
        checkCount(n, 'n');
        const out = jsArray(Float64Array, n * SAMPLE_DOUBLES);
        const chunk = 65536;
        const buf = self.alloc(Math.min(n, chunk) * SAMPLE_DOUBLES * 8 || 8);
        try {
          for (let done = 0; done < n; done += chunk) {
            const m = Math.min(chunk, n - done);
            self.wasm.lt_generator_next(gen, m, buf);
            self.live();
            out.set(self.f64.subarray(buf / 8, buf / 8 + m * SAMPLE_DOUBLES), done * SAMPLE_DOUBLES);
          }
        } finally {
          self.wasm.lt_free(buf);
        }
        return out;
      },
      dispose(): void {
        if (alive) self.wasm.lt_generator_delete(gen);
        alive = false;
      },
    };
  }

  generate(dataset: DatasetName, n: number, seed: number | bigint): Float64Array {
    checkCount(n, 'n');
    const stream = this.createSampleStream(dataset, seed);
    try {
      return stream.next(n);
    } finally {
      stream.dispose();
    }
  }

  fourthPoints(dataset: DatasetName, seed: number | bigint, samples: Float64Array): Float64Array {
    this.live();
    const index = datasetIndex(dataset);
    const [lo, hi] = seedWords(seed);
    const n = checkSamples(samples);
    const buf = this.alloc(Math.max(1, n) * (SAMPLE_DOUBLES + 6) * 8);
    try {
      this.live();
      this.f64.set(samples, buf / 8);
      const out = buf + n * SAMPLE_DOUBLES * 8;
      this.wasm.lt_fourth_points(index, lo >>> 0, hi >>> 0, buf, n, out);
      return this.f64.slice(out / 8, out / 8 + 6 * n);
    } finally {
      this.wasm.lt_free(buf);
    }
  }

  createAccuracyRun(solver?: LambdaTwist): AccuracyRun {
    this.live();
    if (solver !== undefined && (solver === null || typeof solver.solveP3PBatch !== 'function')) {
      throw new LambdaTwistError(
        'INVALID_ARGUMENT',
        `solver must be a LambdaTwist solver (init()), got ${describe(solver)}`,
      );
    }
    const acc = this.wasm.lt_accuracy_new();
    let alive = true;
    let solved: BatchResult | null = null;
    const self = this;
    const check = (samples: Float64Array): number => {
      if (!alive) throw new LambdaTwistError('NOT_INITIALIZED', 'this accuracy run was disposed');
      self.live();
      return checkSamples(samples);
    };
    // Copies samples, poses and counts into the module in chunks and scores each chunk.
    const addPoses = (samples: Float64Array, poses: Float64Array, counts: Uint8Array) => {
      const n = samples.length / SAMPLE_DOUBLES;
      const chunk = 32768;
      const per = SAMPLE_DOUBLES + PROBLEM_POSES + 1; // per chunk: samples, then poses, then counts
      const buf = self.alloc(Math.max(1, Math.min(n, chunk)) * per * 8);
      try {
        for (let first = 0; first < n; first += chunk) {
          const m = Math.min(chunk, n - first);
          self.live();
          self.f64.set(samples.subarray(first * SAMPLE_DOUBLES, (first + m) * SAMPLE_DOUBLES), buf / 8);
          const posesAt = buf / 8 + m * SAMPLE_DOUBLES;
          self.f64.set(poses.subarray(first * PROBLEM_POSES, (first + m) * PROBLEM_POSES), posesAt);
          const countsPtr = (posesAt + m * PROBLEM_POSES) * 8;
          self.u8.set(counts.subarray(first, first + m), countsPtr);
          self.wasm.lt_accuracy_add_poses(acc, buf, m, posesAt * 8, countsPtr);
        }
      } finally {
        self.wasm.lt_free(buf);
      }
    };
    return {
      addSamples(samples: Float64Array): void {
        const n = check(samples);
        if (!solver)
          throw new LambdaTwistError(
            'INVALID_ARGUMENT',
            'addSamples needs the run to have a solver: createAccuracyRun(solver)',
          );
        // The solver's batch path returns the scalar p3p()'s poses bit for bit. (Chunks of 8192
        // keep the solver's scratch batch at ~6 MB.)
        const chunk = 8192;
        for (let first = 0; first < n; first += chunk) {
          const part = samples.subarray(first * SAMPLE_DOUBLES, Math.min(n, first + chunk) * SAMPLE_DOUBLES);
          const { n: m, bearings, points } = samplesToProblems(part);
          if (!solved || solved.capacity < m) solved = createBatchResult(m);
          solver.solveP3PBatch(bearings, points, solved);
          addPoses(part, solved.poses, solved.counts);
        }
      },
      addPoses(samples: Float64Array, poses: Float64Array, counts: Uint8Array): void {
        const n = check(samples);
        requireType(poses, Float64Array, 'poses');
        requireType(counts, Uint8Array, 'counts');
        if (poses.length < n * PROBLEM_POSES || counts.length < n) {
          throw new LambdaTwistError('WRONG_LENGTH', `poses need ${PROBLEM_POSES} values and counts 1 per sample`);
        }
        addPoses(samples, poses, counts);
      },
      report(): AccuracyReport {
        return JSON.parse(this.format(true)) as AccuracyReport;
      },
      errors(): Float64Array {
        if (!alive) throw new LambdaTwistError('NOT_INITIALIZED', 'this accuracy run was disposed');
        self.live();
        const n = self.wasm.lt_accuracy_count(acc);
        const buf = self.alloc(Math.max(1, n) * 8);
        try {
          self.wasm.lt_accuracy_errors(acc, buf);
          self.live();
          return self.f64.slice(buf / 8, buf / 8 + n);
        } finally {
          self.wasm.lt_free(buf);
        }
      },
      format(json: boolean, extra = ''): string {
        if (!alive) throw new LambdaTwistError('NOT_INITIALIZED', 'this accuracy run was disposed');
        self.live();
        if (typeof extra !== 'string')
          throw new LambdaTwistError('INVALID_ARGUMENT', `extra must be a string, got ${describe(extra)}`);
        const extraBytes = new TextEncoder().encode(extra);
        const cap = 4096 + extraBytes.length;
        const buf = self.alloc(extraBytes.length + 1 + cap);
        try {
          self.live();
          self.u8.set(extraBytes, buf);
          self.u8[buf + extraBytes.length] = 0;
          const outPtr = buf + extraBytes.length + 1;
          const len = self.wasm.lt_accuracy_report(acc, json ? 1 : 0, buf, outPtr, cap);
          self.live();
          return new TextDecoder().decode(self.u8.subarray(outPtr, outPtr + Math.min(len, cap - 1)));
        } finally {
          self.wasm.lt_free(buf);
        }
      },
      dispose(): void {
        if (alive && !self.disposed) self.wasm.lt_accuracy_delete(acc);
        alive = false;
      },
    };
  }

  accuracy(samples: Float64Array, solver: LambdaTwist): AccuracyReport {
    if (solver === undefined)
      throw new LambdaTwistError('INVALID_ARGUMENT', 'accuracy(samples, solver) needs a solver (init())');
    const run = this.createAccuracyRun(solver);
    try {
      run.addSamples(samples);
      return run.report();
    } finally {
      run.dispose();
    }
  }

  dispose(): void {
    this.disposed = true;
  }
}

/** The packaged evaluation module's URL (a literal, so that bundlers see and emit the file). */
export function evalWasmUrl(): URL {
  return new URL('../lambdatwist-eval.wasm', import.meta.url);
}

/** Loads the evaluation module (compiled once per URL; an instance and memory of its own per call). */
export async function initEval(options: EvalOptions | null = {}): Promise<Evaluation> {
  const source: WasmSource = options?.wasm ?? (await cachedModule(evalWasmUrl()));
  const { exports, grown } = await loadModule<EvalExports>(source, EVAL_REQUIRED, 'lambdatwist evaluation module');
  return new EvaluationModule(exports, grown);
}

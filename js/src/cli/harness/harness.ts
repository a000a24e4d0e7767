// The bench harness: every row of a table runs as a job, the jobs of a group (a dataset, a
// case, a sigma) in interleaved rounds, group after group; the warm-up before the timed calls;
// and the shape of a bench of trials, so that a scenario file says only what its rows solve and
// how its tables read. The session every bench runs in is session.ts.

import { LambdaTwistError } from '../../errors.js';
import { trialReportHtml, trialReportText, type TrialReporter, type TrialResult } from './format.js';

/** Progress callback: (label, done, total). */
export type BenchProgress = (label: string, done: number, total: number) => void;

/**
 * One row of a table (or several, e.g. the Python peers of one process), run in rounds so that
 * the harness interleaves every row's work: round r of every job, then round r + 1, so that a
 * change in the machine's load hits every row alike. `finish` collects what the rounds left
 * (untimed), scores it and builds the row(s).
 */
export interface Job<Row> {
  /** What the progress line says while it runs. */
  label: string;
  round(r: number, rounds: number): void | Promise<void>;
  finish(): Row[] | Promise<Row[]>;
}

/** The rows a job makes. */
export type RowOf<J> = J extends Job<infer Row> ? Row : never;

/** A job whose every round is one timed pass over all its samples (ns per solve). */
export function passJob<Row>(
  label: string,
  pass: () => number | Promise<number>,
  finish: (passes: number[]) => Row[] | Promise<Row[]>,
): Job<Row> {
  const passes: number[] = [];
  return {
    label,
    async round() {
      passes.push(await pass());
    },
    finish: () => finish(passes),
  };
}

/** A job whose round r solves the r-th part of its `count` trials: [from, to). */
export function trialJob<Row>(
  label: string,
  count: number,
  run: (from: number, to: number) => void | Promise<void>,
  finish: () => Row[] | Promise<Row[]>,
): Job<Row> {
  return {
    label,
    round: (r, rounds) => run(Math.floor((r * count) / rounds), Math.floor(((r + 1) * count) / rounds)),
    finish,
  };
}

/**
 * A job of one call per trial, timed inside `call`: `warmup` untimed calls first (warmUp), then
 * `reset` (what they counted is forgotten; what they wrote, the timed calls write again), then
 * round r calls the r-th part of the `count` trials.
 */
export function callJob<Row>(spec: {
  label: string;
  count: number;
  warmup: number;
  call(k: number): void;
  reset?(): void;
  finish(): Row[] | Promise<Row[]>;
}): Job<Row> {
  warmUp(spec.count, spec.call, spec.warmup);
  spec.reset?.();
  const run = (from: number, to: number) => {
    for (let k = from; k < to; ++k) spec.call(k);
  };
  return trialJob(spec.label, spec.count, run, spec.finish);
}

/** What a call timed around it returned: its value (null if it threw), ms, the error's code. */
export type Timed<T> = { value: T | null; ms: number; error?: string };

/** `call` timed around it (ms); a LambdaTwistError becomes its code, anything else is rethrown. */
export function timedCall<T>(call: () => T): Timed<T> {
  const t0 = performance.now();
  try {
    const value = call();
    return { value, ms: performance.now() - t0 };
  } catch (e) {
    const ms = performance.now() - t0;
    if (!(e instanceof LambdaTwistError)) throw e;
    return { value: null, ms, error: e.code };
  }
}

/** A row that could not run: no rounds, its rows (with the reason as their note). */
export function noJob<Row>(label: string, rows: () => Row[]): Job<Row> {
  return { label, round: () => undefined, finish: rows };
}

// Untimed calls before the timed ones are capped at this long, however many were asked for.
const WARMUP_MS = 500;

/**
 * Untimed calls before the timed ones, so that the module and the JIT are warm: `calls` of
 * `solve` over the `count` problems in turn, or until WARMUP_MS have been spent.
 */
export function warmUp(count: number, solve: (k: number) => void, calls: number): void {
  const t0 = performance.now();
  for (let i = 0; i < calls && performance.now() - t0 < WARMUP_MS; ++i) solve(i % count);
}

/** How often a row's calls threw each error code, and that as a note's text ("3 NO_MODEL, 1 DEGENERATE"). */
export function errorCounts(): { add(code: string): void; clear(): void; text(): string } {
  const counts = new Map<string, number>();
  return {
    add: (code) => counts.set(code, (counts.get(code) ?? 0) + 1),
    clear: () => counts.clear(),
    text: () => [...counts].map(([code, n]) => `${n} ${code}`).join(', '),
  };
}

/**
 * Runs the groups one after the other: a group's jobs are made (and warmed up) when it starts,
 * then run in `rounds` interleaved rounds, then finished. Each group's rows come out in
 * `order` (by their solver), go through `finished` and then to `onRow`.
 */
export async function runGroups<G, J extends Job<{ solver: string }>>(
  groups: readonly G[],
  spec: {
    rounds: number;
    /** What a round is called in the progress labels ('pass', 'round'). */
    unit: string;
    order: readonly string[];
    progress?: BenchProgress;
    jobs(group: G, index: number): J[] | Promise<J[]>;
    /** A last look across the group's rows (and its jobs), before they are reported. */
    finished?(group: G, rows: RowOf<J>[], jobs: J[]): void;
    onRow?(group: G, row: RowOf<J>): void;
  },
): Promise<RowOf<J>[][]> {
  type Row = RowOf<J>;
  const out: Row[][] = [];
  for (const [g, group] of groups.entries()) {
    const jobs = await spec.jobs(group, g);
    const total = groups.length * spec.rounds * jobs.length;
    for (let r = 0; r < spec.rounds; ++r) {
      for (const [j, job] of jobs.entries()) {
        spec.progress?.(
          `${job.label} (${spec.unit} ${r + 1} of ${spec.rounds})`,
          (g * spec.rounds + r) * jobs.length + j,
          total,
        );
        await job.round(r, spec.rounds);
      }
    }
    const rows: Row[] = [];
    for (const job of jobs) rows.push(...((await job.finish()) as Row[]));
    rows.sort((a, b) => spec.order.indexOf(a.solver) - spec.order.indexOf(b.solver));
    spec.finished?.(group, rows, jobs);
    for (const row of rows) spec.onRow?.(group, row);
    out.push(rows);
  }
  return out;
}

/** A row of a bench of trials: its estimator's label and solver, its figures (where it ran), its note. */
export interface TrialRow<Solver extends string = string> {
  name: string;
  solver: Solver;
  note: string;
}

/** The row of `solver` under its label, with `figures` (none where it did not run) and its note. */
export function trialRow<Solver extends string, Figures extends object>(
  labels: Record<Solver, string>,
  solver: Solver,
  figures: Figures,
  note: string,
): TrialRow<Solver> & Figures {
  return { name: labels[solver], solver, ...figures, note };
}

// The rounds of a group of a bench of trials: each row's trials in fifths, interleaved across rows.
const TRIAL_ROUNDS = 5;

/**
 * runGroups for a bench of trials: TRIAL_ROUNDS rounds a group, called 'round' in the labels;
 * the progress and the rows go to the bench's options, each row with its group's `name`.
 */
export function runTrialGroups<G, Row extends { solver: string }, J extends Job<Row>>(
  groups: readonly G[],
  o: { progress?: BenchProgress; onRow?: (group: string, row: Row) => void },
  spec: {
    order: readonly string[];
    /** The group's name in the rows' lines. */
    name(group: G): string;
    jobs(group: G, index: number): J[] | Promise<J[]>;
    finished?(group: G, rows: Row[], jobs: J[]): void;
  },
): Promise<Row[][]> {
  return runGroups<G, J>(groups, {
    ...spec,
    rounds: TRIAL_ROUNDS,
    unit: 'round',
    progress: o.progress,
    onRow: (g, row) => o.onRow?.(spec.name(g), row),
  }) as Promise<Row[][]>;
}

/** What a bench of trials is given to run. */
export interface TrialBenchOptions<Solver extends string, Row> {
  /** Trials per group. */
  trials: number;
  seed: number;
  solvers: Solver[];
  /** --full: the counts of docs/benchmarks.md. */
  full: boolean;
  /** A non-negative integer option of the bench's own (`options`), or the fallback. */
  option(key: string, fallback: number): number;
  progress?: BenchProgress;
  /** Called with each row as its group is finished (the group as its label says it). */
  onRow?(group: string, row: Row): void;
}

/**
 * A bench of seeded trials in groups (the PnP cases, the marker's sigmas, ...): a command of
 * its own, `lambdatwist <command>`, and a table of `lambdatwist bench` (after the P3P tables,
 * `--<key>-trials N` (or its unit), 0 skipping it; its result under "<key>" in --json,
 * bench-<key>.json).
 */
export interface TrialBench<Solver extends string, Result, Row> {
  command: string;
  key: string;
  /** Its name in `lambdatwist bench`'s lines on stderr ("PnP", "marker"). */
  title: string;
  /**
   * What a trial is called in the options (default 'trials'): `--<unit> N` of its command,
   * `--<key>-<unit> N` of `lambdatwist bench` ('sequences': --sequences, --track-sequences).
   */
  unit?: string;
  /** The usage after `lambdatwist <command> [--<unit> N] [--full] ...`: what it runs. */
  usage: string;
  solvers: readonly Solver[];
  /** Trials per group: by default and with --full. */
  trials: { default: number; full: number };
  /** Options of its own, each taking a non-negative integer (default none). */
  options?: string[];
  run(o: TrialBenchOptions<Solver, Row>): Promise<Result>;
  text(r: Result): string;
  html(r: Result): string;
  /** What the line of a finished row says on stderr. */
  rowLine(row: Row): string;
}

/** What a bench of trials says of itself: all but its outputs, its report (TrialReporter) instead. */
export interface TrialBenchSpec<Solver extends string, Result extends TrialResult, Row extends TrialRow<Solver>>
  extends Omit<TrialBench<Solver, Result, Row>, 'text' | 'html' | 'rowLine'>,
    TrialReporter<Result, Row> {
  /** The figures of a row that ran, in its line on stderr (one that did not shows its note). */
  summary(row: Row): string;
}

/** A bench of trials whose text and report.html section are its report, its rows' lines their summary. */
export function trialBench<Solver extends string, Result extends TrialResult, Row extends TrialRow<Solver>>(
  spec: TrialBenchSpec<Solver, Result, Row>,
): TrialBench<Solver, Result, Row> {
  return {
    ...spec,
    text: (r) => trialReportText(spec, r),
    html: (r) => trialReportHtml(spec, r),
    rowLine: (row) => (spec.ran(row) ? spec.summary(row) : row.note),
  };
}

// The shape of a bench of trials, so that a bench file says only what its rows solve and how its
// tables read: its rows, its options, its groups run in rounds, and the bench as a command and a
// table of lambdatwist bench, its outputs made from its report (trial-report.ts).
import { runGroups, type BenchProgress, type Job } from './harness.js';
import { trialReportHtml, trialReportText, type TrialReporter, type TrialResult } from './trial-report.js';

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
    name(group: NoInfer<G>): string;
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

/** The solvers of a bench's labels (its rows' estimators by solver), in their order: its tables' rows' order. */
const solversOf = <Solver extends string>(labels: Record<Solver, string>): Solver[] => Object.keys(labels) as Solver[];

/**
 * What a bench of trials says of itself: all but its outputs, its report (TrialReporter) instead,
 * and its solvers as the keys of its labels.
 */
export interface TrialBenchSpec<Solver extends string, Result extends TrialResult, Row extends TrialRow<Solver>>
  extends Omit<TrialBench<Solver, Result, Row>, 'solvers' | 'text' | 'html' | 'rowLine'>,
    TrialReporter<Result, Row> {
  labels: Record<Solver, string>;
  /** The figures of a row that ran, in its line on stderr (one that did not shows its note). */
  summary(row: Row): string;
}

/** A bench of trials whose text and report.html section are its report, its rows' lines their summary. */
export function trialBench<Solver extends string, Result extends TrialResult, Row extends TrialRow<Solver>>(
  spec: TrialBenchSpec<Solver, Result, Row>,
): TrialBench<Solver, Result, Row> {
  return {
    ...spec,
    solvers: solversOf(spec.labels),
    text: (r) => trialReportText(spec, r),
    html: (r) => trialReportHtml(spec, r),
    rowLine: (row) => (spec.ran(row) ? spec.summary(row) : row.note),
  };
}

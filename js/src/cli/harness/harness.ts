// The bench harness: every row of a table runs as a job, the jobs of a group (a dataset, a
// case, a sigma) in interleaved rounds, group after group; the warm-up before the timed calls.
// The shape of a bench of trials is trial-bench.ts, the session every bench runs in session.ts.

import { LambdaTwistError } from '../../errors.js';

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

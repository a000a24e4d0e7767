#!/usr/bin/env node
// lambdatwist: the native tool's generate and accuracy, through the wasm module, with the same
// flags, output and JSON keys (the report text itself comes from the same C++ scorer).
import { closeSync, openSync, readSync, fstatSync, writeSync } from 'node:fs';
import { DATASETS, SAMPLE_BYTES, bytesToSamples, samplesToBytes, type DatasetName } from '../eval/dataset.js';
import { LambdaTwistError } from '../errors.js';
import { init, type LambdaTwist } from '../solver.js';
import { initEval, type Evaluation } from '../eval/evaluation.js';
import { SOLVERS, formatHtmlSection, formatJson, formatText, runBench, type SolverName } from './bench-p3p.js';
import { pnpBench } from './bench-pnp.js';
import { markerBench } from './bench-marker.js';
import { trackBench } from './bench-track.js';
import { calibBench } from './bench-calib.js';
import type { BenchProgress } from './harness/harness.js';
import type { TrialBench } from './harness/trial-bench.js';
import { ReportError, reportHtml } from './harness/report-html.js';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';

// The benches of trials, each a command of its own and, in this order, a table of `lambdatwist
// bench` after the P3P tables.
type AnyTrialBench = TrialBench<string, unknown, unknown>;
const TRIAL_BENCHES: AnyTrialBench[] = [pnpBench, markerBench, trackBench, calibBench];

// What a bench's trials are called in its options: --trials, or e.g. --sequences.
const unitOf = (b: AnyTrialBench) => b.unit ?? 'trials';

// The defaults keep `npm run bench` near a minute on 2 cores; --full gives the counts of
// docs/benchmarks.md. Samples of the P3P table's slow peers (opencv.js, Python): the first of
// each dataset's.
const PEER_SAMPLES = { generic: 5000, other: 2500 };
const PEER_SAMPLES_FULL = { generic: 100_000, other: 10_000 };

// A bench of trials in the usage: its command and options, then what it runs and its solvers.
function trialUsage(b: AnyTrialBench): string {
  const options = (b.options ?? []).map((o) => ` [--${o} N]`).join('');
  const indent = '\n             ';
  return (
    `  ${b.command.padEnd(10)} [--${unitOf(b)} N]${options} [--full] [--seed S] [--solvers LIST] [--json] [--out DIR] [--quiet]` +
    `${indent}${b.usage.split('\n').join(indent)}. Solvers: ${b.solvers.join(', ')}`
  );
}

const USAGE = `usage: lambdatwist <command> [options]

commands:
  generate   --dataset NAME --samples N --seed S --output FILE
  accuracy   (--input FILE | --dataset NAME --samples N --seed S) [--json]
  bench      [--dataset NAME --samples N | --input FILE] [--seed S] [--repeat K] [--full]
             [--solvers LIST] [--peer-samples N] [--json] [--out DIR] [--quiet]
             Tables 1-2 and Fig. 2 of the paper for lambdatwist and its peers; with no
             dataset: generic (2*10^5; --full 10^6) and each stress dataset (2*10^4; --full
             10^5); the slow peers on the first --peer-samples (default ${PEER_SAMPLES.generic} of generic and
             ${PEER_SAMPLES.other} of the others; --full ${PEER_SAMPLES_FULL.generic} and ${PEER_SAMPLES_FULL.other}). Solvers: ${SOLVERS.join(', ')}
             Then the tables of ${TRIAL_BENCHES.map((b) => b.command).join(', ')}, in that order, with all
             their solvers (${TRIAL_BENCHES.map((b) => `--${b.key}-${unitOf(b)} N`).join(', ')}: each one's
             --trials or --sequences, with its defaults; 0 skips it). Timed passes are
             interleaved across rows; a line per finished row goes to stderr when it is not a
             terminal.
${TRIAL_BENCHES.map(trialUsage).join('\n')}

datasets: ${DATASETS.join(', ')} (default generic)
options: --simd | --no-simd (default: SIMD where the engine has it)
`;

class UsageError extends Error {}

interface Args {
  command: string;
  values: Map<string, string>;
  json: boolean;
  quiet: boolean;
  /** --full: the sample and trial counts of the figures in docs/benchmarks.md. */
  full: boolean;
  simd: boolean | 'auto';
}

const VALUED = [
  'dataset',
  'samples',
  'seed',
  'output',
  'input',
  'repeat',
  'solvers',
  'out',
  'peer-samples',
  'trials',
  ...TRIAL_BENCHES.flatMap((b) => [unitOf(b), `${b.key}-${unitOf(b)}`, ...(b.options ?? [])]),
];

function parseArgs(argv: string[]): Args {
  if (argv.length === 0) throw new UsageError('');
  const args: Args = { command: argv[0], values: new Map(), json: false, quiet: false, full: false, simd: 'auto' };
  if (['--help', '-h', 'help'].includes(args.command)) {
    process.stdout.write(USAGE);
    process.exit(0);
  }
  for (let i = 1; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--json') args.json = true;
    else if (a === '--quiet') args.quiet = true;
    else if (a === '--full') args.full = true;
    else if (a === '--simd') args.simd = true;
    else if (a === '--no-simd') args.simd = false;
    else if (a === '--help' || a === '-h') {
      process.stdout.write(USAGE);
      process.exit(0);
    } else if (a.startsWith('--')) {
      let key = a.slice(2);
      let value: string | undefined;
      const eq = key.indexOf('=');
      if (eq >= 0) {
        value = key.slice(eq + 1);
        key = key.slice(0, eq);
      } else if (i + 1 < argv.length) {
        value = argv[++i];
      } else {
        throw new UsageError(`--${key} needs a value`);
      }
      if (!VALUED.includes(key)) throw new UsageError(`unknown option --${key}`);
      args.values.set(key, value);
    } else {
      throw new UsageError(`unexpected argument '${a}'`);
    }
  }
  return args;
}

// The native tool's rule: strtod syntax (1e6 allowed), a non-negative integer up to 1e15.
function number(args: Args, key: string, fallback: number): number {
  const s = args.values.get(key);
  if (s === undefined) return fallback;
  const v = s.trim() === s && s !== '' ? Number(s) : NaN;
  if (!(v >= 0) || v > 1e15 || !Number.isInteger(v))
    throw new UsageError(`--${key} needs a non-negative integer, got '${s}'`);
  return v;
}

function dataset(args: Args): DatasetName {
  const name = args.values.get('dataset') ?? 'generic';
  if (!DATASETS.includes(name as DatasetName))
    throw new UsageError(`unknown dataset '${name}' (expected ${DATASETS.join(', ')})`);
  return name as DatasetName;
}

function sourceJson(args: Args): string {
  const input = args.values.get('input');
  if (input !== undefined) return `"input":"${input}",`;
  return `"dataset":"${dataset(args)}","seed":${number(args, 'seed', 1)},`;
}

const CHUNK = 65536;

function generate(ev: Evaluation, args: Args): void {
  const output = args.values.get('output');
  if (output === undefined) throw new UsageError('generate needs --output FILE');
  const name = dataset(args);
  const n = number(args, 'samples', 100000);
  const stream = ev.createSampleStream(name, number(args, 'seed', 1));
  let fd: number;
  try {
    fd = openSync(output, 'w');
  } catch {
    throw new UsageError(`cannot open ${output} for writing`);
  }
  try {
    for (let done = 0; done < n; done += CHUNK) {
      const bytes = samplesToBytes(stream.next(Math.min(CHUNK, n - done)));
      for (let off = 0; off < bytes.length; ) off += writeSync(fd, bytes, off);
    }
  } finally {
    closeSync(fd);
    stream.dispose();
  }
  process.stderr.write(`wrote ${n} ${name} samples to ${output}\n`);
}

function accuracy(ev: Evaluation, lt: LambdaTwist, args: Args): void {
  const run = ev.createAccuracyRun(lt);
  try {
    const input = args.values.get('input');
    if (input !== undefined) {
      let fd: number;
      try {
        fd = openSync(input, 'r');
      } catch {
        throw new UsageError(`cannot open ${input}`);
      }
      try {
        const size = fstatSync(fd).size;
        if (size % SAMPLE_BYTES !== 0) {
          throw new UsageError(
            `${input}: size ${size} bytes is not a multiple of ${SAMPLE_BYTES} (30 float64 per sample)`,
          );
        }
        const buf = new Uint8Array(CHUNK * SAMPLE_BYTES);
        for (let pos = 0; pos < size; ) {
          const want = Math.min(buf.length, size - pos);
          let got = 0;
          while (got < want) {
            const r = readSync(fd, buf, got, want - got, pos + got);
            if (r <= 0) throw new UsageError(`read from ${input} failed`);
            got += r;
          }
          run.addSamples(bytesToSamples(buf.subarray(0, want)));
          pos += want;
        }
      } finally {
        closeSync(fd);
      }
    } else {
      const n = number(args, 'samples', 100000);
      const stream = ev.createSampleStream(dataset(args), number(args, 'seed', 1));
      try {
        for (let done = 0; done < n; done += CHUNK) run.addSamples(stream.next(Math.min(CHUNK, n - done)));
      } finally {
        stream.dispose();
      }
    }
    const text = args.json ? `${run.format(true, sourceJson(args))}\n` : run.format(false);
    process.stdout.write(text);
  } finally {
    run.dispose();
  }
}

async function progressBar(quiet: boolean) {
  if (quiet || !process.stderr.isTTY) return undefined;
  try {
    const name = 'cli-progress';
    const { default: cliProgress } = (await import(/* @vite-ignore */ name)) as {
      default: typeof import('cli-progress');
    };
    const bar = new cliProgress.SingleBar(
      { stream: process.stderr, format: '{bar} {percentage}% | {label}', clearOnComplete: true, hideCursor: true },
      cliProgress.Presets.shades_classic,
    );
    let started = false;
    return {
      update(label: string, done: number, total: number) {
        if (!started) {
          bar.start(total, done, { label });
          started = true;
        }
        bar.setTotal(total);
        bar.update(done, { label });
      },
      stop() {
        if (started) bar.stop();
      },
    };
  } catch {
    return undefined; // without the library the bench simply runs quietly
  }
}

// --solvers LIST (comma-separated; default: all), each checked against the command's solvers;
// all of them where the list is another table's (lambdatwist bench's --solvers is the P3P one's).
function solverList<T extends string>(args: Args, all: readonly T[], fromArgs = true): T[] {
  const solvers = ((fromArgs ? args.values.get('solvers') : undefined) ?? all.join(','))
    .split(',')
    .map((x) => x.trim())
    .filter(Boolean);
  for (const s of solvers)
    if (!all.includes(s as T)) throw new UsageError(`unknown solver '${s}' (expected ${all.join(', ')})`);
  return solvers as T[];
}

async function bench(args: Args): Promise<void> {
  const solvers = solverList<SolverName>(args, SOLVERS);
  const input = args.values.get('input');
  const seed = number(args, 'seed', 1);
  const repeat = Math.max(1, number(args, 'repeat', 3));
  let suite: { name: DatasetName; samples: number }[];
  let fromFile: Float64Array | undefined;
  if (input !== undefined) {
    let bytes: Uint8Array;
    try {
      bytes = readFileSync(input);
    } catch {
      throw new UsageError(`cannot open ${input}`);
    }
    if (bytes.length % SAMPLE_BYTES !== 0)
      throw new UsageError(
        `${input}: size ${bytes.length} bytes is not a multiple of ${SAMPLE_BYTES} (30 float64 per sample)`,
      );
    fromFile = bytesToSamples(bytes);
    suite = [{ name: 'generic', samples: fromFile.length / 30 }];
  } else if (args.values.has('dataset')) {
    const d = dataset(args);
    suite = [{ name: d, samples: number(args, 'samples', defaultSamples(d, args.full)) }];
  } else {
    const n = args.values.has('samples') ? number(args, 'samples', 0) : undefined;
    suite = DATASETS.map((d) => ({ name: d, samples: n ?? defaultSamples(d, args.full) }));
  }
  const tables = TRIAL_BENCHES.map((b) => ({
    b,
    trials: number(args, `${b.key}-${unitOf(b)}`, trialDefault(b, args)),
  }));
  await timedBench(
    args,
    'bench',
    async (progress, lines) => {
      const ev = await initEval();
      let result: Awaited<ReturnType<typeof runBench>>;
      try {
        result = await runBench(
          {
            datasets: suite,
            input,
            seed,
            repeat,
            solvers,
            peerSamples: args.values.has('peer-samples')
              ? number(args, 'peer-samples', 0)
              : (d) => (args.full ? PEER_SAMPLES_FULL : PEER_SAMPLES)[d === 'generic' ? 'generic' : 'other'],
            progress,
            onRow: lines
              ? (row) =>
                  lines(
                    `${row.dataset}: ${row.name}`,
                    row.median_ns === null ? row.note : `${row.median_ns.toFixed(1)} ns, ${row.failures} failures`,
                  )
              : undefined,
          },
          (d, n) => fromFile ?? ev.generate(d, n, seed),
        );
      } finally {
        ev.dispose();
      }
      const more: { b: AnyTrialBench; result: unknown }[] = [];
      for (const { b, trials } of tables) {
        if (trials > 0) more.push({ b, result: await runTrialBench(b, args, trials, progress, lines, `${b.title} `) });
      }
      return { result, more };
    },
    ({ result, more }) => {
      const p3pJson = formatJson(result); // one object and a newline, with no key of the other tables
      if (args.json) {
        // The other tables' results are the object's last keys.
        const keys = more.map(({ b, result: r }) => `,"${b.key}":${JSON.stringify(r)}`).join('');
        process.stdout.write(keys ? `${p3pJson.slice(0, -2)}${keys}}\n` : p3pJson);
      } else {
        process.stdout.write(formatText(result) + more.map(({ b, result: r }) => b.text(r)).join(''));
      }
      writeOutputs(args, reportHtml([formatHtmlSection(result), ...more.map(({ b, result: r }) => b.html(r))]), {
        'bench.json': p3pJson,
        ...Object.fromEntries(more.map(({ b, result: r }) => [`bench-${b.key}.json`, `${JSON.stringify(r)}\n`])),
      });
    },
  );
}

// The default sample counts (--full: those of docs/benchmarks.md).
function defaultSamples(d: DatasetName, full: boolean): number {
  if (d === 'generic') return full ? 1_000_000 : 200_000;
  return full ? 100_000 : 20_000;
}

function trialDefault(b: AnyTrialBench, args: Args): number {
  return args.full ? b.trials.full : b.trials.default;
}

// A bench of trials with the command's options; each finished row's line prefixed by `prefix`
// and its group.
function runTrialBench(
  b: AnyTrialBench,
  args: Args,
  trials: number,
  progress: BenchProgress | undefined,
  lines: RowLines,
  prefix: string,
): Promise<unknown> {
  return b.run({
    trials,
    seed: number(args, 'seed', 1),
    solvers: solverList(args, b.solvers, args.command === b.command),
    full: args.full,
    option: (key, fallback) => number(args, key, fallback),
    progress,
    onRow: lines
      ? (group, row) => lines(`${prefix}${group}: ${(row as { name: string }).name}`, b.rowLine(row))
      : undefined,
  });
}

// A line per finished row on stderr (when there is no progress bar: stderr not a terminal).
function rowLines(off: boolean, started: number): ((what: string, result: string) => void) | undefined {
  if (off) return undefined;
  return (what, result) =>
    process.stderr.write(`[${((performance.now() - started) / 1000).toFixed(1)} s] ${what}: ${result}\n`);
}

type RowLines = ReturnType<typeof rowLines>;

// The frame of every bench command: a progress bar on a terminal, else a line per finished row
// on stderr (none with --quiet); the run; its output; then the total time.
async function timedBench<R>(
  args: Args,
  command: string,
  run: (progress: BenchProgress | undefined, lines: RowLines) => Promise<R>,
  output: (result: R) => void,
): Promise<void> {
  const started = performance.now();
  const bar = await progressBar(args.quiet);
  const lines = rowLines(args.quiet || !!bar, started);
  let result: R;
  try {
    result = await run(bar ? (label, done, total) => bar.update(label, done, total) : undefined, lines);
  } finally {
    bar?.stop();
  }
  output(result);
  if (!args.quiet)
    process.stderr.write(
      `lambdatwist ${command}: finished in ${((performance.now() - started) / 1000).toFixed(1)} s\n`,
    );
}

// --out DIR: report.html and the JSON files.
function writeOutputs(args: Args, html: string, json: Record<string, string>): void {
  const out = args.values.get('out');
  if (out === undefined) return;
  mkdirSync(out, { recursive: true });
  writeFileSync(path.join(out, 'report.html'), html);
  for (const [name, text] of Object.entries(json)) writeFileSync(path.join(out, name), text);
  if (!args.quiet) process.stderr.write(`wrote ${path.join(out, 'report.html')}\n`);
}

// lambdatwist bench-pnp, bench-marker, ...: one bench of trials on its own.
async function trialBench(args: Args, b: AnyTrialBench): Promise<void> {
  solverList(args, b.solvers);
  const unit = unitOf(b);
  for (const other of new Set(TRIAL_BENCHES.map(unitOf)))
    if (other !== unit && args.values.has(other)) throw new UsageError(`${b.command} takes --${unit}, not --${other}`);
  const trials = number(args, unit, trialDefault(b, args));
  if (trials < 1) throw new UsageError(`--${unit} needs at least 1`);
  await timedBench(
    args,
    b.command,
    (progress, lines) => runTrialBench(b, args, trials, progress, lines, ''),
    (result) => {
      const json = `${JSON.stringify(result)}\n`;
      process.stdout.write(args.json ? json : b.text(result));
      writeOutputs(args, reportHtml([b.html(result)]), { [`bench-${b.key}.json`]: json });
    },
  );
}

async function main(argv: string[]): Promise<number> {
  let args: Args;
  try {
    args = parseArgs(argv);
    const trial = TRIAL_BENCHES.find((b) => b.command === args.command);
    if (!['generate', 'accuracy', 'bench'].includes(args.command) && !trial) {
      throw new UsageError(`unknown command '${args.command}'\n${USAGE}`);
    }
    if (args.command === 'bench') {
      await bench(args);
      return 0;
    }
    if (trial) {
      await trialBench(args, trial);
      return 0;
    }
    const ev = await initEval();
    if (args.command === 'generate') {
      generate(ev, args);
    } else {
      const lt = await init({ simd: args.simd });
      accuracy(ev, lt, args);
      lt.dispose();
    }
    ev.dispose();
    return 0;
  } catch (e) {
    if (e instanceof UsageError) {
      process.stderr.write(e.message ? `lambdatwist: ${e.message}\n` : USAGE);
      return 2;
    }
    if (e instanceof LambdaTwistError || e instanceof ReportError) {
      process.stderr.write(`lambdatwist: ${e.message}\n`);
      return 2;
    }
    throw e;
  }
}

process.exitCode = await main(process.argv.slice(2));

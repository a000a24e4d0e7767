// lambdatwist bench: its scoring on hand-made peer output, and the whole command end to end.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { initEval } from '../../dist/eval/index.js';
import { SOLVERS, scorePoses } from '../../dist/cli/bench-p3p.js';
import { POSELIB_ABSENT, peersTool } from '../../dist/cli/harness/native.js';
import { runBenchJson, runCommand, tableArgs } from './bench-helpers.js';
import { root } from './helpers.js';

describe("bench scoring (the paper's post-processing, then Table 1)", () => {
  it('counts a known failure, a duplicate, an invalid pose and NaN correctly', async () => {
    const ev = await initEval();
    const samples = ev.generate('generic', 5, 21);
    const poses = new Float64Array(5 * 76);
    const counts = new Uint8Array(5);
    const truth = (i: number, slot: number) => {
      poses.set(samples.subarray(30 * i + 18, 30 * i + 27), 76 * i + 19 * slot);
      poses.set(samples.subarray(30 * i + 27, 30 * i + 30), 76 * i + 19 * slot + 9);
    };
    truth(0, 0);
    counts[0] = 1; // exact: success
    truth(1, 0);
    poses[76 + 9] += 1e-3;
    counts[1] = 1; // t off by 1e-3: failure
    truth(2, 0);
    truth(2, 1);
    counts[2] = 2; // the truth twice: a duplicate
    truth(3, 0);
    truth(3, 1);
    for (let k = 0; k < 9; ++k) poses[3 * 76 + 19 + k] *= 1.1;
    counts[3] = 2; // + non-SO(3)
    truth(4, 0);
    poses[4 * 76 + 4] = NaN;
    counts[4] = 1; // NaN: invalid, and a failure
    const { report, errors } = scorePoses(ev, samples, poses, counts);
    expect(report.samples).toBe(5);
    expect(report.successes).toBe(3);
    expect(report.failures).toBe(2);
    expect(report.duplicates).toBe(1);
    expect(report.invalid).toBe(2);
    expect(report.unique).toBe(4);
    expect(report.solutions).toBe(7);
    expect(errors[0]).toBe(0);
    expect(errors[1]).toBeCloseTo(1e-3, 12);
    expect(errors[4]).toBe(Infinity);
    ev.dispose();
  });
});

// PoseLib's native row needs lambdatwist-peers, which CMake builds only where it found a PoseLib
// source tree (POSELIB_DIR): a clone on its own has none, and that row then says how to add it.
const POSELIB_NATIVE = peersTool() !== null;
// A row that did not run because its optional peer is absent (checked by its own test below).
const absentPeer = (row: { solver: string }) => row.solver === 'poselib-native' && !POSELIB_NATIVE;

type Row = {
  dataset: string;
  solver: string;
  samples: number;
  successes: number;
  failures: number;
  scale_free_failures: number;
  unique: number;
  duplicates: number;
  invalid: number;
  mean_ns: number;
  median_ns: number;
  min_ns: number;
  max_ns: number;
  note: string;
};
type Solver = (typeof SOLVERS)[number];
// The P3P table of the end-to-end run: every solver on every dataset.
const P3P_ARGS = ['--samples', '2000', '--repeat', '2'];
let benchResult: { seed: number; rows: Row[] } | undefined;
// The first test's run; if that test failed before keeping it, the same command again.
function ranBench() {
  if (!benchResult) {
    benchResult = runBenchJson({}, P3P_ARGS).result;
  }
  return benchResult!;
}

// The documentation: README.md, then docs/*.md (the measured tables are in docs/benchmarks.md).
function docs(): { file: string; text: string }[] {
  const dir = path.join(root, 'docs');
  return [
    'README.md',
    ...readdirSync(dir)
      .filter((f) => f.endsWith('.md'))
      .sort()
      .map((f) => path.join('docs', f)),
  ].map((file) => ({ file, text: readFileSync(path.join(root, file), 'utf8') }));
}
// The documentation's tables, parsed: rows by their first cell's first word, columns by header.
// The title must occur in exactly one file, once.
function docTable(title: string): { header: string[]; rows: Record<string, string[]> } {
  const found = docs().filter((d) => d.text.includes(title));
  expect(
    found.map((d) => d.file),
    `the one doc file with a table after "${title}"`,
  ).toHaveLength(1);
  const { text } = found[0];
  const at = text.indexOf(title);
  expect(text.indexOf(title, at + 1), `"${title}" twice in ${found[0].file}`).toBe(-1);
  const lines = text.slice(at).split('\n');
  const first = lines.findIndex((l) => l.startsWith('|'));
  const cells = (l: string) =>
    l
      .split('|')
      .slice(1, -1)
      .map((c) => c.trim());
  const header = cells(lines[first]);
  const rows: Record<string, string[]> = {};
  for (const line of lines.slice(first + 2)) {
    if (!line.startsWith('|')) break;
    const row = cells(line);
    rows[row[0].split(' ')[0]] = row;
  }
  return { header, rows };
}
// The first count in a cell ("53 / 6", "367 / – (3,656 / 48)¹", "4,849").
function firstCount(cell: string, what: string): number {
  const m = /^(\d[\d,]*)/.exec(cell);
  expect(m, `docs ${what}: "${cell}"`).not.toBeNull();
  return Number(m![1].replace(/,/g, ''));
}
const PAPER_DATASETS = ['generic', 'narrow', 'near-degenerate', 'wide-depth'];
// Each peer's column in the table of the hard datasets (docs/benchmarks.md).
const HARD_COLUMN: Partial<Record<Solver, string>> = {
  'poselib-native': 'PoseLib C++ (10⁶)',
  'opencvjs-ap3p': 'opencv.js AP3P',
  'opencvjs-p3p': 'opencv.js P3P',
  'opencv-ap3p': 'OpenCV AP3P',
  'opencv-p3p': 'OpenCV P3P',
  'poselib-p3p': 'PoseLib (Python)',
};

describe('lambdatwist bench', () => {
  it('bench --samples 2000 --json runs end to end with every row, and writes report.html', () => {
    const { result, out } = runBenchJson({}, P3P_ARGS);
    expect(result.rows.length).toBe(6 * SOLVERS.length); // six datasets
    for (const row of result.rows) {
      for (const key of ['name', 'samples', 'mean_ns', 'successes', 'failures', 'unique', 'duplicates', 'invalid']) {
        expect(row, `${row.name}: ${row.note}`).toHaveProperty(key);
      }
      if (absentPeer(row)) {
        expect(row.note).toBe(POSELIB_ABSENT);
        expect(row.mean_ns).toBeNull();
        continue;
      }
      // Every other peer ran here (npm packages and PyPI are reachable on this machine).
      expect(typeof row.mean_ns, `${row.dataset} ${row.name}: ${row.note}`).toBe('number');
      expect(row.samples).toBe(2000);
      expect(row.successes + row.failures).toBe(row.samples);
    }
    // lambdatwist rows agree with each other exactly (one core, one scorer).
    for (const ds of ['generic', 'narrow', 'near-degenerate', 'wide-depth', 'extreme-depth', 'narrow-far']) {
      const lt = result.rows.filter(
        (x: { dataset: string; solver: string }) => x.dataset === ds && x.solver.startsWith('lt-'),
      );
      expect(new Set(lt.map((x: { failures: number; unique: number }) => `${x.failures}/${x.unique}`)).size).toBe(1);
    }
    const html = readFileSync(path.join(out, 'report.html'), 'utf8');
    expect(html).toContain('Fig. 2a');
    expect(html).toContain('new Chart(');
    expect(JSON.parse(readFileSync(path.join(out, 'bench.json'), 'utf8')).rows.length).toBe(result.rows.length);
    benchResult = result;
  });

  // The same run's figures against docs/benchmarks.md's. Its tables count failures over the first 10^6
  // (lambdatwist's "Native accuracy" table) or the first P samples (the peers on the hard
  // datasets) of seed 1, and sample k does not depend on how many are asked for, so the run's
  // first 2,000 samples of seed 1 fail at most that often: a solver or scorer that got worse
  // would exceed it. Every solver is deterministic on a fixed input.
  it("lambdatwist's failures (absolute and scale-free) per dataset are at most the documented ones (docs/benchmarks.md), and the peers' on the hard datasets too", () => {
    const result = ranBench();
    expect(result.seed).toBe(1);
    const native = docTable('Native accuracy on 10⁶ samples per dataset');
    expect(native.header.slice(0, 3)).toEqual(['dataset', 'failures', 'scale-free']);
    const hard = docTable("The hard datasets on today's solver");
    const datasets = [...new Set(result.rows.map((x: Row) => x.dataset))] as string[];
    expect(datasets).toEqual(expect.arrayContaining(PAPER_DATASETS));
    for (const ds of datasets) {
      const rows = result.rows.filter((x: Row) => x.dataset === ds);
      expect(rows.map((x: Row) => x.solver).sort(), ds).toEqual([...SOLVERS].sort());
      const figures = native.rows[ds];
      expect(figures, `docs "Native accuracy" has no row for ${ds}`).toBeDefined();
      for (const row of rows) {
        const what = `${ds} / ${row.solver}`;
        if (absentPeer(row)) continue;
        expect(row.samples).toBeLessThanOrEqual(1_000_000); // a prefix of the documented samples
        if (row.solver.startsWith('lt-')) {
          expect(row.failures, what).toBeLessThanOrEqual(firstCount(figures[1], `${ds} failures`));
          expect(row.scale_free_failures, what).toBeLessThanOrEqual(firstCount(figures[2], `${ds} scale-free`));
        } else if (hard.rows[ds]) {
          const col = hard.header.indexOf(HARD_COLUMN[row.solver as Solver] ?? '?');
          expect(col, `${what}: a column in the documented hard-dataset table`).toBeGreaterThan(0);
          expect(row.failures, what).toBeLessThanOrEqual(firstCount(hard.rows[ds][col], `${ds} ${hard.header[col]}`));
        }
      }
    }
  });

  // Where CMake found a PoseLib tree the tool must exist (an absent row never hides a failed
  // build); either way the row is in the table, with figures or with the way to add them.
  it("PoseLib's native row: figures where lambdatwist-peers is built, else how to add it", () => {
    const cache = path.join(root, 'build', 'native', 'CMakeCache.txt');
    expect(existsSync(cache), 'npm test configures build/native first').toBe(true);
    const dir = /^POSELIB_DIR:PATH=(.*)$/m.exec(readFileSync(cache, 'utf8'))?.[1] ?? '';
    const found = dir !== '' && existsSync(path.join(dir, 'PoseLib', 'solvers', 'p3p.cc'));
    expect(POSELIB_NATIVE, `POSELIB_DIR=${dir}: a tree ${found ? 'found' : 'absent'}`).toBe(found);
    const rows = ranBench().rows.filter((x: Row) => x.solver === 'poselib-native');
    expect(rows.length).toBe(6);
    for (const row of rows) {
      if (POSELIB_NATIVE) {
        expect(row.mean_ns, row.note).toBeGreaterThan(0);
        expect(row.note).toMatch(/ratio lambdatwist\/PoseLib \d/);
      } else {
        expect(row.note).toBe(POSELIB_ABSENT);
        expect(row.successes).toBeNull();
      }
    }
  });

  it('peer rows are present and sane: poses from every sample, all solutions where the peer returns all', () => {
    const result = ranBench();
    for (const ds of new Set(result.rows.map((x: Row) => x.dataset)) as Set<string>) {
      const paper = PAPER_DATASETS.includes(ds);
      const rows: Row[] = result.rows.filter((x: Row) => x.dataset === ds);
      const lt = rows.find((x) => x.solver === 'lt-native')!;
      expect(lt.duplicates + lt.invalid, ds).toBe(0);
      // About 1.7 solutions per sample on the paper's datasets (1.1-1.25 on the hard ones).
      expect(lt.unique / lt.samples).toBeGreaterThan(paper ? 1.5 : 1);
      expect(lt.unique / lt.samples).toBeLessThan(2.1);
      for (const row of rows) {
        const what = `${ds} / ${row.solver}: ${row.note}`;
        if (absentPeer(row)) continue;
        expect(Number.isFinite(row.mean_ns) && row.mean_ns > 0, what).toBe(true);
        expect(row.median_ns, what).toBeGreaterThan(0);
        expect(row.min_ns, what).toBeLessThanOrEqual(row.max_ns);
        expect(row.duplicates, what).toBe(0);
        expect(row.scale_free_failures, what).toBeLessThanOrEqual(row.failures);
        const onePose = row.solver.startsWith('opencvjs-'); // solvePnP on four points: one pose per sample
        expect(row.unique, what).toBeLessThanOrEqual(onePose ? row.samples : 1.01 * lt.unique);
        if (!paper) continue; // the hard datasets: the documented figures above
        expect(row.successes, what).toBeGreaterThanOrEqual(0.95 * row.samples);
        if (onePose) expect(row.unique, what).toBeGreaterThanOrEqual(0.99 * row.samples);
        // solveP3P and PoseLib return every solution: lambdatwist's count to 1 %.
        else expect(Math.abs(row.unique - lt.unique), what).toBeLessThanOrEqual(0.01 * lt.unique);
        // Invalid poses (non-SO(3), negative depth) only from OpenCV's AP3P (measured 66 % there).
        if (row.solver !== 'opencv-ap3p') expect(row.invalid, what).toBe(0);
      }
    }
  });

  // Fig. 2b's per-sample times come from the pass that keeps the poses (the peers: with the pose
  // stores outside the timer): the middle of their distribution must sit near the timed passes'.
  // In a process of its own: opencv.js does not load under vitest's module loader. Against the
  // fastest of three passes (a pass that a busy neighbour slowed is not the one compared): the
  // ratio read 0.49-1.68 in eight runs beside a CPU-bound process here (against one pass: down to
  // 0.26); a lost timer (0 ns) or a unit slip (ns against us) is off by far more than 5x.
  it("the peers' per-sample times (Fig. 2b) agree with their timed passes within 5x", () => {
    const dist = pathToFileURL(path.join(root, 'dist')).href;
    const code = `const { runBench, TIME_BINS } = await import('${dist}/cli/bench-p3p.js');
const { initEval } = await import('${dist}/eval/index.js');
const ev = await initEval();
const r = await runBench({ datasets: [{ name: 'narrow', samples: 2000 }], seed: 1, repeat: 3,
  solvers: ['opencvjs-p3p', 'opencv-p3p', 'poselib-p3p'], peerSamples: 600 }, (d, n) => ev.generate(d, n, 1));
console.log(JSON.stringify({ bins: TIME_BINS, rows: r.rows.map(({ name, solver, min_ns, time_hist, note }) => ({ name, solver, min_ns, time_hist, note })) }));`;
    const p = spawnSync(process.execPath, ['--input-type=module', '-e', code], {
      encoding: 'utf8',
      maxBuffer: 1 << 24,
    });
    expect(p.status, p.stderr).toBe(0);
    const { bins, rows } = JSON.parse(p.stdout.trim().split('\n').pop()!);
    expect(rows.map((x: Row) => x.solver)).toEqual(['opencvjs-p3p', 'opencv-p3p', 'poselib-p3p']);
    for (const row of rows) {
      const h = row.time_hist as number[];
      expect(h, `${row.name}: ${row.note}`).toBeDefined();
      expect(
        h.reduce((a, b) => a + b, 0),
        row.name,
      ).toBeCloseTo(1, 6);
      let below = 0,
        k = 0;
      for (; k < h.length && below < 0.5; ++k) below += h[k];
      const medianNs = 10 ** (bins.from + k * bins.step);
      const what = `${row.name}: per-sample ~${medianNs.toFixed(0)} ns, fastest pass ${row.min_ns.toFixed(0)} ns`;
      expect(medianNs / row.min_ns, what).toBeGreaterThan(1 / 5);
      expect(medianNs / row.min_ns, what).toBeLessThan(5);
    }
  });

  it('interleaves the timed passes across rows: pass k of every row before pass k + 1 of any', async () => {
    const { runBench } = await import('../../dist/cli/bench-p3p.js');
    const { initEval } = await import('../../dist/eval/index.js');
    const ev = await initEval();
    const labels: string[] = [];
    const native = POSELIB_NATIVE ? 'poselib-native' : 'lt-native-batch';
    const solvers = ['lt-wasm-simd-single', 'lt-wasm-simd-batch', 'lt-native', native] as const;
    const r = await runBench(
      {
        datasets: [{ name: 'generic', samples: 500 }],
        seed: 3,
        repeat: 3,
        solvers: [...solvers],
        peerSamples: 100,
        progress: (label) => labels.push(label),
      },
      (d, n) => ev.generate(d, n, 3),
    );
    expect(r.rows.map((x: { solver: string }) => x.solver)).toEqual([...solvers]);
    const pass = (l: string) => Number(/\(pass (\d+) of 3\)/.exec(l)?.[1]);
    expect(labels.length).toBe(3 * solvers.length);
    expect(labels.map(pass)).toEqual([1, 1, 1, 1, 2, 2, 2, 2, 3, 3, 3, 3]);
    for (const row of r.rows) expect(row.median_ns, row.name).toBeGreaterThan(0);
  });

  it('prints a line per finished row on stderr when it is not a terminal, and its total time; its tables hold figures, no verdicts', () => {
    // Two PnP trials, one on the slow rows: every row's line, and the comparison with opencv.js.
    const r = runCommand('bench', [
      ...['--dataset', 'narrow', '--samples', '300', '--repeat', '1'],
      ...tableArgs({ pnp: 2, slow: 1 }),
      ...['--solvers', 'lt-wasm-simd-single,lt-native'],
    ]);
    expect(r.status, r.stderr).toBe(0);
    const lines = r.stderr.trim().split('\n');
    expect(
      lines.filter((l) => /^\[\d+\.\d s\] narrow: lambdatwist wasm SIMD, single: [\d.]+ ns, 0 failures$/.test(l)),
    ).toHaveLength(1);
    expect(lines.filter((l) => /^\[\d+\.\d s\] narrow: lambdatwist native \(C\+\+\): [\d.]+ ns/.test(l))).toHaveLength(
      1,
    );
    expect(lines.filter((l) => /^\[\d+\.\d s\] PnP .*: lambdatwist wasm SIMD: success/.test(l))).toHaveLength(5); // one per case
    expect(lines.at(-1)).toMatch(/^lambdatwist bench: finished in \d+\.\d s$/);
    // Figures for the reader: the comparisons with the peers, no verdicts, no issue named.
    expect(r.stdout).toMatch(/^ {2}planar 50 pts, 25% outliers: median ms vs opencv\.js AP3P: [\d.]+ vs [\d.]+ \(/m);
    expect(r.stdout).not.toMatch(/\b(PASS|FAIL|MISS|MISSED)\b|^ +(met|n\/a) /m);
    expect(r.stdout).not.toMatch(/issue/i);
  });

  it('rejects unknown solvers and bad files with exit 2', () => {
    const bad = runCommand('bench', ['--solvers', 'nope']);
    expect(bad.status).toBe(2);
    expect(bad.stderr).toMatch(/unknown solver/);
    const missing = runCommand('bench', ['--input', '/nonexistent.bin']);
    expect(missing.status).toBe(2);
  });
});

// lambdatwist bench-pnp: the core's PnP scenario and scorer through wasm (equal to the native
// tool's), and the PnP bench end to end with every row, including the Python peers (one run of
// lambdatwist bench, whose second table it is), plus a cheap run of the bench-pnp command itself.
import { describe, expect, it } from 'vitest';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { createPnpScenario, trialView, writeEstimate } from '../../dist/eval/pnp-scenario.js';
import { pnpBench, SLOW_PNP_SOLVERS, pnpComparisons } from '../../dist/cli/bench-pnp.js';
import { bytesOf, expectBadArguments, expectNativeFile, runBenchJson, runCommand, readJson } from './bench-helpers.js';
import { readFloat64, runNative, tempDir } from './helpers.js';

// Trials per case of the end-to-end run, and of them the slow rows' (--slow-trials): the first
// SLOW_TRIALS (those rows take up to ~1.6 s per call at 75% outliers).
const TRIALS = 10;
const SLOW_TRIALS = 2;
// The scenario's cases, in order.
const CASE_NAMES = [
  '50 pts, 0% outliers',
  '100 pts, 25% outliers',
  '100 pts, 50% outliers',
  '200 pts, 75% outliers',
  'planar 50 pts, 25% outliers',
];

describe("PnP scenario (the core's generator through wasm)", () => {
  it('is deterministic, trial k independent of the range asked for, and bit-identical to lambdatwist-native', async () => {
    const s = await createPnpScenario();
    const dir = tempDir();
    for (const c of s.cases) {
      const all = s.generate(c.index, 9, 0, 30);
      expect(all.length).toBe(30 * c.trialDoubles);
      expect(s.generate(c.index, 9, 0, 30)).toEqual(all);
      expect(s.generate(c.index, 9, 12, 5)).toEqual(all.subarray(12 * c.trialDoubles, 17 * c.trialDoubles));
      expect(s.generate(c.index, 10, 0, 1)).not.toEqual(all.subarray(0, c.trialDoubles));
      const args = ['pnp-generate', '--case', String(c.index), '--trials', '30', '--seed', '9'];
      expectNativeFile(args, dir, `case${c.index}.trials`, all, c.name);
    }
    s.dispose();
  });

  it("has the issue's five cases, exact outlier counts and planar z = 0", async () => {
    const s = await createPnpScenario();
    expect(s.cases.map((c) => [c.points, c.outlierFraction, c.planar])).toEqual([
      [50, 0, false],
      [100, 0.25, false],
      [100, 0.5, false],
      [200, 0.75, false],
      [50, 0.25, true],
    ]);
    expect(s.camera).toEqual({ fx: 500, fy: 500, cx: 320, cy: 240, width: 640, height: 480, noise: 1 });
    for (const c of s.cases) {
      const trials = s.generate(c.index, 1, 0, 50);
      for (let k = 0; k < 50; ++k) {
        const t = trialView(c, trials, k);
        expect(t.inliers.reduce((a, b) => a + (b ? 0 : 1), 0)).toBe(Math.round(c.outlierFraction * c.points));
        if (c.planar) for (let i = 0; i < c.points; ++i) expect(t.points[3 * i + 2]).toBe(0);
      }
    }
    expect(() => s.generate(5, 1, 0, 1)).toThrow(/no PnP case/);
    expect(() => s.generate(0, -1, 0, 1)).toThrow(/seed/);
    s.dispose();
  });
});

describe("PnP scorer (the core's, through wasm)", () => {
  it('scores hand-made estimates: the truth, a 10 deg rotation, no pose', async () => {
    const s = await createPnpScenario();
    const c = s.cases[1];
    const trials = s.generate(c.index, 4, 0, 3);
    const est = new Float64Array(3 * c.estimateDoubles);
    const t0 = trialView(c, trials, 0);
    writeEstimate(c, est, 0, { R: t0.R, t: t0.t }, 2, t0.inliers); // exact
    const t1 = trialView(c, trials, 1);
    const a = (10 * Math.PI) / 180,
      co = Math.cos(a),
      si = Math.sin(a); // Rz(10 deg) R, centre kept
    const Rz = [co, -si, 0, si, co, 0, 0, 0, 1];
    const R = new Float64Array(9);
    for (let r = 0; r < 3; ++r)
      for (let k = 0; k < 3; ++k) for (let m = 0; m < 3; ++m) R[3 * r + k] += Rz[3 * r + m] * t1.R[3 * m + k];
    const centre = [0, 1, 2].map((k) => -(t1.R[k] * t1.t[0] + t1.R[3 + k] * t1.t[1] + t1.R[6 + k] * t1.t[2]));
    const t = [0, 1, 2].map((r) => -(R[3 * r] * centre[0] + R[3 * r + 1] * centre[1] + R[3 * r + 2] * centre[2]));
    writeEstimate(c, est, 1, { R, t }, 4, t1.inliers);
    writeEstimate(c, est, 2, null, 6); // no pose
    const r = s.score(c.index, trials, est);
    expect(r.trials).toBe(3);
    expect(r.successes).toBe(1);
    expect(r.no_pose).toBe(1);
    expect(r.success).toBeCloseTo(1 / 3, 8); // JSON carries 9 digits
    expect(r.median_rot_deg).toBeCloseTo(10, 7); // nearest rank: 0, 10, inf
    expect(r.p90_rot_deg).toBeNull(); // infinite
    expect(r.median_pos_rel).toBeCloseTo(0, 12);
    expect(r.recall).toBeCloseTo(2 / 3, 8);
    expect(r.precision).toBeCloseTo(2 / 3, 8);
    expect(r.median_ms).toBe(4);
    expect(r.mean_ms).toBe(4);
    expect(() => s.score(c.index, trials, est.subarray(1))).toThrow(/do not match/);
    s.dispose();
  });

  it("gives the native tool's report for the native estimator's own estimates", async () => {
    const s = await createPnpScenario();
    const dir = tempDir();
    for (const c of [s.cases[2], s.cases[4]]) {
      const trials = s.generate(c.index, 3, 0, 15);
      const file = path.join(dir, 'trials');
      const out = path.join(dir, 'estimates');
      writeFileSync(file, bytesOf(trials));
      const native = JSON.parse(
        runNative(['bench-pnp', '--case', String(c.index), '--input', file, '--output', out, '--json']),
      );
      const { name: _n, ...nativeRow } = native.cases[0].rows[0];
      expect(native.cases[0].name).toBe(c.name);
      expect(s.score(c.index, trials, readFloat64(out))).toEqual(nativeRow);
      expect(nativeRow.trials).toBe(15);
    }
    s.dispose();
  });
});

describe('the comparisons with the peers', () => {
  it('are figures, lambdatwist wasm first, against PoseLib (min_iterations 0) and opencv.js AP3P where they ran', () => {
    const row = (solver: string, success: number, rot: number | null, ms: number) => ({
      name: solver,
      solver,
      trials: 10,
      note: '',
      success,
      median_rot_deg: rot,
      median_ms: ms,
    });
    const c = pnpComparisons([
      {
        name: 'a',
        points: 100,
        outlier_fraction: 0.5,
        planar: false,
        rows: [row('lt-wasm', 1, 0.2, 0.1), row('poselib-min0', 1, 0.195, 0.3), row('opencvjs-ap3p', 1, 0.2, 0.9)],
      },
      {
        name: 'p',
        points: 50,
        outlier_fraction: 0.25,
        planar: true,
        rows: [row('lt-wasm', 0.98, null, 0.1), row('poselib-min0', 0.97, 0.4, 0.05)],
      },
    ] as never);
    expect(c.map((x) => [x.group, x.figure, x.value])).toEqual([
      ['a', 'success vs PoseLib (min_iterations 0)', '100.0% vs 100.0%'],
      ['a', 'median rotation error vs PoseLib (min_iterations 0)', '0.200° vs 0.195°'],
      ['a', 'median ms vs PoseLib (min_iterations 0)', '0.100 vs 0.300 (3.0x faster)'],
      ['a', 'median ms vs opencv.js AP3P', '0.100 vs 0.900 (9.0x faster)'],
      ['p', 'success vs PoseLib (min_iterations 0)', '98.0% vs 97.0%'],
      ['p', 'median rotation error vs PoseLib (min_iterations 0)', 'inf° vs 0.400°'], // no pose half the time
      ['p', 'median ms vs PoseLib (min_iterations 0)', '0.100 vs 0.050 (2.0x slower)'],
    ]);
  });
});

// One run of lambdatwist bench (a one-row P3P table, then the PnP bench with every estimator,
// peers included, at TRIALS trials, SLOW_TRIALS on the slow rows) feeds the first two tests;
// bench-pnp itself runs the same runPnpBench, and its own output is checked by a cheap run (two
// estimators) in the third.
type BenchRun = { result: ReturnType<typeof JSON.parse>; out: string };
let benchRun: BenchRun | undefined;
function runBenchOnce(): BenchRun {
  if (!benchRun) benchRun = runBenchJson({ pnp: TRIALS, slow: SLOW_TRIALS });
  return benchRun;
}
// Trials a row of the run above solved: the slow rows the first SLOW_TRIALS.
const trialsOf = (solver: string) => ((SLOW_PNP_SOLVERS as readonly string[]).includes(solver) ? SLOW_TRIALS : TRIALS);

describe('lambdatwist bench-pnp', () => {
  it(`--trials ${TRIALS}: every case and every row, peers included, and report.html (through bench)`, () => {
    const { result: bench, out } = runBenchOnce();
    const result = bench.pnp;
    expect(result.cases.map((c: { name: string }) => c.name)).toEqual(CASE_NAMES);
    for (const c of result.cases) {
      expect(c.rows.map((x: { solver: string }) => x.solver)).toEqual([...pnpBench.solvers]);
      for (const row of c.rows) {
        const what = `${c.name} / ${row.name}: ${row.note}`;
        expect(typeof row.name).toBe('string');
        expect(row.trials, what).toBe(trialsOf(row.solver));
        if (trialsOf(row.solver) < TRIALS)
          expect(row.note).toContain(`the first ${SLOW_TRIALS} of the ${TRIALS} trials`);
        // Every row ran (the peers venv is created by the bench; no row may be an empty note).
        expect(typeof row.success, what).toBe('number');
        expect(row.success).toBeGreaterThanOrEqual(0);
        expect(row.success).toBeLessThanOrEqual(1);
        expect(row).toHaveProperty('median_rot_deg');
        expect(typeof row.median_ms, what).toBe('number');
        expect(row.median_ms).toBeGreaterThan(0);
      }
      // One core: the wasm and native estimators return the same poses, so the same scores.
      const lt = (s: string) => c.rows.find((x: { solver: string }) => x.solver === s);
      for (const key of ['success', 'median_rot_deg', 'p90_rot_deg', 'median_pos_rel', 'recall', 'precision']) {
        expect(lt('lt-wasm')[key], `${c.name} ${key}`).toBe(lt('lt-native')[key]);
      }
    }
    expect(result.machine.loadavg_start.length).toBe(3);
    expect(result.comparisons.length).toBe(5 * 4); // every peer they need ran
    expect(result.versions.poselib).toBe('2.0.5');
    const html = readFileSync(path.join(out, 'report.html'), 'utf8');
    expect(html).toContain('Robust pose (PnP) bench');
    expect(html).toContain("bars('pnpSuccess'");
    expect(html).toContain("bars('pnpMs'");
    const json = readJson(out, 'bench-pnp.json');
    expect(json.cases.length).toBe(5);
    expect(json).toEqual(result);
  });

  // The figures a regression would change (docs/benchmarks.md, bench-pnp "Measured": lambdatwist 100 % on
  // the four non-planar cases, 99.8 % planar; every peer >= 99.8 % on the non-planar cases,
  // median rotation errors 0.13-0.82 deg). At TRIALS trials per case: every trial on the clean
  // (non-planar) cases, which is >= 99 %.
  it(`--trials ${TRIALS}: lambdatwist succeeds on >= 99 % of the clean cases, and every row's figures are sane`, () => {
    const { result: bench } = runBenchOnce();
    const cases = bench.pnp.cases as { name: string; rows: Record<string, number | string | null>[] }[];
    expect(cases.length).toBe(5);
    for (const c of cases) {
      const clean = !c.name.startsWith('planar');
      for (const row of c.rows) {
        const what = `${c.name} / ${row.solver}: ${row.note}`;
        const lt = String(row.solver).startsWith('lt-');
        const success = row.success as number;
        expect(row.successes, what).toBe(Math.round(success * trialsOf(String(row.solver))));
        if (lt) expect(success, what).toBeGreaterThanOrEqual(clean ? 0.99 : 0.9);
        else if (clean) expect(success, what).toBeGreaterThanOrEqual(0.9);
        if (clean) {
          expect(row.no_pose, what).toBe(0);
          expect(row.median_rot_deg, what).toBeLessThan(lt ? 0.5 : 2);
          expect(row.median_pos_rel, what).toBeLessThan(lt ? 0.01 : 0.03);
          expect(row.recall, what).toBeGreaterThanOrEqual(lt ? 0.95 : 0.9);
          expect(row.precision, what).toBeGreaterThanOrEqual(lt ? 0.95 : 0.9);
        }
        for (const key of ['recall', 'precision']) {
          expect(row[key], what).toBeGreaterThanOrEqual(0);
          expect(row[key], what).toBeLessThanOrEqual(1);
        }
        if (row.median_rot_deg !== null && row.p90_rot_deg !== null)
          expect(row.p90_rot_deg, what).toBeGreaterThanOrEqual(row.median_rot_deg as number);
        expect(Number.isFinite(row.mean_ms) && (row.mean_ms as number) > 0, what).toBe(true);
      }
    }
  });

  it('is the second table of lambdatwist bench', () => {
    const { result, out } = runBenchOnce();
    expect(result.rows.length).toBe(1);
    expect(result.pnp.cases.length).toBe(5);
    expect(result.pnp.cases[0].rows.length).toBe(pnpBench.solvers.length);
    const html = readFileSync(path.join(out, 'report.html'), 'utf8');
    expect(html.indexOf('Fig. 2a')).toBeGreaterThan(0);
    expect(html.indexOf('Robust pose (PnP) bench')).toBeGreaterThan(html.indexOf('Fig. 2a'));
  });

  it('--trials 6 --slow-trials 2: the slow rows run the first 2 trials and say so, the fast rows all 6', () => {
    const r = runCommand('bench-pnp', [
      ...['--trials', '6', '--slow-trials', '2', '--solvers', 'lt-wasm,opencvjs-ap3p', '--json', '--quiet'],
    ]);
    expect(r.status, r.stderr).toBe(0);
    const result = JSON.parse(r.stdout);
    expect(result.slow_trials).toBe(2);
    for (const c of result.cases) {
      const [fast, slow] = c.rows;
      expect([fast.solver, fast.trials]).toEqual(['lt-wasm', 6]);
      expect([slow.solver, slow.trials]).toEqual(['opencvjs-ap3p', 2]);
      expect(slow.note).toContain('the first 2 of the 6 trials');
      expect(fast.note).not.toContain('of the 6 trials');
    }
  });

  it('--trials 2 --solvers lt-wasm,lt-native --json: its own JSON, report.html and bench-pnp.json', () => {
    const out = tempDir();
    const r = runCommand('bench-pnp', [
      ...['--trials', '2', '--solvers', 'lt-wasm,lt-native', '--json', '--out', out, '--quiet'],
    ]);
    expect(r.status, r.stderr).toBe(0);
    const result = JSON.parse(r.stdout);
    expect(result.cases.map((c: { name: string }) => c.name)).toEqual(CASE_NAMES);
    for (const c of result.cases) {
      expect(c.rows.map((x: { solver: string }) => x.solver)).toEqual(['lt-wasm', 'lt-native']);
      for (const row of c.rows) {
        expect(row.trials, `${c.name} / ${row.name}: ${row.note}`).toBe(2);
        expect(typeof row.success, `${c.name} / ${row.name}: ${row.note}`).toBe('number');
      }
    }
    expect(result.machine.loadavg_start.length).toBe(3);
    expect(result.comparisons).toEqual([]); // no peer ran
    const html = readFileSync(path.join(out, 'report.html'), 'utf8');
    expect(html).toContain('Robust pose (PnP) bench');
    expect(html).toContain("bars('pnpSuccess'");
    expect(html).toContain("bars('pnpMs'");
    expect(html).not.toContain('Fig. 2a');
    expect(readJson(out, 'bench-pnp.json')).toEqual(result);
  });

  // The figures lambdatwist is held to on the bench's own scenario (seed 1, 500 trials per case,
  // the count of docs/benchmarks.md's run, which measured 100 % on the clean cases and 99.8 %
  // planar): every clean trial a success, and at least 99 % of the planar ones. The trials and the
  // estimator are deterministic, so this is the same check on every run.
  it('--trials 500 --solvers lt-wasm: every clean trial a success, and >= 99 % of the planar ones', () => {
    const r = runCommand('bench-pnp', ['--trials', '500', '--solvers', 'lt-wasm', '--json', '--quiet']);
    expect(r.status, r.stderr).toBe(0);
    const cases = JSON.parse(r.stdout).cases as {
      name: string;
      planar: boolean;
      rows: { success: number; note: string }[];
    }[];
    expect(cases.length).toBe(5);
    for (const c of cases) {
      expect(c.rows[0].success, `${c.name}: ${c.rows[0].note}`).toBeGreaterThanOrEqual(c.planar ? 0.99 : 1);
    }
  });

  it('rejects bad arguments with exit 2', () => {
    expectBadArguments('bench-pnp', [
      ['--solvers', 'nope'],
      ['--trials', '0'],
      ['--trials', '-3'],
    ]);
  });
});

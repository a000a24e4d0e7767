// lambdatwist bench-calib: the core's calibration scenario and scorer through wasm (the native
// tool's problems and scores, bit for bit), and the table: its lambdatwist row against
// lambdatwist-native bench-calib on the same problems, every row in lambdatwist bench's JSON (the
// Python rows reported absent where their peers cannot run), and opencv.js against cv2 on exact data.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import {
  calibProblemView,
  createCalibScenario,
  writeCalibEstimate,
  CALIB_ESTIMATE,
  CALIB_SCORE,
} from '../../dist/eval/index.js';
import { CALIBRATION_OPTIONS } from '../../dist/abi.js';
import { calibBench } from '../../dist/cli/bench-calib.js';
import { peerPython } from '../../dist/cli/harness/python.js';
import {
  benchCommand,
  bytesOf,
  expectBadArguments,
  expectNativeFile,
  expectTableOutputs,
  noPeersEnv,
  runBenchJson,
  type RowJson,
} from './bench-helpers.js';
import { expectErrorCode, readFloat64, root, runNative, tempDir } from './helpers.js';

type Row = RowJson;
type CalibJson = { problems: number; cases: { target: string; sigma: number; rows: Row[] }[] } & Record<
  string,
  unknown
>;
const ACCURACY = ['trials', 'failures', 'median_focal_rel', 'p90_focal_rel', 'median_ray_px', 'p90_ray_px'];

const runCalib = benchCommand('bench-calib');

describe("calibration scenario and scorer (the core's, through wasm)", () => {
  it("generates lambdatwist-native calib-generate's bytes and scores as calib-score does", async () => {
    const s = await createCalibScenario();
    expect([s.width, s.height, s.failPx]).toEqual([1280, 720, 20]);
    expect(s.cases).toEqual([
      { target: 'marker', views: 12, sigma: 0.3, points: 4 },
      { target: 'marker', views: 12, sigma: 1, points: 4 },
      { target: 'chessboard', views: 10, sigma: 0.3, points: 54 },
      { target: 'chessboard', views: 10, sigma: 1, points: 54 },
    ]);
    const dir = tempDir();
    for (const [i, c] of s.cases.entries()) {
      const all = s.generate(c, 5, 0, 3);
      expect(all.length).toBe(3 * s.problemDoubles(c));
      expect(s.generate(c, 5, 1, 2)).toEqual(all.subarray(s.problemDoubles(c)));
      const file = path.join(dir, `case${i}.bin`);
      expectNativeFile(
        ['calib-generate', '--case', String(i), '--trials', '3', '--seed', '5'],
        dir,
        `case${i}.bin`,
        all,
        `case ${i}`,
      );
      // Both write the problems with the one encoder: the options the tool is given are where the
      // calibration_options layout puts them, and nothing else moves.
      const k1 = path.join(dir, `case${i}-k1.bin`);
      runNative([
        'calib-generate',
        '--case',
        String(i),
        '--trials',
        '1',
        '--seed',
        '5',
        '--distortion',
        'k1',
        '--output',
        k1,
      ]);
      const withK1 = readFloat64(k1);
      const at = 3 + c.views + CALIBRATION_OPTIONS.distortion;
      expect([all[at], withK1[at]]).toEqual([2, 1]); // k1k2 by default, then k1
      withK1[at] = all[at];
      expect(withK1).toEqual(all.subarray(0, s.problemDoubles(c)));
      // Estimates: the truth, no camera, the truth with its focal 10 % off.
      const est = new Float64Array(3 * CALIB_ESTIMATE.doubles);
      const truth = (k: number) => calibProblemView(all, k, s.problemDoubles(c)).camera;
      writeCalibEstimate(est, 0, truth(0), 1);
      writeCalibEstimate(est, 1, null, 2);
      const off = Float64Array.from(truth(2));
      off[0] *= 1.1;
      off[1] *= 1.1;
      writeCalibEstimate(est, 2, off, 3);
      const { report, perTrial } = s.score(c, all, est);
      // (without a stated deviation, Infinity, every camera is within it)
      expect([report.trials, report.within_2sd]).toEqual([3, 2]);
      expect(report.failures).toBe(1 + (perTrial[9] > 20 ? 1 : 0));
      expect(perTrial.length).toBe(3 * CALIB_SCORE.doubles);
      expect(perTrial[0]).toBe(0);
      expect(perTrial[1]).toBeLessThan(1e-6);
      expect([perTrial[4], perTrial[5], perTrial[6]]).toEqual([Infinity, Infinity, 1]);
      expect(perTrial[8]).toBeCloseTo(0.1, 12);
      // The native scorer on the same estimates (its 11-value layout: no stated deviation, as here).
      const native = new Float64Array(3 * 11);
      for (let k = 0; k < 3; ++k)
        native.set(est.subarray(k * CALIB_ESTIMATE.doubles, k * CALIB_ESTIMATE.doubles + 11), 11 * k);
      writeFileSync(path.join(dir, `est${i}`), bytesOf(native));
      const scored = JSON.parse(
        runNative(['calib-score', '--input', file, '--estimates', path.join(dir, `est${i}`), '--json']),
      );
      expect(report).toEqual(scored);
    }
    expectErrorCode(() => s.generate({ ...s.cases[0], points: 5 }, 1, 0, 1), 'INVALID_ARGUMENT');
    expectErrorCode(() => s.score(s.cases[0], s.generate(s.cases[0], 1, 0, 1), new Float64Array(3)), 'WRONG_LENGTH');
    s.dispose();
    expectErrorCode(() => s.generate(s.cases[0], 1, 0, 1), 'NOT_INITIALIZED');
  });
});

describe('lambdatwist bench-calib', () => {
  it("its lambdatwist row scores as lambdatwist-native bench-calib's on the same problems", () => {
    const r = runCalib(['--problems', '6', '--seed', '3', '--solvers', 'lt-calibrate', '--json', '--quiet']);
    expect(r.status, r.stderr).toBe(0);
    const wasm = JSON.parse(r.stdout) as CalibJson;
    const native = JSON.parse(runNative(['bench-calib', '--trials', '6', '--seed', '3', '--json'])) as {
      cases: { report: Record<string, number> }[];
    };
    expect(wasm.cases).toHaveLength(4);
    const pick = (row: Record<string, unknown>) =>
      Object.fromEntries([...ACCURACY, 'within_2sd'].map((k) => [k, row[k]]));
    for (const [i, c] of wasm.cases.entries()) {
      expect(c.rows.map((x) => x.solver)).toEqual(['lt-calibrate']);
      const row = c.rows[0];
      expect(pick(row), `${c.target} ${c.sigma}`).toEqual(pick(native.cases[i].report));
      expect(row.failures as number).toBeLessThanOrEqual(6);
      expect(Number.isFinite(row.p90_ray_px), row.note).toBe(true);
      expect(row.median_ms as number).toBeGreaterThan(0);
    }
  });

  it('is the fifth table of lambdatwist bench: every row of every case under "calib", with its comparisons', () => {
    const { result: bench, out } = runBenchJson({ calib: 3 });
    expect(bench.track).toBeUndefined();
    const t = bench.calib as CalibJson;
    expect(Object.keys(t)).toEqual(['seed', 'problems', 'scenario', 'machine', 'versions', 'cases', 'comparisons']);
    expect(t.problems).toBe(3);
    for (const c of t.cases) {
      expect(c.rows.map((x) => x.solver)).toEqual([...calibBench.solvers]);
      for (const row of c.rows) {
        const what = `${c.target} ${c.sigma} / ${row.name}: ${row.note}`;
        // A row ran or says why not (the Python peers where they cannot run).
        if (row.median_ray_px === undefined) expect(row.note, what).toMatch(/cannot run|not installed/);
        else expect([row.trials, row.failures! <= 3], what).toEqual([3, true]);
      }
      const lt = c.rows[0];
      expect(Number.isFinite(lt.median_ray_px), lt.note).toBe(true);
      expect(lt.within_2sd as number).toBeGreaterThanOrEqual(0);
    }
    expect(t.comparisons as unknown[]).toHaveLength(4 * 3);
    expectTableOutputs(out, 'calib', 'Calibration bench', 'calibRay', t);
  });

  it('rejects bad arguments with exit 2', () => {
    expectBadArguments('bench-calib', [
      ['--solvers', 'nope'],
      ['--problems', '0'],
      ['--problems', '1.5'],
      ['--trials', '5'],
    ]);
  });

  it('reports the Python rows as absent, with the reason, where their peers cannot run', () => {
    const env = noPeersEnv();
    const r = runCalib(['--problems', '1', '--solvers', 'lt-calibrate,opencv-k1k2', '--json', '--quiet'], env);
    expect(r.status, r.stderr).toBe(0);
    for (const c of (JSON.parse(r.stdout) as CalibJson).cases) {
      const [lt, py] = c.rows;
      expect(typeof lt.median_ray_px).toBe('number');
      expect(py.solver).toBe('opencv-k1k2');
      expect(py.note).toMatch(/^the Python peers cannot run: python3 -m venv failed/);
      expect(py.median_ray_px).toBeUndefined();
    }
  });

  it("gives opencv.js's camera as cv2's on exact data (the same model)", async () => {
    const s = await createCalibScenario();
    const c = { ...s.cases[2], sigma: 0 };
    const problems = s.generate(c, 9, 0, 3);
    s.dispose();
    const dir = tempDir();
    writeFileSync(path.join(dir, 'p.bin'), bytesOf(problems));
    // opencv.js in a process of its own (vitest's module loader does not run its initialisation).
    const url = (f: string) => JSON.stringify(pathToFileURL(path.join(root, 'dist', ...f.split('/'))).href);
    const code = `
      const { opencvJsCalibrate } = await import(${url('cli/bench-calib.js')});
      const { loadOpenCv } = await import(${url('cli/harness/opencvjs.js')});
      const { calibProblemView } = await import(${url('eval/index.js')});
      const { readFileSync } = await import('node:fs');
      const b = readFileSync(${JSON.stringify(path.join(dir, 'p.bin'))});
      const p = new Float64Array(b.buffer, b.byteOffset, b.length / 8);
      const cv = await loadOpenCv();
      if (typeof cv === 'string') throw new Error(cv);
      const out = [0, 1, 2].map((k) => opencvJsCalibrate(cv, calibProblemView(p, k, ${s.problemDoubles(c)})));
      process.stdout.write(JSON.stringify(out));`;
    const js = spawnSync(process.execPath, ['--input-type=module', '-e', code], { encoding: 'utf8' });
    expect(js.status, js.stderr).toBe(0);
    const cvjs = JSON.parse(js.stdout) as { camera: number[]; focalSd: number }[];
    const env = peerPython();
    if ('error' in env) throw new Error(env.error);
    const py = spawnSync(env.python, [
      path.join(root, 'bench', 'calib_peers.py'),
      ...['--input', path.join(dir, 'p.bin'), '--output', path.join(dir, 'e.bin'), '--model', 'k1k2'],
    ]);
    expect(py.status, String(py.stderr)).toBe(0);
    const cv2 = readFloat64(path.join(dir, 'e.bin'));
    for (let k = 0; k < 3; ++k) {
      const truth = calibProblemView(problems, k, s.problemDoubles(c)).camera;
      const [a, b] = [cvjs[k].camera, cv2.subarray(11 * k + 1, 11 * k + 10)];
      // fx, cx, cy, k1 of the two and the truth's fx (float32 points: close, not equal).
      expect(Math.abs(a[0] / b[0] - 1), `problem ${k}`).toBeLessThan(1e-4);
      expect(Math.abs(a[0] / truth[0] - 1)).toBeLessThan(1e-3);
      expect(Math.abs(a[2] - b[2])).toBeLessThan(0.05);
      expect(Math.abs(a[3] - b[3])).toBeLessThan(0.05);
      expect(Math.abs(a[4] - b[4])).toBeLessThan(1e-3);
      expect(cvjs[k].focalSd).toBeGreaterThan(0);
    }
  });
});

// lambdatwist bench-marker: the core's square-marker scenario and scorer through wasm
// (equal to the native tool's trials), the conversion of js-aruco2's POSIT poses to our frame,
// and the table end to end with every row (one small run of lambdatwist bench, whose third table
// it is), plus a cheap run of the bench-marker command itself.
import { describe, expect, it } from 'vitest';
import {
  createMarkerScenario,
  markerTrialView,
  writeMarkerResult,
  MARKER_RESULT,
  MARKER_TRIAL,
} from '../../dist/eval/index.js';
import { loadPosit, markerBench, positImagePoints, positPoseToOurs } from '../../dist/cli/bench-marker.js';
import {
  benchCommand,
  expectBadArguments,
  expectNativeFile,
  expectTableOutputs,
  runBenchJson,
  tiltedAboutX,
  type RowJson,
} from './bench-helpers.js';
import { runNative, tempDir } from './helpers.js';

const TRIALS = 30; // per sigma in the end-to-end run: every row, peers included, in a few seconds
const runMarker = benchCommand('bench-marker');

// Angle of Ra Rb^T in degrees (row-major 3x3).
function rotationDeg(Ra: ArrayLike<number>, Rb: ArrayLike<number>): number {
  let trace = 0;
  for (let i = 0; i < 3; ++i) for (let k = 0; k < 3; ++k) trace += Ra[3 * i + k] * Rb[3 * i + k];
  return (Math.acos(Math.min(1, Math.max(-1, (trace - 1) / 2))) * 180) / Math.PI;
}

describe("square-marker scenario (the core's generator through wasm)", () => {
  it('is deterministic, trial k independent of the range asked for, the same marker at every sigma, and bit-identical to lambdatwist-native', async () => {
    const s = await createMarkerScenario();
    expect(s.camera).toEqual({
      fx: 640 * Math.sqrt(3),
      fy: 640 * Math.sqrt(3),
      cx: 640,
      cy: 360,
      width: 1280,
      height: 720,
    });
    expect([s.size, s.minDistance, s.maxDistance, s.maxTiltDeg, s.flipDeg, s.sigmas]).toEqual([
      0.1,
      0.15,
      2,
      75,
      5,
      [0, 0.3, 1],
    ]);
    const dir = tempDir();
    const clean = s.generate(9, 0, 0, 40);
    for (const sigma of [0, 0.3, 1]) {
      const all = s.generate(9, sigma, 0, 40);
      expect(all.length).toBe(40 * MARKER_TRIAL.doubles);
      expect(s.generate(9, sigma, 0, 40)).toEqual(all);
      expect(s.generate(9, sigma, 12, 5)).toEqual(all.subarray(12 * MARKER_TRIAL.doubles, 17 * MARKER_TRIAL.doubles));
      expect(s.generate(10, sigma, 0, 1)).not.toEqual(all.subarray(0, MARKER_TRIAL.doubles));
      for (let k = 0; k < 40; ++k) {
        const a = markerTrialView(all, k),
          c = markerTrialView(clean, k);
        expect(a.R).toEqual(c.R);
        expect(a.t).toEqual(c.t);
        if (sigma > 0) expect(a.corners).not.toEqual(c.corners);
      }
      const args = ['marker-generate', '--trials', '40', '--seed', '9', '--sigma', String(sigma)];
      expectNativeFile(args, dir, `sigma${sigma}.trials`, all, `sigma ${sigma}`);
    }
    expect(() => s.generate(-1, 0, 0, 1)).toThrow(/seed/);
    expect(() => s.generate(1, -0.5, 0, 1)).toThrow(/sigma/);
    s.dispose();
  });
});

describe("square-marker scorer (the core's, through wasm)", () => {
  it('scores hand-made results: the truth, a flipped first pose with the truth second, the flip alone, no pose', async () => {
    const s = await createMarkerScenario();
    const trials = s.generate(4, 0, 0, 4);
    const res = new Float64Array(4 * MARKER_RESULT.doubles);
    const v = (k: number) => markerTrialView(trials, k);
    writeMarkerResult(res, 0, [{ R: v(0).R, t: v(0).t }], 2);
    writeMarkerResult(
      res,
      1,
      [
        { R: tiltedAboutX(v(1).R, 20), t: v(1).t },
        { R: v(1).R, t: v(1).t },
      ],
      4,
    );
    writeMarkerResult(res, 2, [{ R: tiltedAboutX(v(2).R, 20), t: v(2).t }], 6);
    writeMarkerResult(res, 3, [], 8);
    const { report: r, perTrial } = s.score(trials, res);
    expect([r.trials, r.failures, r.flips, r.within]).toEqual([4, 1, 2, 2]);
    expect([r.flip_rate, r.within_rate, r.failure_rate]).toEqual([0.5, 0.5, 0.25]);
    expect(r.median_rot_deg).toBeCloseTo(20, 7); // nearest rank of 0, 20, 20, inf
    expect(r.p90_rot_deg).toBeNull();
    expect(r.median_us).toBe(4);
    expect(r.mean_us).toBe(5);
    expect(perTrial[0]).toBeLessThan(1e-6);
    expect(perTrial[3]).toBeLessThan(1e-9); // noise-free corners reproject exactly
    expect(perTrial[4]).toBeCloseTo(20, 9); // first pose of trial 1
    expect(perTrial[5]).toBeLessThan(1e-6); // its better pose: the truth
    expect(perTrial[7]).toBeGreaterThan(1); // the flipped pose misses the corners
    expect(perTrial.subarray(12, 16).every((x) => x === Infinity)).toBe(true);
    expect(() => s.score(trials, res.subarray(1))).toThrow(/do not match/);
    s.dispose();
  });
});

describe('js-aruco2 POSIT in our frame', () => {
  // POSIT takes centred pixels with y up and answers in a camera with y up: positPoseToOurs
  // derives R = diag(1,-1,1) R' diag(1,1,-1), t = diag(1,-1,1) t'. Checked on noise-free
  // corners of markers within 10 deg of the optical axis and tilted by more than 20 deg, where
  // POSIT converges (off the axis, or near fronto-parallel, its iteration often stops away from
  // the exact pose: the bench shows how often).
  it('matches the truth within 1 deg on noise-free corners, and wrong conversions do not', async () => {
    const s = await createMarkerScenario();
    const Posit = loadPosit();
    if (typeof Posit === 'string') throw new Error(Posit);
    const posit = new Posit(s.size, s.camera.fx);
    const trials = s.generate(1, 0, 0, 1000);
    const { cx, cy } = s.camera;
    const F = (R: number[][]) => Float64Array.from(R.flatMap((row, i) => row.map((x) => (i === 1 ? -x : x))));
    const variants = {
      derived: (c: Float64Array) => {
        const p = posit.pose(positImagePoints(c, cx, cy));
        return positPoseToOurs(p.bestRotation, p.bestTranslation);
      },
      // y up in, POSIT's pose taken as ours
      'no conversion': (c: Float64Array) => ({
        R: Float64Array.from(posit.pose(positImagePoints(c, cx, cy)).bestRotation.flat()),
      }),
      // y up in, only the camera's y flipped (det -1)
      'F only': (c: Float64Array) => ({ R: F(posit.pose(positImagePoints(c, cx, cy)).bestRotation) }),
      // y down in (u - cx, v - cy), then converted as if it had been y up
      'y not flipped on input': (c: Float64Array) => {
        const p = posit.pose([0, 1, 2, 3].map((i) => ({ x: c[2 * i] - cx, y: c[2 * i + 1] - cy })));
        return positPoseToOurs(p.bestRotation, p.bestTranslation);
      },
    };
    let checked = 0;
    const misses: Record<string, number> = { derived: 0, 'no conversion': 0, 'F only': 0, 'y not flipped on input': 0 };
    for (let k = 0; k < 1000; ++k) {
      const { R, t, corners } = markerTrialView(trials, k);
      const d = Math.hypot(t[0], t[1], t[2]);
      const offAxis = (Math.acos(t[2] / d) * 180) / Math.PI;
      const tilt = (Math.acos(-(R[2] * t[0] + R[5] * t[1] + R[8] * t[2]) / d) * 180) / Math.PI;
      if (offAxis >= 10 || tilt <= 20) continue;
      ++checked;
      const ours = variants.derived(corners)!;
      expect(rotationDeg(ours.R, R), `trial ${k}`).toBeLessThan(1);
      expect(Math.hypot(ours.t[0] - t[0], ours.t[1] - t[1], ours.t[2] - t[2]) / d, `trial ${k}`).toBeLessThan(0.01);
      for (const [name, f] of Object.entries(variants)) {
        const pose = f(corners);
        if (!pose || !(rotationDeg(pose.R, R) < 5)) ++misses[name];
      }
    }
    expect(checked).toBeGreaterThan(100);
    expect(misses.derived).toBe(0);
    for (const name of ['no conversion', 'F only', 'y not flipped on input']) expect(misses[name], name).toBe(checked);
    s.dispose();
  });

  it("rejects a pose that is not finite (POSIT's invalid branch has empty rows)", () => {
    expect(positPoseToOurs([[], [], []], [])).toBeNull();
    expect(
      positPoseToOurs(
        [
          [1, 0, 0],
          [0, 1, 0],
          [0, 0, NaN],
        ],
        [0, 0, 1],
      ),
    ).toBeNull();
    const p = positPoseToOurs(
      [
        [1, 0, 0],
        [0, 1, 0],
        [0, 0, 1],
      ],
      [0.1, 0.2, 1],
    )!;
    expect([...p.R]).toEqual([1, 0, -0, -0, -1, 0, 0, 0, -1]);
    expect([...p.t]).toEqual([0.1, -0.2, 1]);
  });
});

type MarkerRowJson = RowJson;

describe('lambdatwist bench-marker', () => {
  it(`is the third table of lambdatwist bench: every row at every sigma, peers included, --marker-trials ${TRIALS}`, () => {
    const { result: bench, out } = runBenchJson({ marker: TRIALS });
    expect(bench.pnp).toBeUndefined();
    const m = bench.marker;
    expect(m.trials).toBe(TRIALS);
    expect(m.sigmas.map((s: { sigma: number }) => s.sigma)).toEqual([0, 0.3, 1]);
    for (const s of m.sigmas as { sigma: number; rows: MarkerRowJson[] }[]) {
      expect(s.rows.map((x) => x.solver)).toEqual([...markerBench.solvers]);
      for (const row of s.rows) {
        const what = `sigma ${s.sigma} / ${row.name}: ${row.note}`;
        expect(row.trials, what).toBe(TRIALS);
        // Every row ran (no row may be only a note), and its figures are consistent.
        expect(typeof row.flip_rate, what).toBe('number');
        expect(row.flips, what).toBe(Math.round((row.flip_rate as number) * TRIALS));
        expect((row.flips as number) + (row.within as number), what).toBeGreaterThanOrEqual(
          TRIALS - (row.failures as number),
        );
        expect(row.median_us as number, what).toBeGreaterThan(0);
        if (row.p90_rot_deg !== null)
          expect(row.p90_rot_deg as number, what).toBeGreaterThanOrEqual(row.median_rot_deg as number);
        // The exact solvers, on noise-free corners: every pose right (this checks the corner order and
        // the frames of every peer but POSIT, which iterates to a tolerance and is checked above).
        if (s.sigma === 0 && row.solver !== 'posit') {
          expect([row.flips, row.within, row.failures], what).toEqual([0, TRIALS, 0]);
          expect(row.median_rot_deg as number, what).toBeLessThan(1e-3);
        }
      }
      const ransac = s.rows.find((x) => x.solver === 'lt-ransac')!;
      expect(typeof ransac.no_model).toBe('number');
      expect(ransac.no_model_p4p_fits).toBeLessThanOrEqual(ransac.no_model as number);
    }
    expect(m.comparisons.length).toBe(3 * 5); // every row they need ran
    expect(m.versions['js-aruco2']).toBe('2.0.0');
    expect(m.versions.opencv).toMatch(/^5\./);
    expectTableOutputs(out, 'marker', 'Square-marker bench', 'markerFlip', m);
  });

  it('--trials 4 --solvers lt-square,posit: its own text table, comparisons and a line per row on stderr', () => {
    const r = runMarker(['--trials', '4', '--solvers', 'lt-square,posit']);
    expect(r.status, r.stderr).toBe(0);
    for (const sigma of [0, 0.3, 1]) expect(r.stdout).toContain(`\nsigma = ${sigma} px\n`);
    expect(r.stdout.match(/^lambdatwist solveSquareMarker +[\d.]+% /gm)).toHaveLength(3);
    expect(r.stdout.match(/^js-aruco2 POSIT +[\d.]+% /gm)).toHaveLength(3);
    // The comparisons are figures: those whose rows ran, with no verdict; and no issue is named.
    expect(r.stdout).toMatch(
      /^ {2}sigma 1 px: solveSquareMarker median µs vs js-aruco2 POSIT: [\d.]+ vs [\d.]+ \([\d.]+x (faster|slower)\)$/m,
    );
    expect(r.stdout.match(/^ {2}sigma [\d.]+ px: solveSquareMarker's flip rate vs the lowest peer's: /gm)).toHaveLength(
      3,
    );
    expect(r.stdout).not.toMatch(/estimateAbsolutePose|least squares from the true pose/);
    expect(r.stdout).not.toMatch(/\b(PASS|FAIL|MISS|MISSED)\b|^ +(met|n\/a) /m);
    expect(r.stdout).not.toMatch(/issue/i);
    const lines = r.stderr.trim().split('\n');
    expect(
      lines.filter((l) =>
        /^\[\d+\.\d s\] sigma [\d.]+ px: (lambdatwist solveSquareMarker|js-aruco2 POSIT): flip /.test(l),
      ),
    ).toHaveLength(6);
    expect(lines.at(-1)).toMatch(/^lambdatwist bench-marker: finished in \d+\.\d s$/);
  });

  // One core: the wasm rows from JS and lambdatwist-native bench-marker solve the same trials to the
  // same bits, so every accuracy figure is equal (the times are not).
  it("its lambdatwist rows score as lambdatwist-native bench-marker's on the same trials, with no NO_MODEL where solveP4P fits", () => {
    const lt = 'lt-square,lt-p4p,lt-ransac,bound-truth-lm';
    const r = runMarker(['--trials', '300', '--solvers', lt, '--json', '--quiet']);
    expect(r.status, r.stderr).toBe(0);
    const wasm = JSON.parse(r.stdout);
    const native = JSON.parse(runNative(['bench-marker', '--trials', '300', '--json']));
    const keys = ['trials', 'failures', 'flips', 'within', 'median_rot_deg', 'p90_rot_deg', 'median_pos_rel'];
    const pick = (row: MarkerRowJson) => Object.fromEntries(keys.map((k) => [k, row[k]]));
    expect(native.sigmas.length).toBe(3);
    for (const [i, s] of (wasm.sigmas as { sigma: number; rows: MarkerRowJson[] }[]).entries()) {
      expect(native.sigmas[i].sigma).toBe(s.sigma);
      expect(s.rows.map(pick), `sigma ${s.sigma}`).toEqual(native.sigmas[i].rows.map(pick));
    }
    expect(wasm.sigmas[2].rows[0].flips).toBeGreaterThan(0); // a comparison with something to compare
    // estimateAbsolutePose never gives NO_MODEL where solveP4P's pose fits all four corners within
    // its threshold (the bench counts both; here the count is held to 0).
    for (const s of wasm.sigmas as { sigma: number; rows: MarkerRowJson[] }[]) {
      const ransac = s.rows.find((x) => x.solver === 'lt-ransac')!;
      expect(typeof ransac.no_model, `sigma ${s.sigma}`).toBe('number');
      expect(ransac.no_model_p4p_fits, `sigma ${s.sigma}`).toBe(0);
    }
    // The bound row (least squares from the true pose) stays on the truth without noise and, under
    // noise, never on the other planar branch: no more flips than solveSquareMarker, and a p90
    // rotation error below it at 1 px (where the wrong branch is what makes the tail).
    const bound = (i: number) =>
      wasm.sigmas[i].rows.find((r: MarkerRowJson) => r.name.startsWith('bound:')) as MarkerRowJson;
    expect(bound(0).p90_rot_deg as number).toBeLessThan(1e-6);
    for (const i of [1, 2])
      expect(bound(i).flips as number).toBeLessThanOrEqual(wasm.sigmas[i].rows[0].flips as number);
    expect(bound(2).p90_rot_deg as number).toBeLessThan(wasm.sigmas[2].rows[0].p90_rot_deg as number);
  });

  it('rejects bad arguments with exit 2', () => {
    expectBadArguments('bench-marker', [
      ['--solvers', 'nope'],
      ['--trials', '0'],
      ['--trials', '-3'],
    ]);
  });
});

// lambdatwist bench-track: the core's tracking scenario and scorer through wasm (the native tool's
// sequences, the scorer's rules on hand-made estimates), and the table: its rows against
// lambdatwist-native bench-track on the same sequences, the oracle against the lower-rms choice,
// the Python row when its peers cannot run, and the JSON of lambdatwist bench (whose fourth table
// it is).
import { describe, expect, it } from 'vitest';
import {
  createTrackScenario,
  trackFrameView,
  writeTrackEstimate,
  TRACK_ESTIMATE,
  TRACK_FRAME,
} from '../../dist/eval/index.js';
import { trackBench } from '../../dist/cli/bench-track.js';
import {
  benchCommand,
  expectBadArguments,
  expectNativeFile,
  expectTableOutputs,
  noPeersEnv,
  runBenchJson,
  tiltedAboutX,
  type RowJson,
} from './bench-helpers.js';
import { expectErrorCode, runNative, tempDir } from './helpers.js';

const FRAMES = 300;

type TrackRowJson = RowJson;
type TrackJson = { sequences: number; sigmas: { sigma: number; rows: TrackRowJson[] }[] } & Record<string, unknown>;

const runTrack = benchCommand('bench-track');

describe("marker-tracking scenario (the core's generator through wasm)", () => {
  it('is deterministic, sequence k independent of the range asked for, the same motion at every sigma, and bit-identical to lambdatwist-native', async () => {
    const s = await createTrackScenario();
    expect(s.camera).toEqual({ fx: 1000, fy: 1000, cx: 640, cy: 360, width: 1280, height: 720 });
    expect([s.size, s.frames, s.frameMs, s.sigmas]).toEqual([0.1, FRAMES, 1000 / 30, [0.5, 1]]);
    const dir = tempDir();
    const seq = FRAMES * TRACK_FRAME.doubles;
    const at = (a: Float64Array, k: number) => a.subarray(k * seq, (k + 1) * seq);
    const first = s.generate(7, 0.5, 0, 6);
    for (const sigma of [0.5, 1]) {
      const all = s.generate(7, sigma, 0, 6);
      expect(all.length).toBe(6 * seq);
      expect(s.generate(7, sigma, 0, 6)).toEqual(all);
      expect(s.generate(7, sigma, 2, 3)).toEqual(all.subarray(2 * seq, 5 * seq));
      expect(s.generate(8, sigma, 0, 1)).not.toEqual(at(all, 0));
      let detected = 0;
      for (let k = 0; k < 6 * FRAMES; ++k) {
        const a = trackFrameView(all, k),
          b = trackFrameView(first, k);
        expect([a.timeMs, a.detected]).toEqual([b.timeMs, b.detected]);
        expect(a.R).toEqual(b.R);
        if (a.detected) ++detected;
        if (a.detected && sigma !== 0.5) expect(a.corners).not.toEqual(b.corners);
        if (!a.detected) expect(a.corners.every((c) => c === 0)).toBe(true);
        if (k % FRAMES) expect(a.timeMs).toBeGreaterThan(trackFrameView(all, k - 1).timeMs);
      }
      expect(detected).toBeGreaterThan(0.5 * 6 * FRAMES);
      expect(detected).toBeLessThan(6 * FRAMES);
      const args = ['track-generate', '--sequences', '6', '--seed', '7', '--sigma', String(sigma)];
      expectNativeFile(args, dir, `sigma${sigma}.frames`, all, `sigma ${sigma}`);
    }
    expect(() => s.generate(-1, 1, 0, 1)).toThrow(/seed/);
    expect(() => s.generate(1, Number.NaN, 0, 1)).toThrow(/sigma/);
    expect(() => s.generate(1, 1, 0.5, 1)).toThrow(/first/);
    s.dispose();
    expectErrorCode(() => s.generate(1, 1, 0, 1), 'NOT_INITIALIZED');
  });
});

describe("marker-tracking scorer (the core's, through wasm)", () => {
  it('scores hand-made estimates: the truth, one frame 20 deg off, one frame without a pose', async () => {
    const s = await createTrackScenario();
    const frames = s.generate(3, 1, 0, 1);
    const est = new Float64Array(FRAMES * TRACK_ESTIMATE.doubles);
    const detected = [...Array(FRAMES).keys()].filter((k) => trackFrameView(frames, k).detected);
    for (const k of detected) writeTrackEstimate(est, k, trackFrameView(frames, k).R, k);
    const truth = s.score(frames, est);
    expect([truth.sequences, truth.frames, truth.missing]).toEqual([1, detected.length, 0]);
    expect([truth.over5_rate, truth.over15_rate]).toEqual([0, 0]);
    expect(truth.median_rot_deg).toBeLessThan(1e-5);
    expect(truth.jitter_deg).toBeLessThan(1e-5);
    // µs: the frame index here; the median (nearest rank) and mean of the frames with corners.
    expect(truth.median_us).toBe(detected[Math.ceil(0.5 * detected.length) - 1]);
    const mean = detected.reduce((a, b) => a + b, 0) / detected.length;
    expect(Math.abs(truth.mean_us - mean) / mean).toBeLessThan(1e-8); // JSON's 9 digits
    // A detected frame with detected neighbours: 20 deg off; a later detected frame: no pose.
    const off = detected.find((k) => detected.includes(k - 1) && detected.includes(k + 1))!;
    const none = detected.find((k) => k > off + 5)!;
    writeTrackEstimate(est, off, tiltedAboutX(trackFrameView(frames, off).R, 20), 1);
    writeTrackEstimate(est, none, null, 1);
    const r = s.score(frames, est);
    expect([r.frames, r.missing]).toEqual([detected.length, 1]);
    // (rates in the JSON's 9 significant digits)
    expect(r.over15_rate * detected.length).toBeCloseTo(2, 6);
    expect(r.over5_rate * detected.length).toBeCloseTo(2, 6);
    // Jitter: over consecutive frames that both have corners and poses; the 20 deg frame's two pairs
    // carry 20 deg each, the rest nothing.
    const hasPose = (k: number) => detected.includes(k) && k !== none;
    let pairs = 0;
    for (let k = 1; k < FRAMES; ++k) if (hasPose(k) && hasPose(k - 1)) ++pairs;
    expect(r.jitter_deg).toBeCloseTo(Math.sqrt((2 * 20 * 20) / pairs), 6);
    // The first frame with corners without a pose is not missing (the sequence starts there).
    writeTrackEstimate(est, none, trackFrameView(frames, none).R, 1);
    writeTrackEstimate(est, detected[0], null, 1);
    expect(s.score(frames, est).missing).toBe(0);
    expectErrorCode(() => s.score(frames, est.subarray(1)), 'WRONG_LENGTH');
    expectErrorCode(() => s.score(frames.subarray(TRACK_FRAME.doubles), est), 'WRONG_LENGTH');
    s.dispose();
  });
});

// The native tool's rows, by the name of the bench's row.
const NATIVE_ROW: Record<string, string> = {
  'lt-lower-rms': 'per frame: lower rms (C++)',
  'lt-nearest-previous': 'per frame: nearest the previous (C++)',
  oracle: 'oracle: branch nearest the truth (C++)',
  'lt-tracker-pose': 'lambdatwist MarkerTracker pose (C++)',
  'lt-tracker-smoothed': 'lambdatwist MarkerTracker smoothed (C++)',
};
const ACCURACY = [
  'sequences',
  'frames',
  'missing',
  'over5_rate',
  'over15_rate',
  'median_rot_deg',
  'p95_rot_deg',
  'jitter_deg',
];

describe('lambdatwist bench-track', () => {
  // One core: solveSquareMarker and createMarkerTracker from JS give the native bits, so every
  // accuracy figure equals lambdatwist-native bench-track's on the same sequences (the times do not).
  it("its lambdatwist and oracle rows score as lambdatwist-native bench-track's on the same sequences; the oracle is never worse than the lower-rms choice", () => {
    const lt = trackBench.solvers.filter((x) => x !== 'opencv-ippe-square');
    const r = runTrack(['--sequences', '40', '--seed', '3', '--solvers', lt.join(','), '--json', '--quiet']);
    expect(r.status, r.stderr).toBe(0);
    const wasm = JSON.parse(r.stdout) as TrackJson;
    const native = JSON.parse(runNative(['bench-track', '--sequences', '40', '--seed', '3', '--json'])) as {
      sigmas: { sigma: number; rows: TrackRowJson[] }[];
    };
    expect(wasm.sigmas.map((s) => s.sigma)).toEqual([0.5, 1]);
    expect(native.sigmas.map((s) => s.sigma)).toEqual([0.5, 1]);
    const pick = (row: TrackRowJson) => Object.fromEntries(ACCURACY.map((k) => [k, row[k]]));
    for (const [i, s] of wasm.sigmas.entries()) {
      expect(s.rows.map((x) => x.solver)).toEqual(lt);
      for (const row of s.rows) {
        const twin = native.sigmas[i].rows.find((x) => x.name === NATIVE_ROW[row.solver]);
        expect(twin, row.name).toBeDefined();
        expect(pick(row), `sigma ${s.sigma}: ${row.name}`).toEqual(pick(twin!));
        expect(row.median_us as number, row.name).toBeGreaterThan(0);
      }
      const by = (solver: string) => s.rows.find((x) => x.solver === solver)!;
      expect(by('oracle').over15_rate as number).toBeLessThanOrEqual(by('lt-lower-rms').over15_rate as number);
      expect(by('oracle').over5_rate as number).toBeLessThanOrEqual(by('lt-lower-rms').over5_rate as number);
      // Something to compare: the lower-rms choice is wrong on some frames.
      expect(by('lt-lower-rms').over15_rate as number).toBeGreaterThan(0);
    }
    expect(wasm.comparisons).toHaveLength(2 * 6);
  });

  it('reports the Python row as absent, with the reason, where its peers cannot run, and the other rows as usual', () => {
    const env = noPeersEnv();
    const r = runTrack(['--sequences', '2', '--solvers', 'lt-lower-rms,opencv-ippe-square', '--json', '--quiet'], env);
    expect(r.status, r.stderr).toBe(0);
    const result = JSON.parse(r.stdout) as TrackJson;
    for (const s of result.sigmas) {
      expect(s.rows.map((x) => x.solver)).toEqual(['lt-lower-rms', 'opencv-ippe-square']);
      const [lt, py] = s.rows;
      expect(typeof lt.over15_rate).toBe('number');
      expect(py.name).toBe('OpenCV solvePnPGeneric IPPE_SQUARE per frame (Python)');
      expect(py.note).toMatch(/^the Python peers cannot run: python3 -m venv failed/);
      expect(py.over15_rate).toBeUndefined();
      expect(py.frames).toBeUndefined();
    }
    expect(result.versions).not.toHaveProperty('opencv');
    const text = runTrack(['--sequences', '2', '--solvers', 'lt-lower-rms,opencv-ippe-square', '--quiet'], env);
    expect(text.status, text.stderr).toBe(0);
    expect(
      text.stdout.match(/^OpenCV solvePnPGeneric IPPE_SQUARE per frame \(Python\) +the Python peers cannot run: /gm),
    ).toHaveLength(2);
  });

  it('is the fourth table of lambdatwist bench: every row at every sigma, the Python peer included, under "track"', () => {
    const { result: bench, out } = runBenchJson({ track: 4 });
    expect(bench.pnp).toBeUndefined();
    expect(bench.marker).toBeUndefined();
    const t = bench.track as TrackJson;
    expect(Object.keys(t)).toEqual([
      'seed',
      'sequences',
      'frames_per_sequence',
      'scenario',
      'machine',
      'versions',
      'sigmas',
      'comparisons',
    ]);
    expect([t.seed, t.sequences, t.frames_per_sequence]).toEqual([1, 4, FRAMES]);
    expect(t.scenario).toEqual({
      camera: { fx: 1000, fy: 1000, cx: 640, cy: 360, width: 1280, height: 720 },
      size: 0.1,
      frame_ms: 1000 / 30,
    });
    expect(t.sigmas.map((s) => s.sigma)).toEqual([0.5, 1]);
    const frames = t.sigmas[0].rows[0].frames as number;
    expect(frames).toBeGreaterThan(0.5 * 4 * FRAMES);
    for (const s of t.sigmas) {
      expect(s.rows.map((x) => x.solver)).toEqual([...trackBench.solvers]);
      for (const row of s.rows) {
        const what = `sigma ${s.sigma} / ${row.name}: ${row.note}`;
        expect(Object.keys(row).sort(), what).toEqual(
          ['name', 'solver', 'note', ...ACCURACY, 'median_us', 'mean_us'].sort(),
        );
        // Every row ran, on the same frames, with consistent figures.
        expect([row.sequences, row.frames], what).toEqual([4, frames]);
        expect(row.over15_rate as number, what).toBeLessThanOrEqual(row.over5_rate as number);
        expect(row.p95_rot_deg as number, what).toBeGreaterThanOrEqual(row.median_rot_deg as number);
        expect(row.jitter_deg as number, what).toBeGreaterThan(0);
        expect(row.median_us as number, what).toBeGreaterThan(0);
      }
    }
    expect(t.comparisons).toHaveLength(2 * 6);
    for (const c of t.comparisons as { group: string; figure: string; value: string }[])
      expect(Object.keys(c)).toEqual(['group', 'figure', 'value']);
    expect((t.versions as Record<string, string>).opencv).toMatch(/^5\./);
    expectTableOutputs(out, 'track', 'Marker-tracking bench', 'trackOver15', t);
  });

  it('--sequences 2: its own text table, comparisons as figures, and a line per row on stderr', () => {
    const r = runTrack(['--sequences', '2', '--solvers', 'lt-lower-rms,oracle,lt-tracker-pose,lt-tracker-smoothed']);
    expect(r.status, r.stderr).toBe(0);
    for (const sigma of [0.5, 1]) expect(r.stdout).toContain(`\nsigma = ${sigma} px\n`);
    expect(r.stdout).toMatch(/^Marker-tracking bench: 2 sequences per sigma of 300 frames/m);
    expect(r.stdout.match(/^per frame: lower rms +[\d.]+% +[\d.]+% /gm)).toHaveLength(2);
    expect(r.stdout.match(/^lambdatwist MarkerTracker smoothed +[\d.]+% /gm)).toHaveLength(2);
    expect(r.stdout).not.toMatch(/^per frame: nearest previous/m);
    expect(r.stdout).toMatch(
      /^ {2}sigma 1 px: MarkerTracker median µs per update vs solveSquareMarker per call: [\d.]+ vs [\d.]+ \([\d.]+x (faster|slower)\)$/m,
    );
    expect(r.stdout).toMatch(
      /^ {2}sigma 0\.5 px: MarkerTracker pose jitter \/ the oracle's: [\d.]+x \([\d.]+° vs [\d.]+°\)$/m,
    );
    expect(r.stdout.match(/^ {2}sigma [\d.]+ px: MarkerTracker pose > 15° vs the oracle: /gm)).toHaveLength(2);
    expect(r.stdout).not.toMatch(/\b(PASS|FAIL|MISS|MISSED)\b|^ +(met|n\/a) /m);
    expect(r.stdout).not.toMatch(/issue/i);
    const lines = r.stderr.trim().split('\n');
    expect(
      lines.filter((l) => /^\[\d+\.\d s\] sigma [\d.]+ px: .+: >15° [\d.]+%, jitter [\d.]+°, [\d.]+ µs$/.test(l)),
    ).toHaveLength(8);
    expect(lines.at(-1)).toMatch(/^lambdatwist bench-track: finished in \d+\.\d s$/);
  });

  it('rejects bad arguments with exit 2', () => {
    expectBadArguments('bench-track', [
      ['--solvers', 'nope'],
      ['--sequences', '0'],
      ['--sequences', '-3'],
      ['--sequences', '1.5'],
      ['--trials', '5'],
    ]);
  });
});

// createMarkerTracker from TypeScript: the wasm module's tracker gives lambdatwist-native's results
// bit for bit (its track-run command runs the same C ABI natively) in the SIMD and baseline builds,
// follows noise-free sequences of the tracking scenario, reports frames without corners, gaps and
// unsolvable corners as the core does, throws a typed error for every kind of bad call with the
// tracker as before the call, and several trackers live side by side, each freed by dispose().
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import {
  type Camera,
  init,
  type LambdaTwist,
  type MarkerTracker,
  type MarkerTrackerOptions,
  type MarkerTrackResult,
  type Pose,
} from '../../dist/index.js';
import { MARKER_POSE, MARKER_TRACK_RESULT, PNP_STATUS } from '../../dist/abi.js';
import { expectErrorCode, readFloat64, runNative, simdAndBaseline, tempDir } from './helpers.js';

// The tracking scenario's camera and marker (cpp/include/lambdatwist/eval/track_scenario.hpp).
const CAM: Camera = { fx: 1000, fy: 1000, cx: 640, cy: 360 };
const SIZE = 0.1;
const FRAMES = 300;
const FRAME_DOUBLES = 22;

interface Frame {
  time: number;
  corners: Float64Array | null;
  R: number[];
}

// A track-generate file: per frame time, detected, R (9), t (3), corners (8).
function sequences(file: string): Frame[][] {
  const v = readFloat64(file);
  const out: Frame[][] = [];
  for (let s = 0; s < v.length / (FRAMES * FRAME_DOUBLES); ++s) {
    const frames: Frame[] = [];
    for (let k = 0; k < FRAMES; ++k) {
      const o = (s * FRAMES + k) * FRAME_DOUBLES;
      frames.push({
        time: v[o],
        corners: v[o + 1] !== 0 ? v.slice(o + 14, o + 22) : null,
        R: Array.from(v.subarray(o + 2, o + 11)),
      });
    }
    out.push(frames);
  }
  return out;
}

const dir = tempDir();
function generate(name: string, count: number, seed: number, sigma: number): { file: string; seqs: Frame[][] } {
  const file = path.join(dir, `${name}.seq`);
  runNative([
    'track-generate',
    '--sequences',
    String(count),
    '--seed',
    String(seed),
    '--sigma',
    String(sigma),
    '--output',
    file,
  ]);
  return { file, seqs: sequences(file) };
}

// The error codes of solveSquareMarker (js/src/robust.ts) by PnPStatus, for frameStatus.
const FRAME_CODES: Record<string, string> = {
  degenerate_points: 'DEGENERATE',
  no_model: 'NO_MODEL',
  non_finite_input: 'NON_FINITE',
  invalid_argument: 'INVALID_ARGUMENT',
  invalid_camera: 'INVALID_CAMERA',
  too_few_points: 'TOO_FEW_POINTS',
};

// What the TS API must return for a marker_track_result block (decoded independently of tracker.ts).
function expected(v: Float64Array, o: number): MarkerTrackResult {
  const L = MARKER_TRACK_RESULT;
  const pose = (at: number): Pose => ({
    R: Array.from(v.subarray(at, at + 9)),
    t: Array.from(v.subarray(at + 9, at + 12)),
    q: Array.from(v.subarray(at + 12, at + 16)),
    center: Array.from(v.subarray(at + 16, at + 19)),
  });
  const marker = (at: number) => ({ ...pose(at), rmsError: v[at + MARKER_POSE.rms_error] });
  const count = v[o + L.count];
  const margin = v[o + L.margin];
  const status = PNP_STATUS[v[o + L.frame_status]];
  return {
    pose: v[o + L.has_pose] ? marker(o + L.pose) : null,
    smoothed: v[o + L.has_smoothed] ? pose(o + L.smoothed) : null,
    poses: Array.from({ length: count }, (_, k) => marker(o + L.poses + k * MARKER_POSE.doubles)),
    branch: v[o + L.branch],
    settled: v[o + L.settled] === 1,
    margin,
    branchProbability: 1 / (1 + Math.exp(-margin)),
    restarted: v[o + L.restarted] === 1,
    predicted: v[o + L.predicted] === 1,
    frames: v[o + L.frames],
    cornerSigma: v[o + L.corner_sigma],
    angularVelocity: Array.from(v.subarray(o + L.angular_velocity, o + L.angular_velocity + 3)) as [
      number,
      number,
      number,
    ],
    velocity: Array.from(v.subarray(o + L.velocity, o + L.velocity + 3)) as [number, number, number],
    frameStatus: status === 'ok' ? null : (FRAME_CODES[status] as MarkerTrackResult['frameStatus']),
  };
}

// The angle between two row-major rotations, degrees.
function angleDeg(A: ArrayLike<number>, B: ArrayLike<number>): number {
  let tr = 0;
  for (let i = 0; i < 9; ++i) tr += A[i] * B[i];
  return (Math.acos(Math.min(1, Math.max(-1, (tr - 1) / 2))) * 180) / Math.PI;
}

function run(tracker: MarkerTracker, frames: Frame[]): MarkerTrackResult[] {
  return frames.map((f) => tracker.update(f.corners, f.time));
}

let lt: LambdaTwist;
let baseline: LambdaTwist;
simdAndBaseline((simd, base) => {
  lt = simd;
  baseline = base;
});

describe('createMarkerTracker', () => {
  const noisy = generate('noisy', 6, 5, 1);

  describe.each([
    ['the default options', [], {}],
    [
      'other options',
      ['--corner-sigma', '0.7', '--rotation-noise', '3', '--translation-noise', '20', '--switch-penalty', '2'],
      { cornerSigma: 0.7, rotationNoise: 3, translationNoise: 20, switchPenalty: 2 },
    ],
  ] as const)('with %s', (_, flags, options) => {
    it('gives lambdatwist-native track-run bit for bit (SIMD and baseline modules)', () => {
      const out = path.join(dir, `run-${flags.length}.bin`);
      runNative(['track-run', '--input', noisy.file, '--output', out, ...flags]);
      const native = readFloat64(out);
      const per = 1 + MARKER_TRACK_RESULT.doubles;
      expect(native.length).toBe(noisy.seqs.length * FRAMES * per);
      // What the sequences exercise, so that the comparison covers it.
      const seen = { missing: 0, predicted: 0, restartedLater: 0, two: 0, own: 0, switches: 0 };
      for (const solver of [lt, baseline]) {
        let mismatches = 0;
        let first = '';
        noisy.seqs.forEach((frames, s) => {
          const tracker = solver.createMarkerTracker({ size: SIZE, camera: CAM, ...options });
          let previousBranch = -2;
          frames.forEach((f, k) => {
            const at = (s * FRAMES + k) * per;
            expect(native[at]).toBe(0);
            const got = tracker.update(f.corners, f.time);
            const want = expected(native, at + 1);
            if (!deepBits(got, want)) {
              mismatches += 1;
              first ||= `sequence ${s} frame ${k}`;
            }
            if (solver === lt) {
              seen.missing += f.corners ? 0 : 1;
              seen.predicted += got.predicted ? 1 : 0;
              seen.restartedLater += got.restarted && k > 0 ? 1 : 0;
              seen.two += got.poses.length === 2 ? 1 : 0;
              seen.own += got.branch === -1 ? 1 : 0;
              if (got.pose && previousBranch >= 0 && got.branch >= 0 && got.branch !== previousBranch)
                seen.switches += 1;
              if (got.pose) previousBranch = got.branch;
            }
          });
          tracker.dispose();
        });
        expect(mismatches, `first mismatch: ${first} (simd ${solver.simd})`).toBe(0);
      }
      expect(seen.missing).toBeGreaterThan(0);
      expect(seen.predicted).toBeGreaterThan(0);
      expect(seen.restartedLater).toBeGreaterThan(0);
      expect(seen.two).toBeGreaterThan(100);
      expect(seen.switches).toBeGreaterThan(0);
    });
  });

  it('follows noise-free sequences: the pose within 0.5 degrees of the truth after the first frames', () => {
    const clean = generate('clean', 4, 9, 0);
    let frames = 0;
    let worst = 0;
    for (const seq of clean.seqs) {
      const tracker = lt.createMarkerTracker({ size: SIZE, camera: CAM });
      let sinceRestart = 0;
      for (const f of seq) {
        const r = tracker.update(f.corners, f.time);
        if (r.restarted) sinceRestart = 0;
        if (!f.corners) continue;
        expect(r.pose, 'a pose on every frame with corners').not.toBeNull();
        expect(r.frameStatus).toBeNull();
        expect(r.branchProbability).toBe(1 / (1 + Math.exp(-r.margin)));
        if (r.pose && ++sinceRestart > 3) {
          worst = Math.max(worst, angleDeg(r.pose.R, f.R));
          frames += 1;
        }
      }
      tracker.dispose();
    }
    expect(frames).toBeGreaterThan(900);
    expect(worst).toBeLessThan(0.5);
  });

  it('takes corners as a Float64Array, numbers or [u, v] pairs, with the same bits', () => {
    const seq = noisy.seqs[0].filter((f) => f.corners).slice(0, 20);
    const forms = [
      (c: Float64Array) => c,
      (c: Float64Array) => Array.from(c),
      (c: Float64Array) => [0, 1, 2, 3].map((i) => [c[2 * i], c[2 * i + 1]]),
    ];
    const results = forms.map((form) => {
      const t = lt.createMarkerTracker({ size: SIZE, camera: CAM });
      const r = seq.map((f) => t.update(form(f.corners as Float64Array), f.time));
      t.dispose();
      return r;
    });
    expect(results[1]).toEqual(results[0]);
    expect(results[2]).toEqual(results[0]);
  });

  it('predicts over frames without corners, starts over after a gap longer than maxGapMs, and after reset()', () => {
    const seq = noisy.seqs[1].filter((f) => f.corners).slice(0, 10);
    const t = lt.createMarkerTracker({ size: SIZE, camera: CAM, maxGapMs: 200 });
    const first = t.update(seq[0].corners, 0);
    expect(first.restarted).toBe(true);
    expect(first.frames).toBe(1);
    const second = t.update(seq[1].corners, 33);
    expect(second.restarted).toBe(false);
    expect(second.frames).toBe(2);
    // No corners within the gap: the smoothed pose predicted, no pose, no candidates.
    const none = t.update(null, 100);
    expect(none.pose).toBeNull();
    expect(none.poses).toEqual([]);
    expect(none.predicted).toBe(true);
    expect(none.smoothed).not.toBeNull();
    expect(none.frameStatus).toBeNull();
    expect(none.frames).toBe(2);
    // 200 ms after the last pose: still the track (gap <= maxGapMs).
    expect(t.update(seq[2].corners, 233).restarted).toBe(false);
    // Beyond it: no prediction, then a new track.
    const late = t.update(null, 500);
    expect(late.predicted).toBe(false);
    expect(late.smoothed).toBeNull();
    const again = t.update(seq[3].corners, 533);
    expect(again.restarted).toBe(true);
    expect(again.frames).toBe(1);
    // reset(): a new track at any time, as from a fresh tracker.
    t.update(seq[4].corners, 566);
    t.reset();
    const fresh = lt.createMarkerTracker({ size: SIZE, camera: CAM, maxGapMs: 200 });
    expect(t.update(seq[5].corners, 10)).toEqual(fresh.update(seq[5].corners, 10));
    expect(t.update(seq[6].corners, 43)).toEqual(fresh.update(seq[6].corners, 43));
    t.dispose();
    fresh.dispose();
  });

  it("reports corners that give no pose in frameStatus (solveSquareMarker's error) and predicts", () => {
    const seq = noisy.seqs[2].filter((f) => f.corners).slice(0, 3);
    const t = lt.createMarkerTracker({ size: SIZE, camera: CAM });
    t.update(seq[0].corners, 0);
    t.update(seq[1].corners, 33);
    // Three corners on one line: no homography.
    const line = [100, 100, 200, 200, 300, 300, 100, 300];
    expectErrorCode(() => lt.solveSquareMarker(line, SIZE, CAM), 'DEGENERATE');
    const r = t.update(line, 66);
    expect(r.frameStatus).toBe('DEGENERATE');
    expect(r.pose).toBeNull();
    expect(r.poses).toEqual([]);
    expect(r.predicted).toBe(true);
    expect(r.smoothed).not.toBeNull();
    // The track goes on.
    const next = t.update(seq[2].corners, 99);
    expect(next.restarted).toBe(false);
    expect(next.frames).toBe(3);
    t.dispose();
  });

  it('rejects bad options at creation with a typed error and allocates nothing', () => {
    const ok: MarkerTrackerOptions = { size: SIZE, camera: CAM };
    const cases: [unknown, string][] = [
      [null, 'INVALID_ARGUMENT'],
      [5, 'INVALID_ARGUMENT'],
      [{ ...ok, size: 0 }, 'INVALID_ARGUMENT'],
      [{ ...ok, size: -1 }, 'INVALID_ARGUMENT'],
      [{ ...ok, size: Number.POSITIVE_INFINITY }, 'INVALID_ARGUMENT'],
      [{ ...ok, size: '0.1' }, 'INVALID_ARGUMENT'],
      [{ ...ok, size: Number.NaN }, 'NON_FINITE'],
      [{ camera: CAM }, 'INVALID_ARGUMENT'],
      [{ size: SIZE }, 'INVALID_CAMERA'],
      [{ ...ok, camera: { ...CAM, fx: 0 } }, 'INVALID_CAMERA'],
      [{ ...ok, camera: { ...CAM, cy: Number.NaN } }, 'INVALID_CAMERA'],
      [{ ...ok, camera: { ...CAM, k1: 'x' } }, 'INVALID_CAMERA'],
      [{ ...ok, cornerSigma: -1 }, 'INVALID_ARGUMENT'],
      [{ ...ok, rotationNoise: Number.NaN }, 'INVALID_ARGUMENT'],
      [{ ...ok, translationNoise: Number.POSITIVE_INFINITY }, 'INVALID_ARGUMENT'],
      [{ ...ok, switchPenalty: '6' }, 'INVALID_ARGUMENT'],
      [{ ...ok, settleMargin: -0.1 }, 'INVALID_ARGUMENT'],
      [{ ...ok, maxGapMs: -5 }, 'INVALID_ARGUMENT'],
      [{ ...ok, maxGapMs: null }, 'INVALID_ARGUMENT'],
    ];
    const solver = lt;
    const probe = solver.createMarkerTracker(ok);
    probe.dispose();
    const bytes = solver.memoryBytes;
    for (let round = 0; round < 200; ++round) {
      for (const [options, code] of cases)
        expectErrorCode(() => solver.createMarkerTracker(options as MarkerTrackerOptions), code);
    }
    expect(solver.memoryBytes).toBe(bytes);
    // Zero noise, penalty, margin and gap are valid.
    const edge = solver.createMarkerTracker({
      ...ok,
      cornerSigma: 0,
      rotationNoise: 0,
      translationNoise: 0,
      switchPenalty: 0,
      settleMargin: 0,
      maxGapMs: 0,
    });
    const f = noisy.seqs[0].find((x) => x.corners) as Frame;
    expect(edge.update(f.corners, 0).pose).not.toBeNull();
    edge.dispose();
  });

  it('throws a typed error for every bad update and is then as if the call had not happened', () => {
    const seq = noisy.seqs[3].filter((f) => f.corners).slice(0, 12);
    const bad: [(t: MarkerTracker, time: number) => unknown, string][] = [
      [(t, time) => t.update([1, 2, Number.NaN, 4, 5, 6, 7, 8], time), 'NON_FINITE'],
      [(t, time) => t.update([1, 2, 3, 4, 5, 6, 7, Number.POSITIVE_INFINITY], time), 'NON_FINITE'],
      [(t) => t.update(seq[0].corners, Number.NaN), 'NON_FINITE'],
      [(t, time) => t.update(null, Number.POSITIVE_INFINITY + time), 'NON_FINITE'],
      [(t, time) => t.update(null, Number.NaN + time), 'NON_FINITE'],
      [(t, time) => t.update([1, 2, 3, 4, 5, 6, 7], time), 'WRONG_LENGTH'],
      [(t, time) => t.update(new Float64Array(9), time), 'WRONG_LENGTH'],
      [
        (t, time) =>
          t.update(
            [
              [1, 2],
              [3, 4],
              [5, 6],
            ],
            time,
          ),
        'WRONG_LENGTH',
      ],
      [
        (t, time) =>
          t.update(
            [
              [1, 2],
              [3, 4],
              [5, 6],
              [7, 8, 9],
            ],
            time,
          ),
        'WRONG_LENGTH',
      ],
      [(t, time) => t.update([1, 2, 3, 4, 5, 6, 7, '8'] as unknown as number[], time), 'INVALID_ARGUMENT'],
      [(t, time) => t.update('corners' as unknown as number[], time), 'INVALID_ARGUMENT'],
      [(t, time) => t.update(undefined as unknown as null, time), 'INVALID_ARGUMENT'],
      [(t, time) => t.update(seq[0].corners, String(time) as unknown as number), 'INVALID_ARGUMENT'],
      [(t, time) => t.update(seq[0].corners, BigInt(time) as unknown as number), 'INVALID_ARGUMENT'],
      // The last frame's time, and earlier.
      [(t, time) => t.update(seq[0].corners, time - 33), 'TIME_NOT_INCREASING'],
      [(t, time) => t.update(null, time - 33), 'TIME_NOT_INCREASING'],
      [(t, time) => t.update(seq[0].corners, time - 1000), 'TIME_NOT_INCREASING'],
    ];
    const clean = lt.createMarkerTracker({ size: SIZE, camera: CAM });
    const hit = lt.createMarkerTracker({ size: SIZE, camera: CAM });
    // A frame without corners too, so that "the last frame's time" is one without a pose.
    const frames = seq.map((f, k) => ({ corners: k === 5 ? null : f.corners, time: 33 * k }));
    frames.forEach((f, k) => {
      const want = clean.update(f.corners, f.time);
      if (k > 0) {
        const [call, code] = bad[k % bad.length];
        expectErrorCode(() => call(hit, f.time), code);
        // All of them after one frame too, each on its own.
        if (k === 1) for (const [c, code2] of bad) expectErrorCode(() => c(hit, f.time), code2);
      }
      expect(hit.update(f.corners, f.time)).toEqual(want);
    });
    clean.dispose();
    hit.dispose();
  });

  it('keeps several trackers apart (one per marker), each equal to a tracker alone', () => {
    const a = noisy.seqs[4].slice(0, 120);
    const b = noisy.seqs[5].slice(0, 120);
    const alone = (frames: Frame[], options: Partial<MarkerTrackerOptions>) => {
      const t = baseline.createMarkerTracker({ size: SIZE, camera: CAM, ...options });
      const r = run(t, frames);
      t.dispose();
      return r;
    };
    const wantA = alone(a, {});
    const wantB = alone(b, { cornerSigma: 0.5 });
    const ta = baseline.createMarkerTracker({ size: SIZE, camera: CAM });
    const tb = baseline.createMarkerTracker({ size: SIZE, camera: CAM, cornerSigma: 0.5 });
    const tc = baseline.createMarkerTracker({ size: SIZE, camera: CAM });
    const gotA: MarkerTrackResult[] = [];
    const gotB: MarkerTrackResult[] = [];
    for (let k = 0; k < a.length; ++k) {
      gotB.push(tb.update(b[k].corners, b[k].time));
      gotA.push(ta.update(a[k].corners, a[k].time));
      // A third one fed b's frames: ta and tb must not see it.
      tc.update(b[k].corners, b[k].time);
      if (k === 60) tc.reset();
    }
    expect(gotA).toEqual(wantA);
    expect(gotB).toEqual(wantB);
    // Disposing one leaves the others working.
    tc.dispose();
    expect(() => ta.update(a[0].corners, 1e6)).not.toThrow();
    ta.dispose();
    tb.dispose();
  });

  it('throws NOT_INITIALIZED after dispose() of the tracker or of the solver, and frees its memory', async () => {
    const solver = await init();
    const f = noisy.seqs[0].filter((x) => x.corners).slice(0, 2);
    const t = solver.createMarkerTracker({ size: SIZE, camera: CAM });
    t.update(f[0].corners, 0);
    t.dispose();
    t.dispose();
    expectErrorCode(() => t.update(f[1].corners, 33), 'NOT_INITIALIZED');
    expectErrorCode(() => t.reset(), 'NOT_INITIALIZED');
    // Trackers created and disposed over and over: the module's memory does not grow.
    for (let k = 0; k < 50; ++k) {
      const u = solver.createMarkerTracker({ size: SIZE, camera: CAM });
      u.update(f[0].corners, 0);
      u.dispose();
    }
    const bytes = solver.memoryBytes;
    for (let k = 0; k < 2000; ++k) {
      const u = solver.createMarkerTracker({ size: SIZE, camera: CAM });
      u.update(f[0].corners, 0);
      u.update(null, 33);
      u.dispose();
    }
    expect(solver.memoryBytes).toBe(bytes);
    const live = solver.createMarkerTracker({ size: SIZE, camera: CAM });
    live.update(f[0].corners, 0);
    solver.dispose();
    expectErrorCode(() => live.update(f[1].corners, 33), 'NOT_INITIALIZED');
    expectErrorCode(() => live.reset(), 'NOT_INITIALIZED');
    expectErrorCode(() => solver.createMarkerTracker({ size: SIZE, camera: CAM }), 'NOT_INITIALIZED');
    live.dispose();
  });
});

// Equal down to the bits of every number (Object.is: -0 is not 0).
function deepBits(a: unknown, b: unknown): boolean {
  if (typeof a === 'number' || typeof b === 'number') return Object.is(a, b);
  if (a === null || b === null || typeof a !== 'object' || typeof b !== 'object') return a === b;
  const ka = Object.keys(a),
    kb = Object.keys(b);
  if (ka.length !== kb.length) return false;
  return ka.every((k) => deepBits((a as Record<string, unknown>)[k], (b as Record<string, unknown>)[k]));
}

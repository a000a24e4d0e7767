// The live marker AR page (demo/marker.html) in headless Chromium, on its synthetic source:
// three.js renders the printable ArUco marker at known poses into the page's frame, js-aruco2
// finds its corners and lt.solveSquareMarker the pose. Per pose: the corners the page hands the
// solver are the projections of the IPPE_SQUARE corners (the corner order), and the page's best
// pose is the truth (median rotation error < 1° over 24 poses); every frame where js-aruco2
// found the marker was solved, and it found it in >= 90 % of the frames. The ghost (second
// pose) shows exactly when the two poses' rms errors are within a factor of 2. On a smooth moving
// sequence with a detector miss, the drawn (tracked) pose is within 5 degrees of the truth on
// every frame, predicted through the miss; with a second marker (id 1) beside the first, each has
// its tracker and the second is drawn within 5 degrees of its true pose. The calibration mode,
// shown the synthetic marker at a focal the page is not told, finds it within 1 %, keeps it
// (localStorage) and tracks with it. No console errors.
// Screenshots in test-results/marker/.
import { describe, expect, it } from 'vitest';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import type { Page } from 'playwright-core';
import { launchChromium, serveDir } from '../node/browser.js';
import { axisAngle, root, unit } from '../node/helpers.js';
import { buildDemo, demoSite, openPage } from './demo-site.js';

const shots = path.join(root, 'test-results', 'marker');

type Hook = {
  frames: number;
  framesWithMarker: number;
  framesSolved: number;
  size(): number;
  camera(): { width: number; height: number; fx: number; fy: number; cx: number; cy: number };
  setTruth(p: { R: number[]; t: number[] }): void;
  resetCounters(): void;
  step(): { corners: number[] | null; poses: number };
  lastCorners(): number[] | null;
  lastPose(): { R: number[]; t: number[]; rmsError: number } | null;
  lastPoses(): { R: number[]; t: number[]; rmsError: number }[];
  ghostVisible(): boolean;
  lastError(): string;
  solveMicros(): number;
};
type Mat3 = number[]; // row-major

const mul = (A: Mat3, B: Mat3): Mat3 =>
  [0, 1, 2].flatMap((r) => [0, 1, 2].map((c) => A[3 * r] * B[c] + A[3 * r + 1] * B[3 + c] + A[3 * r + 2] * B[6 + c]));
function rotationErrorDeg(A: Mat3, B: Mat3): number {
  let tr = 0;
  for (let i = 0; i < 9; ++i) tr += A[i] * B[i];
  return (Math.acos(Math.min(1, Math.max(-1, (tr - 1) / 2))) * 180) / Math.PI;
}
// A small seeded generator: the same poses every run.
function rng(seed: number) {
  let s = seed >>> 0;
  return () => {
    s = (Math.imul(s, 1664525) + 1013904223) >>> 0;
    return s / 2 ** 32;
  };
}

// Poses of the marker in front of the camera, facing it (marker y up = camera -y, marker z =
// camera -z) and turned in its own plane by any angle (so that js-aruco2's rotation of its
// corners is exercised): tilted by tiltDeg(r) about an axis across the line of sight, at
// distance(r) marker sides, off the image centre by up to offset * distance.
function posesFacing(
  n: number,
  size: number,
  seed: number,
  tiltDeg: (r: number) => number,
  sides: (r: number) => number,
  offset: [number, number],
): { R: Mat3; t: number[] }[] {
  const r = rng(seed);
  const facing: Mat3 = [1, 0, 0, 0, -1, 0, 0, 0, -1];
  const out = [];
  for (let i = 0; i < n; ++i) {
    const spin = axisAngle([0, 0, 1], 2 * Math.PI * r());
    const phi = 2 * Math.PI * r();
    const tilt = axisAngle(unit([Math.cos(phi), Math.sin(phi), 0]), (tiltDeg(r()) * Math.PI) / 180);
    const d = size * sides(r());
    out.push({ R: mul(tilt, mul(facing, spin)), t: [(r() - 0.5) * offset[0] * d, (r() - 0.5) * offset[1] * d, d] });
  }
  return out;
}

// Tilted 10°..55°, 3.5 to 6 marker sides away.
const poses = (n: number, size: number) =>
  posesFacing(
    n,
    size,
    16,
    (u) => 10 + 45 * u,
    (u) => 3.5 + 2.5 * u,
    [0.5, 0.35],
  );
// 8 to 11 sides away, tilted 0°..10°: 50 to 70 px wide.
const farPoses = (n: number, size: number) =>
  posesFacing(
    n,
    size,
    5,
    (u) => 10 * u,
    (u) => 8 + 3 * u,
    [0.3, 0.2],
  );

// The IPPE_SQUARE corners of a marker of side s, projected with the camera at a pose.
function projectCorners(p: { R: Mat3; t: number[] }, s: number, K: ReturnType<Hook['camera']>): number[] {
  const h = s / 2;
  const X = [
    [-h, h],
    [h, h],
    [h, -h],
    [-h, -h],
  ];
  return X.flatMap(([x, y]) => {
    const c = [0, 1, 2].map((k) => p.R[3 * k] * x + p.R[3 * k + 1] * y + p.t[k]);
    return [(K.fx * c[0]) / c[2] + K.cx, (K.fy * c[1]) / c[2] + K.cy];
  });
}

// The largest distance, px, between a found corner and its true one (8 numbers each).
function cornerError(corners: number[], want: number[]): number {
  return Math.max(
    ...[0, 1, 2, 3].map((k) => Math.hypot(corners[2 * k] - want[2 * k], corners[2 * k + 1] - want[2 * k + 1])),
  );
}

// The printed marker (ARUCO_MIP_36h12 id 0: a white margin cell, the black square of 8 cells,
// 6 x 6 code bits, y down) imaged by a pinhole camera at a pose, 4 x 4 samples a pixel, as a
// grey Y4M frame (limited range: black 16, white 235, background 130). Pixel centres at
// integer coordinates, as the page's camera model.
function markerY4M(
  p: { R: Mat3; t: number[] },
  size: number,
  K: { fx: number; fy: number; cx: number; cy: number },
  W: number,
  H: number,
  frames: number,
): Buffer {
  const { AR } = createRequire(import.meta.url)('js-aruco2') as {
    AR: { Dictionary: new (n: string) => { codeList: string[] } };
  };
  const code = new AR.Dictionary('ARUCO_MIP_36h12').codeList[0];
  const R = p.R,
    t = p.t,
    cell = size / 8;
  const n3 = [R[2], R[5], R[8]]; // the marker's normal (its z axis) in the camera
  const nt = n3[0] * t[0] + n3[1] * t[1] + n3[2] * t[2];
  const Y = Buffer.alloc(W * H);
  const S = 4;
  for (let v = 0; v < H; ++v)
    for (let u = 0; u < W; ++u) {
      let acc = 0;
      for (let sy = 0; sy < S; ++sy)
        for (let sx = 0; sx < S; ++sx) {
          const ray = [(u - 0.5 + (sx + 0.5) / S - K.cx) / K.fx, (v - 0.5 + (sy + 0.5) / S - K.cy) / K.fy, 1];
          const lambda = nt / (n3[0] * ray[0] + n3[1] * ray[1] + n3[2] * ray[2]);
          let g = 130;
          if (lambda > 0) {
            const c = [0, 1, 2].map((k) => lambda * ray[k] - t[k]);
            const x = R[0] * c[0] + R[3] * c[1] + R[6] * c[2],
              y = R[1] * c[0] + R[4] * c[1] + R[7] * c[2];
            const col = Math.floor((x + 5 * cell) / cell),
              row = Math.floor((5 * cell - y) / cell);
            if (col >= 0 && col < 10 && row >= 0 && row < 10) {
              const border = col === 0 || col === 9 || row === 0 || row === 9;
              const frame = col === 1 || col === 8 || row === 1 || row === 8;
              g = border ? 235 : frame ? 16 : code[(row - 2) * 6 + (col - 2)] === '1' ? 235 : 16;
            }
          }
          acc += g;
        }
      Y[v * W + u] = Math.round(acc / (S * S));
    }
  const chroma = Buffer.alloc((W / 2) * (H / 2) * 2, 128);
  const parts: Buffer[] = [Buffer.from(`YUV4MPEG2 W${W} H${H} F30:1 Ip A1:1 C420jpeg\n`)];
  for (let f = 0; f < frames; ++f) parts.push(Buffer.from('FRAME\n'), Y, chroma);
  return Buffer.concat(parts);
}

// The built page (demo/ built by the first test) in a fresh Chromium, the screenshot folder
// made: fn gets the page and the console errors collected so far. query: after marker.html;
// chromiumArgs: flags for this browser.
async function withMarkerPage(
  fn: (page: Page, errors: string[]) => Promise<void>,
  query = '',
  chromiumArgs: readonly string[] = [],
) {
  mkdirSync(shots, { recursive: true });
  const { url, server } = await serveDir(demoSite);
  const browser = await launchChromium(chromiumArgs);
  try {
    const { page, errors } = await openPage(browser, `${url}marker.html${query}`, { width: 1100, height: 560 });
    await fn(page, errors);
  } finally {
    await browser.close();
    server.close();
  }
}

// The tracking mode's hook: frames stepped at a given time on the page's clock, what it drew.
type TrackHook = Omit<Hook, 'step'> & {
  step(ms: number): void;
  drawnPose(): { R: number[]; t: number[] } | null;
  track(): { settled: boolean; predicted: boolean; frames: number } | null;
  otherPoses(): { id: number; R: number[]; t: number[] }[];
  trackers(): number;
};

// The poses of seq shown one a frame at 30 fps on the page's clock from t0 (the animation loop
// stopped, so that only these frames reach the trackers): per frame, the pose drawn for marker
// 0, its best per-frame pose, its tracker's state, the other ids' drawn poses, the trackers.
async function showTracked(page: Page, seq: { R: Mat3; t: number[] }[], t0: number) {
  const rows = [];
  for (const [k, truth] of seq.entries()) {
    rows.push(
      await page.evaluate(
        ([p, ms]) => {
          const m = (window as unknown as { __marker: TrackHook }).__marker;
          m.setTruth(p);
          m.step(ms);
          return {
            drawn: m.drawnPose(),
            best: m.lastPose(),
            track: m.track(),
            others: m.otherPoses(),
            trackers: m.trackers(),
          };
        },
        [truth, t0 + (1000 / 30) * k] as const,
      ),
    );
  }
  return rows;
}

const median = (v: number[]) => {
  const s = [...v].sort((a, b) => a - b);
  return s.length % 2 ? s[(s.length - 1) / 2] : (s[s.length / 2 - 1] + s[s.length / 2]) / 2;
};

describe('marker AR page', () => {
  it('finds the marker, orders its corners and solves the true pose on synthetic frames', async () => {
    const b = buildDemo();
    expect(b.status, b.stderr).toBe(0);
    // The main page links the marker page, which links the printable marker.
    expect(readFileSync(path.join(demoSite, 'index.html'), 'utf8')).toContain('href="./marker.html"');
    const svg = readFileSync(path.join(demoSite, 'aruco-mip36h12-id0.svg'), 'utf8');
    expect(svg).toContain('<svg');
    await withMarkerPage(async (page, errors) => {
      expect(await page.locator('a[href="./aruco-mip36h12-id0.svg"]').count()).toBe(1);
      // The animated synthetic source runs on its own: frames go by, the marker is found.
      await page.waitForFunction(() => (window as unknown as { __marker: Hook }).__marker.framesSolved >= 5, null, {
        timeout: 30_000,
      });
      await page.screenshot({ path: path.join(shots, 'animated.png') });

      const size = await page.evaluate(() => (window as unknown as { __marker: Hook }).__marker.size());
      const K = await page.evaluate(() => (window as unknown as { __marker: Hook }).__marker.camera());
      expect(K.fx).toBeCloseTo(320 / Math.tan(Math.PI / 6), 6); // 60° horizontal on 640 px
      // From here on only the test's own frames: the animation loop stopped.
      await page.evaluate(() => {
        const m = (window as unknown as { __marker: Hook & { stopLoop(): void } }).__marker;
        m.stopLoop();
        m.resetCounters();
      });
      const truths = poses(24, size);
      // The 24 poses with js-aruco2's own corners, then with the page's sub-pixel refit.
      const run = async (refine: boolean) => {
        // These poses jump from one to the next: the per-frame solve is what is checked here (the
        // tracked drawing has its own test below).
        await page.evaluate(() =>
          (window as unknown as { __marker: Hook & { setTracking(on: boolean): void } }).__marker.setTracking(false),
        );
        await page.evaluate(
          (on) => (window as unknown as { __marker: Hook & { setRefine(on: boolean): void } }).__marker.setRefine(on),
          refine,
        );
        const rotErr: number[] = [],
          cornerErr: number[] = [],
          rows: string[] = [];
        let ghosts = 0;
        for (const [i, truth] of truths.entries()) {
          const got = await page.evaluate((p) => {
            const m = (window as unknown as { __marker: Hook }).__marker;
            m.setTruth(p);
            m.step();
            return { corners: m.lastCorners(), poses: m.lastPoses(), ghost: m.ghostVisible(), error: m.lastError() };
          }, truth);
          if (i % 6 === 0)
            await page.screenshot({
              path: path.join(shots, `pose-${String(i).padStart(2, '0')}${refine ? '-refined' : ''}.png`),
            });
          if (!got.corners) {
            rows.push(`${i}: not found`);
            continue;
          }
          const e = cornerError(got.corners, projectCorners(truth, size, K));
          cornerErr.push(e);
          expect(got.error, `pose ${i}`).toBe('');
          expect(got.poses.length, `pose ${i}: poses`).toBeGreaterThan(0);
          const re = rotationErrorDeg(got.poses[0].R, truth.R);
          rotErr.push(re);
          const ambiguous = got.poses.length > 1 && got.poses[1].rmsError < 2 * got.poses[0].rmsError;
          expect(got.ghost, `pose ${i}: ghost iff ambiguous`).toBe(ambiguous);
          if (ambiguous) ghosts++;
          rows.push(
            `${i}: corners ${e.toFixed(2)} px, rotation ${re.toFixed(3)}°, t err ${Math.hypot(...got.poses[0].t.map((v, k) => v - truth.t[k])).toFixed(2)} mm, rms ${got.poses.map((p) => p.rmsError.toFixed(3)).join(' / ')}`,
          );
        }
        console.log(
          `marker page, ${refine ? 'refined' : 'js-aruco2'} corners:\n${rows.join('\n')}\nmedian rotation error ${median(rotErr).toFixed(3)}° (max ${Math.max(...rotErr).toFixed(3)}°), median corner error ${median(cornerErr).toFixed(2)} px (max ${Math.max(...cornerErr).toFixed(2)}), found ${cornerErr.length}/${truths.length}, ghosts ${ghosts}`,
        );
        return { rotErr, cornerErr };
      };
      const raw = await run(false);
      const fit = await run(true);
      const c = await page.evaluate(() => {
        const m = (window as unknown as { __marker: Hook }).__marker;
        return { frames: m.frames, withMarker: m.framesWithMarker, solved: m.framesSolved, us: m.solveMicros() };
      });
      // Far and nearly frontal: the planar ambiguity, where the second pose fits about as well
      // (the ghost shows); not in the rotation figures, the two poses may swap there. With
      // js-aruco2's whole-pixel corners (with the refit they are exact enough to tell the two
      // apart on these noise-free frames).
      await page.evaluate(() =>
        (window as unknown as { __marker: Hook & { setRefine(on: boolean): void } }).__marker.setRefine(false),
      );
      let farGhosts = 0,
        farFound = 0;
      for (const [i, truth] of farPoses(8, size).entries()) {
        const got = await page.evaluate((p) => {
          const m = (window as unknown as { __marker: Hook }).__marker;
          m.setTruth(p);
          m.step();
          return { poses: m.lastPoses(), ghost: m.ghostVisible(), found: m.lastCorners() !== null };
        }, truth);
        if (!got.found) continue;
        farFound++;
        const ambiguous = got.poses.length > 1 && got.poses[1].rmsError < 2 * got.poses[0].rmsError;
        expect(got.ghost, `far pose ${i}: ghost iff ambiguous`).toBe(ambiguous);
        if (ambiguous) {
          if (farGhosts === 0) await page.screenshot({ path: path.join(shots, 'ghost.png') });
          farGhosts++;
        }
      }
      console.log(
        `marker page: frames ${c.frames}, with marker ${c.withMarker}, solved ${c.solved}; far: found ${farFound}/8, ghosts ${farGhosts}; ${c.us.toFixed(1)} µs per solve`,
      );
      // The corner order: each corner handed to the solver is the projection of its IPPE corner
      // (js-aruco2's corners are whole pixels on the dark side of the edge: about a pixel off).
      for (const [what, r] of [
        ['js-aruco2 corners', raw],
        ['refined corners', fit],
      ] as const) {
        expect(r.cornerErr.length, `${what}: poses where the marker was found`).toBeGreaterThanOrEqual(
          0.9 * truths.length,
        );
        expect(median(r.cornerErr), `${what}: median corner error, px`).toBeLessThan(1.5);
        expect(Math.max(...r.cornerErr), `${what}: worst corner error, px`).toBeLessThan(3);
        expect(r.rotErr.length).toBeGreaterThanOrEqual(20);
        expect(median(r.rotErr), `${what}: median rotation error, degrees`).toBeLessThan(1);
      }
      // The refit is closer to the true corners than js-aruco2's whole pixels.
      expect(median(fit.cornerErr)).toBeLessThan(median(raw.cornerErr));
      expect(c.solved, 'frames solved = frames with the marker').toBe(c.withMarker);
      expect(c.withMarker, 'frames with the marker').toBeGreaterThanOrEqual(0.9 * c.frames);
      expect(c.frames).toBeGreaterThanOrEqual(truths.length);
      expect(c.us).toBeGreaterThan(0);
      expect(farFound, 'far poses found').toBeGreaterThanOrEqual(6);
      expect(farGhosts, 'far poses drawn with a ghost').toBeGreaterThanOrEqual(1);
      expect(await page.locator('#stats').textContent()).toMatch(/fx = fy = 554\.3 px/);
      expect(errors).toEqual([]);
    });
  });

  it('tracks a moving marker: the drawn pose on every frame, through a miss', async () =>
    withMarkerPage(async (page, errors) => {
      const size = await page.evaluate(() => (window as unknown as { __marker: Hook }).__marker.size());
      // A smooth sequence: the marker 6 to 10 sides away, tilted 8 to 38 degrees about an axis that
      // turns slowly, spinning in its plane; frames 70-74 put it out of view (a detector miss).
      const facing: Mat3 = [1, 0, 0, 0, -1, 0, 0, 0, -1];
      const frames = 140;
      const seq = Array.from({ length: frames }, (_, k) => {
        const a = k / frames;
        const phi = 2 * Math.PI * (0.15 + 0.6 * a);
        const tilt = axisAngle(unit([Math.cos(phi), Math.sin(phi), 0]), ((23 + 15 * Math.sin(5 * a)) * Math.PI) / 180);
        const d = size * (8 + 2 * Math.sin(3 * a));
        const away = k >= 70 && k < 75;
        return {
          R: mul(tilt, mul(facing, axisAngle([0, 0, 1], 0.8 * a))),
          t: [away ? 10 * d : 0.15 * d * Math.sin(4 * a), 0.1 * d * Math.cos(3 * a), d],
        };
      });
      // The frames at 30 fps on the page's clock, the animation loop stopped (so that only these
      // frames reach the tracker).
      const t0 = await page.evaluate(() => {
        (window as unknown as { __marker: { stopLoop(): void } }).__marker.stopLoop();
        return performance.now() + 1000;
      });
      const rows = await showTracked(page, seq, t0);
      await page.screenshot({ path: path.join(shots, 'tracked.png') });
      const drawnErr: number[] = [],
        bestErr: number[] = [];
      for (const [k, r] of rows.entries()) {
        const away = k >= 70 && k < 75;
        expect(r.drawn, `frame ${k}: a drawn pose`).not.toBeNull();
        expect(r.track, `frame ${k}: the tracker's state`).not.toBeNull();
        expect(r.track!.predicted, `frame ${k}: predicted iff missed`).toBe(away);
        if (away) continue;
        const e = rotationErrorDeg(r.drawn!.R, seq[k].R);
        drawnErr.push(e);
        if (r.best) bestErr.push(rotationErrorDeg(r.best.R, seq[k].R));
        if (k > 0) expect(e, `frame ${k}: drawn pose, degrees off`).toBeLessThan(5);
        const dt = Math.hypot(...[0, 1, 2].map((c) => r.drawn!.t[c] - seq[k].t[c])) / Math.hypot(...seq[k].t);
        if (k > 0) expect(dt, `frame ${k}: drawn position, relative error`).toBeLessThan(0.05);
      }
      console.log(
        `tracked sequence: drawn pose median ${median(drawnErr).toFixed(3)}°, worst ${Math.max(...drawnErr.slice(1)).toFixed(3)}°; per-frame best pose median ${median(bestErr).toFixed(3)}°, worst ${Math.max(...bestErr).toFixed(3)}°`,
      );
      expect(median(drawnErr)).toBeLessThan(1);
      expect(rows.filter((r) => r.track!.settled).length, 'frames settled').toBeGreaterThanOrEqual(0.8 * frames);
      // A tracker per id js-aruco2 reported (the synthetic frames show id 0; the detector may
      // decode a stray quad as another id now and then).
      expect(rows[frames - 1].trackers, 'a tracker per id seen').toBeGreaterThanOrEqual(1);
      expect(errors).toEqual([]);
    }));

  it('tracks two markers at once: a tracker per id, the second drawn where it is', async () =>
    withMarkerPage(async (page, errors) => {
      const size = await page.evaluate(() => (window as unknown as { __marker: Hook }).__marker.size());
      // Marker 1 beside marker 0 in its plane (1.7 sides to its right); the pair centred in view,
      // 8 sides away, tilted 20 to 30 degrees about a turning axis.
      const offset = [1.7, 0] as const;
      const facing: Mat3 = [1, 0, 0, 0, -1, 0, 0, 0, -1];
      const frames = 60;
      const seq = Array.from({ length: frames }, (_, k) => {
        const a = k / frames;
        const phi = 2 * Math.PI * (0.1 + 0.3 * a);
        const R = mul(
          axisAngle(unit([Math.cos(phi), Math.sin(phi), 0]), ((25 + 5 * Math.sin(4 * a)) * Math.PI) / 180),
          facing,
        );
        const mid = [0, 1, 2].map((r) => R[3 * r] * 0.5 * offset[0] * size);
        return { R, t: [-mid[0], -mid[1], 8 * size - mid[2]] };
      });
      const t0 = await page.evaluate((o) => {
        const m = (window as unknown as { __marker: { stopLoop(): void; setSecondMarker(o: readonly number[]): void } })
          .__marker;
        m.stopLoop();
        m.setSecondMarker(o);
        return performance.now() + 1000;
      }, offset);
      const rows = await showTracked(page, seq, t0);
      await page.screenshot({ path: path.join(shots, 'two-markers.png') });
      const errs: number[] = [];
      for (const [k, r] of rows.entries()) {
        if (k < 3) continue; // the trackers' first frames
        expect(r.drawn, `frame ${k}: marker 0 drawn`).not.toBeNull();
        expect(rotationErrorDeg(r.drawn!.R, seq[k].R), `frame ${k}: marker 0, degrees off`).toBeLessThan(5);
        const second = r.others.find((o) => o.id === 1);
        expect(second, `frame ${k}: marker 1 tracked and drawn`).toBeDefined();
        const { R, t } = seq[k];
        const t1 = [0, 1, 2].map((c) => R[3 * c] * offset[0] * size + R[3 * c + 1] * offset[1] * size + t[c]);
        const e = rotationErrorDeg(second!.R, R);
        errs.push(e);
        expect(e, `frame ${k}: marker 1, degrees off`).toBeLessThan(5);
        const dt = Math.hypot(...[0, 1, 2].map((c) => second!.t[c] - t1[c])) / Math.hypot(...t1);
        expect(dt, `frame ${k}: marker 1's position, relative error`).toBeLessThan(0.05);
        expect(r.trackers, `frame ${k}: a tracker per id`).toBeGreaterThanOrEqual(2);
      }
      console.log(
        `two markers: marker 1's drawn pose median ${median(errs).toFixed(3)}°, worst ${Math.max(...errs).toFixed(3)}°`,
      );
      expect(errors).toEqual([]);
    }));

  it('calibrates the synthetic camera at a focal it is not told, keeps it and tracks with it', async () =>
    withMarkerPage(async (page, errors) => {
      type CalHook = {
        stopLoop(): void;
        setSyntheticFocal(fx: number | null): void;
        forgetCalibration(): void;
        startCalibration(): void;
        setTruth(p: { R: number[]; t: number[] }): void;
        step(): unknown;
        size(): number;
        calibration(): { views: number; focalStd: number; done: boolean; error: string } | null;
        calibrated(): { fx: number; fy: number; cx: number; cy: number } | null;
        intrinsics(): { fx: number };
        lastPose(): { R: number[]; t: number[] } | null;
      };
      // The page's own guess (its fov slider, 60 degrees) is fx = 554 px; the synthetic camera renders at 700.
      const trueFx = 700;
      const size = await page.evaluate((fx) => {
        const m = (window as unknown as { __marker: CalHook }).__marker;
        m.stopLoop();
        m.forgetCalibration();
        m.setSyntheticFocal(fx);
        m.startCalibration();
        return m.size();
      }, trueFx);
      // Views tilted 20-50 degrees about any axis, 5 to 8 sides away, each for one frame, until the
      // page says it is done.
      const views = posesFacing(
        80,
        size,
        41,
        (u) => 20 + 30 * u,
        (u) => 5 + 3 * u,
        [0.5, 0.35],
      );
      let frames = 0,
        progress: ReturnType<CalHook['calibration']> = null;
      for (const v of views) {
        ++frames;
        progress = await page.evaluate((p) => {
          const m = (window as unknown as { __marker: CalHook }).__marker;
          m.setTruth(p);
          m.step();
          return m.calibration();
        }, v);
        if (progress === null) break;
      }
      const cam = await page.evaluate(() => (window as unknown as { __marker: CalHook }).__marker.calibrated());
      console.log(
        `calibration: ${frames} frames, camera ${JSON.stringify(cam)} (true fx = fy = ${trueFx}, centre 319.5, 239.5)`,
      );
      expect(progress, 'the calibration finished').toBeNull();
      expect(cam, 'a calibrated camera').not.toBeNull();
      expect(Math.abs(cam!.fx / trueFx - 1), 'fx within 1 %').toBeLessThan(0.01);
      expect(Math.abs(cam!.fy / trueFx - 1), 'fy within 1 %').toBeLessThan(0.01);
      // Tracked with it: the pose's distance is the truth's (with the guessed 554 px it is 21 % short).
      const truth = views[3];
      const t = await page.evaluate((p) => {
        const m = (window as unknown as { __marker: CalHook }).__marker;
        m.setTruth(p);
        m.step();
        return m.lastPose()?.t ?? null;
      }, truth);
      expect(t).not.toBeNull();
      expect(Math.abs(Math.hypot(...t!) / Math.hypot(...truth.t) - 1), 'distance within 1 %').toBeLessThan(0.01);
      // Kept: a new page load uses it.
      await page.reload();
      await page.waitForSelector('body[data-ready="1"]', { state: 'attached', timeout: 30_000 });
      const kept = await page.evaluate(() => (window as unknown as { __marker: CalHook }).__marker.intrinsics());
      expect(kept.fx, 'the stored camera after a reload').toBe(cam!.fx);
      expect(errors).toEqual([]);
    }));

  it('solves the marker in camera frames (getUserMedia on a fake device playing a Y4M of the marker)', async () => {
    // demo/ built by the test above (same file, run in order).
    const W = 640,
      H = 480,
      size = 40;
    const K = { fx: 320 / Math.tan(Math.PI / 6), fy: 320 / Math.tan(Math.PI / 6), cx: (W - 1) / 2, cy: (H - 1) / 2 };
    const truth = poses(3, size)[2];
    mkdirSync(shots, { recursive: true });
    const y4m = path.join(shots, 'marker.y4m');
    writeFileSync(y4m, markerY4M(truth, size, K, W, H, 2));
    const fakeCamera = [
      '--use-fake-device-for-media-stream',
      '--use-fake-ui-for-media-stream',
      `--use-file-for-fake-video-capture=${y4m}`,
    ];
    await withMarkerPage(
      async (page, errors) => {
        await page.waitForFunction(
          () =>
            (window as unknown as { __marker: Hook & { source: string } }).__marker.source === 'camera' &&
            (window as unknown as { __marker: Hook }).__marker.framesSolved >= 3,
          null,
          { timeout: 30_000 },
        );
        await page.evaluate(() => (window as unknown as { __marker: Hook }).__marker.resetCounters());
        await page.waitForFunction(() => (window as unknown as { __marker: Hook }).__marker.frames >= 15, null, {
          timeout: 60_000,
        });
        const got = await page.evaluate(() => {
          const m = (window as unknown as { __marker: Hook & { source: string } }).__marker;
          return {
            source: m.source,
            camera: m.camera(),
            pose: m.lastPose(),
            corners: m.lastCorners(),
            frames: m.frames,
            withMarker: m.framesWithMarker,
            solved: m.framesSolved,
          };
        });
        await page.screenshot({ path: path.join(shots, 'camera.png') });
        expect(got.source).toBe('camera');
        expect([got.camera.width, got.camera.height]).toEqual([W, H]);
        expect(got.pose, 'a pose from the camera frames').not.toBeNull();
        const e = cornerError(got.corners!, projectCorners(truth, size, got.camera));
        const re = rotationErrorDeg(got.pose!.R, truth.R);
        console.log(
          `camera source: corners ${e.toFixed(2)} px, rotation ${re.toFixed(3)}°, t (${got.pose!.t.map((v) => v.toFixed(1))}) vs (${truth.t.map((v) => v.toFixed(1))}), frames ${got.frames}, with marker ${got.withMarker}, solved ${got.solved}`,
        );
        // The page refits the corners by default: measured 0.01 px and 0.015° here.
        expect(e, 'corner error, px').toBeLessThan(1);
        expect(re, 'rotation error, degrees').toBeLessThan(0.5);
        expect(got.solved).toBe(got.withMarker);
        expect(got.withMarker).toBeGreaterThanOrEqual(0.9 * got.frames);
        expect(errors).toEqual([]);
      },
      '?source=camera',
      fakeCamera,
    );
  });
});

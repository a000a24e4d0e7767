// The built demo in headless Chromium: no console errors; per preset the label's solution
// count is the library's for that configuration (solved here in Node), the frustums the
// three.js scene draws (read from the scene through a test hook) are those poses' cameras, and
// the rendered 3D view matches a committed reference image (pixelmatch, a small tolerance for
// anti-aliasing; UPDATE_DEMO_REFERENCES=1 rewrites the references); a mouse drag of a point
// handle changes the candidates and each still reprojects the three image points. The robust
// mode: the pose and inliers shown are estimateAbsolutePose's on the displayed problem (solved
// again here in Node), close to the truth, drawn where they are, and follow the sliders.
// Screenshots and image diffs in test-results/demo/.
import { describe, expect, it } from 'vitest';
import { existsSync, mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import pixelmatch from 'pixelmatch';
import { PNG } from 'pngjs';
import { init } from '../../dist/index.js';
import { launchChromium, serveDir } from '../node/browser.js';
import { root } from '../node/helpers.js';
import { buildDemo, demoSite, openPage } from './demo-site.js';
const shots = path.join(root, 'test-results', 'demo');
const references = path.join(root, 'tests', 'browser', 'references');
const SHOT = { width: 640, height: 400 }; // the 1280 x 800 view, halved: small committed files

type Drawn = {
  candidates: { k: number; visible: boolean; matrix: number[]; color: number }[];
  estimated: number[] | null;
  truth: number[];
};
type Demo = {
  presets: string[];
  presetInfo(n: string): { label: string; solutions: number; R: number[]; t: number[] };
  drawn(): Drawn;
  canvasPng(w: number, h: number): string;
  loadPreset(n: string): void;
  frame(): Promise<void>;
  pick(): number;
  setFourth(on: boolean): void;
  problem(): { pixels: number[][]; points: number[][]; K: { fx: number; fy: number; cx: number; cy: number } };
  result(): { R: number[]; t: number[]; isTruth: boolean }[];
  handleScreen(i: number): [number, number];
  robust(): {
    problem: {
      pixels: number[];
      points: number[];
      outlier: number[];
      K: { fx: number; fy: number; cx: number; cy: number };
    };
    settings: { n: number; outlierPct: number; noisePx: number; seed: number };
    rotDeg: number;
    centreErr: number;
    recall: number;
    precision: number;
    error: string;
    inliers: number[] | null;
    R: number[] | null;
    t: number[] | null;
  };
};

function reprojection(pose: { R: number[]; t: number[] }, p: ReturnType<Demo['problem']>): number {
  let worst = 0;
  for (let i = 0; i < 3; ++i) {
    const x = p.points[i];
    const c = [0, 1, 2].map(
      (r) => pose.R[3 * r] * x[0] + pose.R[3 * r + 1] * x[1] + pose.R[3 * r + 2] * x[2] + pose.t[r],
    );
    const b = [(p.pixels[i][0] - p.K.cx) / p.K.fx, (p.pixels[i][1] - p.K.cy) / p.K.fy, 1];
    const nb = Math.hypot(...b),
      nc = Math.hypot(...c);
    // angle between the bearing and the reprojected ray
    const cross = [b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]];
    worst = Math.max(worst, Math.hypot(...cross) / (nb * nc));
  }
  return worst;
}

// A pose's camera as three.js draws it (lambdatwist/three's convention, written out here): the
// centre -R^T t, local x = R^T e1, local y (up) = -R^T e2, local z (backwards) = -R^T e3.
function cameraMatrixError(matrix: number[], pose: { R: ArrayLike<number>; t: ArrayLike<number> }): number {
  const R = pose.R,
    t = pose.t;
  const centre = [0, 1, 2].map((k) => -(R[k] * t[0] + R[3 + k] * t[1] + R[6 + k] * t[2]));
  let e = 0;
  for (let col = 0; col < 3; ++col) {
    const sign = col === 0 ? 1 : -1;
    for (let row = 0; row < 3; ++row) e = Math.max(e, Math.abs(matrix[4 * col + row] - sign * R[3 * col + row]));
  }
  for (let row = 0; row < 3; ++row)
    e = Math.max(e, Math.abs(matrix[12 + row] - centre[row]) / (1 + Math.hypot(...centre)));
  return Math.max(e, Math.abs(matrix[15] - 1), ...[3, 7, 11].map((i) => Math.abs(matrix[i])));
}

// Each drawn frustum is one pose's camera, each pose drawn once.
function expectDrawnPoses(drawn: number[][], poses: { R: ArrayLike<number>; t: ArrayLike<number> }[], what: string) {
  expect(drawn.length, `${what}: frustums drawn`).toBe(poses.length);
  const used = new Set<number>();
  for (const m of drawn) {
    let best = -1,
      err = Infinity;
    poses.forEach((p, k) => {
      const e = cameraMatrixError(m, p);
      if (!used.has(k) && e < err) {
        err = e;
        best = k;
      }
    });
    expect(err, `${what}: a frustum is no pose's camera`).toBeLessThan(1e-9);
    used.add(best);
  }
}

// The rendered 3D view against its committed reference.
async function expectLooksLike(
  page: { evaluate: <T, A>(f: (a: A) => T | Promise<T>, a: A) => Promise<T> },
  name: string,
) {
  const url = await page.evaluate(
    (s) => (window as unknown as { __demo: Demo }).__demo.canvasPng(s.width, s.height),
    SHOT,
  );
  const actual = PNG.sync.read(Buffer.from(url.slice(url.indexOf(',') + 1), 'base64'));
  const file = path.join(references, `demo-${name}.png`);
  writeFileSync(path.join(shots, `${name}-view.png`), PNG.sync.write(actual));
  if (process.env.UPDATE_DEMO_REFERENCES === '1') {
    mkdirSync(references, { recursive: true });
    writeFileSync(file, PNG.sync.write(actual));
  }
  expect(existsSync(file), `${file} missing (UPDATE_DEMO_REFERENCES=1 writes it)`).toBe(true);
  const expected = PNG.sync.read(readFileSync(file));
  expect([actual.width, actual.height], name).toEqual([expected.width, expected.height]);
  const diff = new PNG({ width: actual.width, height: actual.height });
  const differing = pixelmatch(actual.data, expected.data, diff.data, actual.width, actual.height, { threshold: 0.1 });
  writeFileSync(path.join(shots, `${name}-diff.png`), PNG.sync.write(diff));
  // Measured: 0 pixels differ between runs here (swiftshader renders deterministically); 128
  // (0.05 %) leaves room for anti-aliasing on another CPU. A blank view differs in ~1,900 (the
  // scene is mostly background), a frustum drawn in another colour or place in hundreds.
  expect(differing, `${name}: pixels differing from ${file} (diff in test-results/demo/${name}-diff.png)`).toBeLessThan(
    0.0005 * actual.width * actual.height,
  );
  // Not a blank view that happens to equal a blank reference: the grid, the frustums and the
  // points make many distinct colours.
  const colours = new Set<number>();
  for (let i = 0; i < actual.data.length; i += 4) colours.add(actual.data.readUInt32BE(i));
  expect(colours.size, `${name}: distinct colours in the view`).toBeGreaterThan(50);
}

describe('demo', () => {
  it('draws every candidate, follows drags, and has no console errors', async () => {
    const b = buildDemo();
    expect(b.status, b.stderr).toBe(0);
    const { url, server } = await serveDir(demoSite);
    const browser = await launchChromium();
    const lt = await init();
    mkdirSync(shots, { recursive: true });
    try {
      const { page, errors } = await openPage(browser, `${url}index.html`, { width: 1280, height: 800 });
      const presets = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.presets);
      expect(presets.length).toBeGreaterThanOrEqual(6);
      for (const name of presets) {
        await page.evaluate(async (n) => {
          const d = (window as unknown as { __demo: Demo }).__demo;
          d.loadPreset(n);
          await d.frame();
        }, name);
        const problem = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.problem());
        const poses = lt.solveP3P(problem.pixels, problem.points, problem.K);
        // The preset's label and solution count are the solver's.
        const info = await page.evaluate((n) => (window as unknown as { __demo: Demo }).__demo.presetInfo(n), name);
        expect(info.solutions, `${name} (${info.label}): solutions`).toBe(poses.length);
        const inLabel = /(\d+) solutions?|\((\d+)\)/.exec(info.label);
        if (inLabel) expect(Number(inLabel[1] ?? inLabel[2]), `${name}: label "${info.label}"`).toBe(poses.length);
        expect(Number(await page.evaluate(() => document.body.dataset.frustums)), name).toBe(poses.length);
        // What the scene draws: one frustum per pose, at that pose's camera, in its colour.
        const drawn = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.drawn());
        expectDrawnPoses(
          drawn.candidates.map((f) => f.matrix),
          poses,
          name,
        );
        expect(new Set(drawn.candidates.map((f) => f.color)).size, `${name}: distinct colours`).toBe(poses.length);
        expect(cameraMatrixError(drawn.truth, info), `${name}: the true camera`).toBeLessThan(1e-9);
        const result = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.result());
        expect(
          result.some((r) => r.isTruth),
          `${name}: the truth is among the candidates`,
        ).toBe(true);
        await page.screenshot({ path: path.join(shots, `${name}.png`) });
        await expectLooksLike(page, name);
      }
      // P4P: with the fourth point on, the pick is the candidate that equals the truth.
      await page.evaluate(async () => {
        const d = (window as unknown as { __demo: Demo }).__demo;
        d.loadPreset('generic4');
        d.setFourth(true);
        await d.frame();
      });
      const picked = await page.evaluate(() => {
        const d = (window as unknown as { __demo: Demo }).__demo;
        return d.result()[d.pick()];
      });
      expect(picked.isTruth).toBe(true);
      await page.screenshot({ path: path.join(shots, 'generic4-p4p.png') });

      // A real mouse drag of handle 1.
      const before = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.result());
      const [x, y] = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.handleScreen(0));
      await page.mouse.move(x, y);
      await page.mouse.down();
      for (let k = 1; k <= 10; ++k) await page.mouse.move(x + 6 * k, y + 3 * k);
      await page.mouse.up();
      await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.frame());
      const after = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.result());
      const problem = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.problem());
      expect(JSON.stringify(after)).not.toBe(JSON.stringify(before));
      expect(after.length).toBeGreaterThan(0);
      for (const pose of after) expect(reprojection(pose, problem)).toBeLessThan(1e-6);
      await page.screenshot({ path: path.join(shots, 'after-drag.png') });

      // Robust mode, through its button: 200 points, 50% outliers, 1 px noise.
      await page.click('button[data-preset="robust"]');
      await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.frame());
      const rob = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.robust());
      expect(rob.settings.outlierPct).toBe(50);
      expect(rob.error).toBe('');
      const n = rob.problem.points.length / 3;
      expect(n).toBeGreaterThan(150);
      expect(Number(await page.evaluate(() => document.body.dataset.frustums))).toBe(1);
      const mine = lt.estimateAbsolutePose(
        new Float64Array(rob.problem.pixels),
        new Float64Array(rob.problem.points),
        rob.problem.K,
        { seed: 1 },
      );
      expect(rob.R).toEqual(Array.from(mine.pose.R));
      expect(rob.inliers).toEqual(Array.from(mine.inliers));
      const robDrawn = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.drawn());
      expect(robDrawn.candidates).toEqual([]);
      expectDrawnPoses([robDrawn.estimated!], [mine.pose], 'robust');
      expect(rob.rotDeg).toBeLessThan(2);
      expect(rob.recall).toBeGreaterThan(0.95);
      expect(rob.precision).toBeGreaterThan(0.9);
      expect(await page.locator('#robustControls').isVisible()).toBe(true);
      await page.screenshot({ path: path.join(shots, 'robust.png') });
      await expectLooksLike(page, 'robust');
      // Fewer points from the slider: the problem follows.
      await page.locator('#robustN').fill('60');
      await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.frame());
      const fewer = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.robust());
      expect(fewer.settings.n).toBe(60);
      expect(fewer.problem.points.length / 3).toBeLessThanOrEqual(60);
      expect(fewer.rotDeg).toBeLessThan(3);
      // Back to a P3P preset: the robust panel hides again.
      await page.evaluate(async () => {
        const d = (window as unknown as { __demo: Demo }).__demo;
        d.loadPreset('generic4');
        await d.frame();
      });
      expect(await page.locator('#robustControls').isVisible()).toBe(false);
      expect(Number(await page.evaluate(() => document.body.dataset.frustums))).toBe(4);
      expect(errors).toEqual([]);
    } finally {
      lt.dispose();
      await browser.close();
      server.close();
    }
  });
});

// The built demo in headless Chromium: no console errors; per preset the frustums drawn equal
// the library's pose count for that configuration (solved here in Node); a mouse drag of a
// point handle changes the candidates and each still reprojects the three image points;
// a screenshot per preset in test-results/demo/. The robust mode: the pose and inliers shown
// are estimateAbsolutePose's on the displayed problem (solved again here in Node), close to the
// truth, and follow the sliders.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { mkdirSync } from 'node:fs';
import path from 'node:path';
import { init } from '../../dist/index.js';
import { launchChromium, serveDir } from '../node/browser.js';
import { root } from '../node/helpers.js';
const shots = path.join(root, 'test-results', 'demo');

type Demo = {
  presets: string[]; loadPreset(n: string): void; frame(): Promise<void>; pick(): number; setFourth(on: boolean): void;
  problem(): { pixels: number[][]; points: number[][]; K: { fx: number; fy: number; cx: number; cy: number } };
  result(): { R: number[]; t: number[]; isTruth: boolean }[]; handleScreen(i: number): [number, number];
  robust(): {
    problem: { pixels: number[]; points: number[]; outlier: number[]; K: { fx: number; fy: number; cx: number; cy: number } };
    settings: { n: number; outlierPct: number; noisePx: number; seed: number }; rotDeg: number; centreErr: number;
    recall: number; precision: number; error: string; inliers: number[] | null; R: number[] | null; t: number[] | null;
  };
};

function reprojection(pose: { R: number[]; t: number[] }, p: ReturnType<Demo['problem']>): number {
  let worst = 0;
  for (let i = 0; i < 3; ++i) {
    const x = p.points[i];
    const c = [0, 1, 2].map((r) => pose.R[3 * r] * x[0] + pose.R[3 * r + 1] * x[1] + pose.R[3 * r + 2] * x[2] + pose.t[r]);
    const b = [(p.pixels[i][0] - p.K.cx) / p.K.fx, (p.pixels[i][1] - p.K.cy) / p.K.fy, 1];
    const nb = Math.hypot(...b), nc = Math.hypot(...c);
    // angle between the bearing and the reprojected ray
    const cross = [b[1] * c[2] - b[2] * c[1], b[2] * c[0] - b[0] * c[2], b[0] * c[1] - b[1] * c[0]];
    worst = Math.max(worst, Math.hypot(...cross) / (nb * nc));
  }
  return worst;
}

describe('demo', () => {
  it('draws every candidate, follows drags, and has no console errors', async () => {
    const vite = path.join(root, 'node_modules', 'vite', 'bin', 'vite.js');
    const b = spawnSync(process.execPath, [vite, 'build', '--config', path.join(root, 'demo', 'vite.config.ts'), '--logLevel', 'warn'],
      { cwd: path.join(root, 'demo'), encoding: 'utf8' });
    expect(b.status, b.stderr).toBe(0);
    const { url, server } = await serveDir(path.join(root, 'build', 'demo'));
    const browser = await launchChromium();
    const lt = await init();
    mkdirSync(shots, { recursive: true });
    try {
      const page = await browser.newPage({ viewport: { width: 1280, height: 800 } });
      const errors: string[] = [];
      page.on('console', (m) => { if (m.type() === 'error') errors.push(m.text()); });
      page.on('pageerror', (e) => errors.push(e.message));
      await page.goto(`${url}index.html`);
      await page.waitForSelector('body[data-ready="1"]', { state: 'attached', timeout: 30_000 });
      const presets = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.presets);
      expect(presets.length).toBeGreaterThanOrEqual(6);
      for (const name of presets) {
        await page.evaluate(async (n) => { const d = (window as unknown as { __demo: Demo }).__demo; d.loadPreset(n); await d.frame(); }, name);
        const problem = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.problem());
        const expected = lt.solveP3P(problem.pixels, problem.points, problem.K).length;
        const drawn = Number(await page.evaluate(() => document.body.dataset.frustums));
        expect(drawn, name).toBe(expected);
        const result = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.result());
        expect(result.some((r) => r.isTruth), `${name}: the truth is among the candidates`).toBe(true);
        await page.screenshot({ path: path.join(shots, `${name}.png`) });
      }
      // P4P: with the fourth point on, the pick is the candidate that equals the truth.
      await page.evaluate(async () => { const d = (window as unknown as { __demo: Demo }).__demo; d.loadPreset('generic4'); d.setFourth(true); await d.frame(); });
      const picked = await page.evaluate(() => { const d = (window as unknown as { __demo: Demo }).__demo; return d.result()[d.pick()]; });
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
      const mine = lt.estimateAbsolutePose(new Float64Array(rob.problem.pixels), new Float64Array(rob.problem.points), rob.problem.K, { seed: 1 });
      expect(rob.R).toEqual(Array.from(mine.pose.R));
      expect(rob.inliers).toEqual(Array.from(mine.inliers));
      expect(rob.rotDeg).toBeLessThan(2);
      expect(rob.recall).toBeGreaterThan(0.95);
      expect(rob.precision).toBeGreaterThan(0.9);
      expect(await page.locator('#robustControls').isVisible()).toBe(true);
      await page.screenshot({ path: path.join(shots, 'robust.png') });
      // Fewer points from the slider: the problem follows.
      await page.locator('#robustN').fill('60');
      await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.frame());
      const fewer = await page.evaluate(() => (window as unknown as { __demo: Demo }).__demo.robust());
      expect(fewer.settings.n).toBe(60);
      expect(fewer.problem.points.length / 3).toBeLessThanOrEqual(60);
      expect(fewer.rotDeg).toBeLessThan(3);
      // Back to a P3P preset: the robust panel hides again.
      await page.evaluate(async () => { const d = (window as unknown as { __demo: Demo }).__demo; d.loadPreset('generic4'); await d.frame(); });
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

// A static page that loads dist/ as an ES module in Chromium, for the Web Worker and soak tests:
// window.lt_run(name, args) runs one of the page's routines (below) on the main thread and
// returns its JSON result; solve.js also runs in module Web Workers (postMessage [name, args]).
import { symlinkSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { launchChromium, serveDir } from '../node/browser.js';
import { root, tempDir } from '../node/helpers.js';

// Shared by the page and its workers: solve every problem of a seeded dataset, with bad calls
// in between (they must throw LambdaTwistError and change nothing), and return the flat poses.
const SOLVE_JS = `import { init, LambdaTwistError } from './dist/index.js';
import { initEval, samplesToProblems } from './dist/eval/index.js';
// The handler is set before the module is ready, so that no early message is lost.
let lt, ev;
export const ready = Promise.all([init(), initEval()]).then(([solver, evaluation]) => { lt = solver; ev = evaluation; });
export const routines = {
  // Single solves of n generic samples (seed), then the same as one batch: poses and counts.
  solveAll({ n, seed }) {
    const { bearings, points } = samplesToProblems(ev.generate('generic', n, seed));
    const singles = new Float64Array(76 * n), counts = new Uint8Array(n), out = new Float64Array(76);
    const bad = new Float64Array(9).fill(NaN);
    let rejected = 0;
    for (let i = 0; i < n; ++i) {
      if (i % 7 === 0) {
        try { lt.solveP3PInto(bad, points.subarray(9 * i, 9 * i + 9), out); } catch (e) { if (e instanceof LambdaTwistError && e.code === 'NON_FINITE') ++rejected; }
      }
      counts[i] = lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
      singles.set(out.subarray(0, 19 * counts[i]), 76 * i);
    }
    const batch = lt.solveP3PBatch(bearings, points);
    let batchMismatches = 0;
    for (let i = 0; i < n; ++i) {
      if (batch.counts[i] !== counts[i]) ++batchMismatches;
      for (let v = 0; v < 19 * counts[i]; ++v) if (!Object.is(batch.poses[76 * i + v], singles[76 * i + v])) ++batchMismatches;
    }
    return { simd: lt.simd, counts: Array.from(counts), poses: Array.from(singles), rejected, batchMismatches };
  },
  // n single solves cycling over 10^4 problems, wasm memory sampled every n / 10.
  soak({ n }) {
    const { bearings, points } = samplesToProblems(ev.generate('generic', 10000, 5));
    const out = new Float64Array(76), memory = [];
    const t0 = performance.now();
    for (let i = 0; i < n; ++i) {
      const k = i % 10000;
      lt.solveP3PInto(bearings.subarray(9 * k, 9 * k + 9), points.subarray(9 * k, 9 * k + 9), out);
      if (i % (n / 10) === 0) memory.push(lt.memoryBytes);
    }
    memory.push(lt.memoryBytes);
    const heap = performance.memory ? performance.memory.usedJSHeapSize : null;
    return { memory, seconds: (performance.now() - t0) / 1000, heap };
  },
};
if (typeof window === 'undefined') {
  self.onmessage = async (e) => { await ready; const [name, args] = e.data; self.postMessage(routines[name](args)); };
}
`;

const PAGE_JS = `import { ready, routines } from './solve.js';
await ready;
window.lt_run = (name, args) => routines[name](args);
// Runs a routine in \`workers\` module workers at once; resolves with their results in order.
window.lt_workers = (workers, name, args) => Promise.all(Array.from({ length: workers }, () => new Promise((resolve, reject) => {
  const w = new Worker('./solve.js', { type: 'module' });
  w.onmessage = (e) => { resolve(e.data); w.terminate(); };
  w.onerror = (e) => reject(new Error(e.message));
  w.postMessage([name, args]);
})));
document.body.dataset.ready = '1';
`;

export async function openSolverPage() {
  const dir = tempDir();
  symlinkSync(path.join(root, 'dist'), path.join(dir, 'dist'));
  writeFileSync(path.join(dir, 'solve.js'), SOLVE_JS);
  writeFileSync(path.join(dir, 'page.js'), PAGE_JS);
  writeFileSync(
    path.join(dir, 'index.html'),
    '<!doctype html><html><head><link rel="icon" href="data:,"></head><body><script type="module" src="./page.js"></script></body></html>\n',
  );
  const { url, server } = await serveDir(dir);
  const browser = await launchChromium();
  const page = await browser.newPage();
  const errors: string[] = [];
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  await page.goto(url);
  await page.waitForSelector('body[data-ready="1"]', { state: 'attached', timeout: 60_000 });
  return {
    page,
    errors,
    async close() {
      await browser.close();
      server.close();
    },
  };
}

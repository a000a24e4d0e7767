// The JS call of two builds of the package in one process: node scripts/ab-js-call.mjs DIST_A DIST_B
// [rounds=21] [solves per pass=200000]. For each build, solveP3PInto and solveP3P on 10^4 held
// problems (Float64Array(9) views on one buffer, cycled) beside the module's own one-at-a-time
// solve in module memory; the order reversed every other round. Prints each figure's median and its median
// per-round difference to the module's solve, and B/A per round. (To keep a build as A:
// cp -r dist /tmp/dist-a before changing js/src.) The poses of A and B are compared first.
import path from 'node:path';
import { pathToFileURL } from 'node:url';

const [dirA, dirB] = process.argv.slice(2, 4).map((d) => pathToFileURL(path.resolve(d)).href);
if (!dirA || !dirB) throw new Error('usage: node scripts/ab-js-call.mjs DIST_A DIST_B [rounds] [solves per pass]');
const rounds = Number(process.argv[4] ?? 21),
  n = Number(process.argv[5] ?? 200_000),
  cycle = 10_000;
const ma = await import(`${dirA}/index.js`),
  mb = await import(`${dirB}/index.js`);
const { initEval, samplesToProblems } = await import(`${dirB}/eval/index.js`);
const la = await ma.init(),
  lb = await mb.init();
const ev = await initEval();
const { bearings, points } = samplesToProblems(ev.generate('generic', cycle, 1));
const ys = [],
  xs = [];
for (let i = 0; i < cycle; ++i) {
  ys.push(bearings.subarray(9 * i, 9 * i + 9)); // views on one buffer: the baseline's layout (bench-wasm.mjs)
  xs.push(points.subarray(9 * i, 9 * i + 9));
}
const oa = new Float64Array(76),
  ob = new Float64Array(76);
for (let i = 0; i < cycle; ++i) {
  const ca = la.solveP3PInto(ys[i], xs[i], oa),
    cb = lb.solveP3PInto(ys[i], xs[i], ob);
  if (ca !== cb || oa.subarray(0, 19 * ca).some((v, k) => !Object.is(v, ob[k])))
    throw new Error(`A and B differ on problem ${i}`);
}
let sink = 0;
const timed = (lt, out) => ({
  into() {
    const t0 = performance.now();
    for (let i = 0; i < n; ++i) sink += lt.solveP3PInto(ys[i % cycle], xs[i % cycle], out);
    return ((performance.now() - t0) * 1e6) / n;
  },
  objects() {
    const t0 = performance.now();
    for (let i = 0; i < n; ++i) sink += lt.solveP3P(ys[i % cycle], xs[i % cycle]).length;
    return ((performance.now() - t0) * 1e6) / n;
  },
});
const batch = lb.createBatch(cycle);
batch.bearings.set(bearings);
batch.points.set(points);
const a = timed(la, oa),
  b = timed(lb, ob);
const passes = {
  module() {
    const t0 = performance.now();
    for (let i = 0; i < n; i += cycle) lb.solveBatch(batch, cycle, { scalar: true });
    return ((performance.now() - t0) * 1e6) / (Math.ceil(n / cycle) * cycle);
  },
  intoA: a.into,
  intoB: b.into,
  objectsA: a.objects,
  objectsB: b.objects,
};
const t = Object.fromEntries(Object.keys(passes).map((k) => [k, []]));
for (let r = 0; r < rounds; ++r) {
  const order = Object.keys(passes);
  if (r % 2) order.reverse();
  for (const k of order) t[k].push(passes[k]());
}
const median = (v) => [...v].sort((x, y) => x - y)[v.length >> 1];
for (const k of Object.keys(t)) {
  console.log(
    `${k.padEnd(9)} median ${median(t[k]).toFixed(1)} ns, per-round difference to module ${median(t[k].map((v, i) => v - t.module[i])).toFixed(1)} ns`,
  );
}
const ratio = (x, y) => median(t[x].map((v, i) => v / t[y][i])).toFixed(3);
console.log(
  `B/A per round: solveP3PInto ${ratio('intoB', 'intoA')}, solveP3P ${ratio('objectsB', 'objectsA')}${sink < 0 ? ' ' : ''}`,
);

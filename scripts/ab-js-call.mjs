// The JS call of two builds of the package in one process: node scripts/ab-js-call.mjs DIST_A DIST_B
// [rounds=21] [solves per pass=200000]. For each build, solveP3PInto and solveP3P on 10^4 held
// problems beside the module's own one-at-a-time solve in module memory, in alternating rounds
// (scripts/bench-wasm.mjs's problems, passes and rounds). Prints each figure's median and its
// median per-round difference to the module's solve, and B/A per round. (To keep a build as A:
// cp -r dist /tmp/dist-a before changing js/src.) The poses of A and B are compared first.
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { alternatingRounds, heldProblems, jsCalls, median, medianOver, moduleSolve } from './bench-wasm.mjs';

const [dirA, dirB] = process.argv.slice(2, 4).map((d) => pathToFileURL(path.resolve(d)).href);
if (!dirA || !dirB) throw new Error('usage: node scripts/ab-js-call.mjs DIST_A DIST_B [rounds] [solves per pass]');
const rounds = Number(process.argv[4] ?? 21);
const n = Number(process.argv[5] ?? 200_000);
const cycle = 10_000;
const ma = await import(`${dirA}/index.js`);
const mb = await import(`${dirB}/index.js`);
const { initEval, samplesToProblems } = await import(`${dirB}/eval/index.js`);
const la = await ma.init();
const lb = await mb.init();
const ev = await initEval();
const { bearings, points } = samplesToProblems(ev.generate('generic', cycle, 1));
const held = heldProblems(bearings, points, cycle);
const oa = new Float64Array(76);
const ob = new Float64Array(76);
for (let i = 0; i < cycle; ++i) {
  const ca = la.solveP3PInto(held.ys[i], held.xs[i], oa);
  const cb = lb.solveP3PInto(held.ys[i], held.xs[i], ob);
  if (ca !== cb || oa.subarray(0, 19 * ca).some((v, k) => !Object.is(v, ob[k])))
    throw new Error(`A and B differ on problem ${i}`);
}
const a = jsCalls(la, held, oa);
const b = jsCalls(lb, held, ob);
const own = moduleSolve(lb, bearings, points, cycle);
const t = alternatingRounds(
  {
    module: () => own.pass(n),
    intoA: () => a.into(n),
    intoB: () => b.into(n),
    objectsA: () => a.objects(n),
    objectsB: () => b.objects(n),
  },
  rounds,
);
for (const k of Object.keys(t)) {
  console.log(
    `${k.padEnd(9)} median ${median(t[k]).toFixed(1)} ns, per-round difference to module ${medianOver(t, k, 'module').toFixed(1)} ns`,
  );
}
const ratio = (x, y) => median(t[x].map((v, i) => v / t[y][i])).toFixed(3);
console.log(
  `B/A per round: solveP3PInto ${ratio('intoB', 'intoA')}, solveP3P ${ratio('objectsB', 'objectsA')}${a.sink + b.sink < 0 ? ' ' : ''}`,
);

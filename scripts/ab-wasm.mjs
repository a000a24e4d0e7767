// Two builds of the SIMD module against each other: node scripts/ab-wasm.mjs A.wasm B.wasm
// [processes=8] [rounds=21] [datasets=generic,narrow,near-degenerate] [--batch]. Prints B/A per
// process and dataset, and the mean and median over the processes. With --batch it times the
// batch solve (two problems per vector) instead of the one-at-a-time one.
//
// Each process loads the package from dist/ four times, each copy with A's or B's module in place
// of lambdatwist-simd.wasm, in the order A B B A or, in every other process, B A A B. It solves
// each dataset's first 10^4 problems one at a time in module memory (moduleSolve of
// bench-wasm.mjs) in alternating rounds. The module loaded first in a process can run up to ~5 %
// faster, and a process's placement moves a module by a few %, so one process's ratio carries a
// few % of its own: only the balanced orders and the mean over processes resolve a difference of
// 1-2 %. B/A in a process is the ratio of the means of B's and A's two positions, each position the
// median over rounds of its time over the first position's. Each process also checks that A and B
// return the same counts and poses, bit for bit, on the problems it times.
import { execFileSync } from 'node:child_process';
import { copyFileSync, cpSync, mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { alternatingRounds, median, moduleSolve } from './bench-wasm.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const cycle = 10_000;

// One process: the modules in `order` (file paths), each dataset's position ratios as JSON.
async function child(order, rounds, datasets, scalar) {
  const work = mkdtempSync(path.join(tmpdir(), 'ab-wasm-'));
  try {
    const modules = [];
    for (const [i, file] of order.entries()) {
      const dir = path.join(work, `m${i}`);
      cpSync(path.join(root, 'dist'), dir, { recursive: true });
      copyFileSync(file, path.join(dir, 'lambdatwist-simd.wasm'));
      const pkg = await import(pathToFileURL(path.join(dir, 'index.js')).href);
      modules.push(await pkg.init({ simd: true }));
    }
    const { initEval, samplesToProblems } = await import(pathToFileURL(path.join(root, 'dist/eval/index.js')).href);
    const ev = await initEval();
    const out = {};
    for (const ds of datasets) {
      const { bearings, points } = samplesToProblems(ev.generate(ds, cycle, 1));
      const solves = modules.map((m) => moduleSolve(m, bearings, points, cycle, scalar));
      // modules[0] and modules[1] are A and B in either order.
      const [x, y] = solves.slice(0, 2).map((s) => {
        s.pass(cycle);
        return s.batch;
      });
      const same = (u, v) => u.length === v.length && u.every((e, i) => Object.is(e, v[i]));
      if (!same(x.counts, y.counts) || !same(x.poses, y.poses)) throw new Error(`A and B differ on ${ds}`);
      const passes = Object.fromEntries(solves.map((s, i) => [i, () => s.pass(200_000)]));
      const t = alternatingRounds(passes, rounds);
      out[ds] = modules.map((_, i) => median(t[i].map((v, k) => v / t[0][k])));
    }
    return out;
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
}

const batch = process.argv.includes('--batch');
const args = process.argv.slice(2).filter((a) => a !== '--batch');
if (args[0] === '--child') {
  const [, a, b, first, rounds, datasets] = args;
  const order = first === 'a' ? [a, b, b, a] : [b, a, a, b];
  console.log(JSON.stringify(await child(order, Number(rounds), datasets.split(','), !batch)));
} else {
  const [a, b, processes = '8', rounds = '21', datasets = 'generic,narrow,near-degenerate'] = args;
  if (!a || !b) throw new Error('usage: node scripts/ab-wasm.mjs A.wasm B.wasm [processes] [rounds] [datasets]');
  const ratios = {};
  for (let p = 0; p < Number(processes); ++p) {
    const first = p % 2 === 0 ? 'a' : 'b';
    const self = fileURLToPath(import.meta.url);
    const r = JSON.parse(
      execFileSync(
        process.execPath,
        [self, '--child', path.resolve(a), path.resolve(b), first, rounds, datasets, ...(batch ? ['--batch'] : [])],
        { encoding: 'utf8' },
      ),
    );
    const cells = [];
    for (const [ds, m] of Object.entries(r)) {
      const pair = (m[1] + m[2]) / (1 + m[3]);
      const ba = first === 'a' ? pair : 1 / pair;
      if (!ratios[ds]) ratios[ds] = [];
      ratios[ds].push(ba);
      cells.push(`${ds} ${ba.toFixed(4)}`);
    }
    console.log(`process ${p + 1} (${first === 'a' ? 'A B B A' : 'B A A B'}): ${cells.join(', ')}`);
  }
  console.log(`A and B returned the same counts and poses in every process (${batch ? 'batch' : 'one at a time'})`);
  for (const [ds, v] of Object.entries(ratios)) {
    const mean = v.reduce((s, x) => s + x, 0) / v.length;
    const sd = Math.sqrt(v.reduce((s, x) => s + (x - mean) ** 2, 0) / Math.max(v.length - 1, 1));
    const sorted = [...v].sort((x, y) => x - y);
    const median = (sorted[(sorted.length - 1) >> 1] + sorted[sorted.length >> 1]) / 2;
    console.log(
      `${ds.padEnd(16)} B/A mean ${mean.toFixed(4)}, median ${median.toFixed(4)} over ${v.length} processes (sd ${sd.toFixed(4)}, range ${sorted[0].toFixed(4)}-${sorted.at(-1).toFixed(4)})`,
    );
  }
}

// The wasm module against the native tool on the same data in the same run: single solves
// from JS (with argument passing and reading results), batch solves, and cold init().
import { spawnSync } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');
const nativeTool = path.join(root, 'build', 'native', 'cpp', 'lambdatwist-native');

// What this script and scripts/ab-js-call.mjs share: the problems a caller holds, the JS calls
// and the module's own solve timed on them, rounds in alternating order, their medians.

export const median = (a) => [...a].sort((x, y) => x - y)[Math.floor(a.length / 2)];

/**
 * `cycle` problems as a caller holds them, a Float64Array(9) each for y and for x: views made
 * once on one buffer, the same data in the same contiguous layout as the module's own solve
 * reads, so that what is timed is the call.
 */
export function heldProblems(bearings, points, cycle) {
  const ys = [];
  const xs = [];
  for (let i = 0; i < cycle; ++i) {
    ys.push(bearings.subarray(9 * i, 9 * i + 9));
    xs.push(points.subarray(9 * i, 9 * i + 9));
  }
  return { ys, xs };
}

/**
 * Timed passes of n JS calls on held problems (cycled), in ns per solve: solveP3PInto into `out`
 * (or another output), solveP3P (with R and t of every pose read, or only the count). `sink`
 * keeps the results live.
 */
export function jsCalls(lt, held, out) {
  const cycle = held.ys.length;
  const calls = {
    sink: 0,
    into(n, into = out, ys = held.ys, xs = held.xs) {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i) calls.sink += lt.solveP3PInto(ys[i % cycle], xs[i % cycle], into);
      return ((performance.now() - t0) * 1e6) / n;
    },
    objects(n, read = false) {
      const t0 = performance.now();
      for (let i = 0; i < n; ++i) {
        const poses = lt.solveP3P(held.ys[i % cycle], held.xs[i % cycle]);
        if (read) for (const p of poses) calls.sink += p.R[0] + p.t[2];
        else calls.sink += poses.length;
      }
      return ((performance.now() - t0) * 1e6) / n;
    },
  };
  return calls;
}

/**
 * The module's own one-at-a-time solve (the scalar batch) in module memory, on the first `cycle`
 * problems: the baseline of the JS path's cost. `pass(n)` solves whole cycles, ns per solve.
 * With `scalar` false, the batch solve (two problems per vector) instead.
 */
export function moduleSolve(lt, bearings, points, cycle, scalar = true) {
  const batch = lt.createBatch(cycle);
  batch.bearings.set(bearings.subarray(0, 9 * cycle));
  batch.points.set(points.subarray(0, 9 * cycle));
  return {
    batch, // its counts and poses are the last pass's
    pass(n) {
      const t0 = performance.now();
      for (let i = 0; i < n; i += cycle) lt.solveBatch(batch, cycle, { scalar });
      return ((performance.now() - t0) * 1e6) / (Math.ceil(n / cycle) * cycle);
    },
    dispose: () => batch.dispose(),
  };
}

/**
 * `rounds` rounds of the passes (name -> pass), the order reversed every other round; per name,
 * its values by round. This machine's speed drifts from pass to pass: a difference within a
 * round mostly cancels the drift that a difference of two medians over different passes carries.
 */
export function alternatingRounds(passes, rounds) {
  const t = Object.fromEntries(Object.keys(passes).map((k) => [k, []]));
  for (let r = 0; r < rounds; ++r) {
    const order = Object.keys(passes);
    if (r % 2) order.reverse();
    for (const k of order) t[k].push(passes[k]());
  }
  return t;
}

/** The median over the rounds of `name`'s difference to `base` in the same round. */
export const medianOver = (t, name, base) => median(t[name].map((v, k) => v - t[base][k]));

export async function benchWasm({ samples = 1_000_000, repeat = 5 } = {}) {
  const { init } = await import(pathToFileURL(path.join(root, 'dist', 'index.js')).href);
  const { initEval, samplesToBytes, samplesToProblems } = await import(
    pathToFileURL(path.join(root, 'dist', 'eval', 'index.js')).href
  );
  const lt = await init();
  const ev = await initEval();
  const data = ev.generate('generic', samples, 1);
  ev.dispose();
  const dir = mkdtempSync(path.join(tmpdir(), 'lambdatwist-bench-'));
  const file = path.join(dir, 'generic.bin');
  writeFileSync(file, samplesToBytes(data));
  const { bearings, points } = samplesToProblems(data);

  const rows = [];
  let isa = '';
  const nativeRun = (p = 'single') => {
    const r = spawnSync(nativeTool, ['bench', '--input', file, '--repeat', String(repeat), '--json', '--path', p], {
      encoding: 'utf8',
    });
    if (r.status !== 0) throw new Error(`native bench failed: ${r.stderr}`);
    const j = JSON.parse(r.stdout);
    if (p === 'batch') isa = j.isa;
    return j.median_ns;
  };
  // The JS calls are timed on problems a caller already holds (10^4 of them, cycled: see
  // heldProblems). Two subarray views made per call, as a caller slicing one big array would:
  // the "views" row; 2 x 10^4 arrays of their own (slice()), which differ from the held views
  // only in where the data sits: the "sliced" row.
  const cycle = 10_000;
  const held = heldProblems(bearings, points, cycle);
  const sliced = {
    ys: held.ys.map((y) => y.slice()),
    xs: held.xs.map((x) => x.slice()),
  };
  const calls = jsCalls(lt, held, new Float64Array(76));
  const single = (n = samples) => calls.into(n);
  // solveP3PInto into the module's own output (lt.poseView, read once a pass: it grows no memory).
  const intoView = (n = samples) => calls.into(n, lt.poseView);
  const intoViewSliced = (n = samples) => calls.into(n, lt.poseView, sliced.ys, sliced.xs);
  const out = new Float64Array(76);
  const singleViews = () => {
    const t0 = performance.now();
    for (let i = 0; i < samples; ++i)
      lt.solveP3PInto(bearings.subarray(9 * i, 9 * i + 9), points.subarray(9 * i, 9 * i + 9), out);
    return ((performance.now() - t0) * 1e6) / samples;
  };
  const objects = (read, n = samples) => calls.objects(n, read);
  const chunk = 10_000;
  const result = (await import(pathToFileURL(path.join(root, 'dist', 'index.js')).href)).createBatchResult(chunk);
  const batch = (solver, scalar = false) => {
    const t0 = performance.now();
    for (let i = 0; i < samples; i += chunk) {
      const m = Math.min(chunk, samples - i);
      solver.solveP3PBatch(bearings.subarray(9 * i, 9 * (i + m)), points.subarray(9 * i, 9 * (i + m)), result, {
        scalar,
      });
    }
    return ((performance.now() - t0) * 1e6) / samples;
  };
  const base = await init({ simd: false });
  // Zero-copy: problems already written into module-owned batches (as a caller that fills
  // them directly would), solved in place.
  const batches = [];
  for (let i = 0; i < samples; i += chunk) {
    const m = Math.min(chunk, samples - i);
    const b = lt.createBatch(m);
    b.bearings.set(bearings.subarray(9 * i, 9 * (i + m)));
    b.points.set(points.subarray(9 * i, 9 * (i + m)));
    batches.push(b);
  }
  // The same module's one-at-a-time solve in module memory, on the same 10^4 problems as the JS
  // calls: the baseline of the JS path's cost.
  const own = moduleSolve(lt, bearings, points, cycle);
  const inModuleCycle = (n = samples) => own.pass(n);
  const inPlace = (scalar = false) => {
    const t0 = performance.now();
    for (const b of batches) lt.solveBatch(b, b.capacity, { scalar });
    return ((performance.now() - t0) * 1e6) / samples;
  };
  // Interleave the passes so that machine noise hits every row alike.
  const t = {
    native: [],
    nativeBatch: [],
    single: [],
    intoView: [],
    intoViewSliced: [],
    singleViews: [],
    objects: [],
    objectsRead: [],
    inModule: [],
    batch: [],
    batchScalar: [],
    batchBase: [],
    inPlace: [],
    inPlaceScalar: [],
  };
  for (let k = 0; k < repeat; ++k) {
    t.native.push(nativeRun());
    t.nativeBatch.push(nativeRun('batch'));
    t.batchScalar.push(batch(lt, true));
    t.inModule.push(inModuleCycle());
    t.single.push(single());
    t.intoView.push(intoView());
    t.intoViewSliced.push(intoViewSliced());
    t.singleViews.push(singleViews());
    t.objects.push(objects(false));
    t.objectsRead.push(objects(true));
    t.batch.push(batch(lt));
    t.batchBase.push(batch(base));
    t.inPlace.push(inPlace());
    t.inPlaceScalar.push(inPlace(true));
  }
  // What the JS path adds, measured apart: shorter passes, each JS pass beside a pass of the
  // module's own solve in alternating rounds; the figure is the median of the per-round
  // differences.
  const pairedSamples = Math.min(samples, 200_000);
  const pairedRounds = 4 * repeat + 1;
  const paired = alternatingRounds(
    {
      inModule: () => inModuleCycle(pairedSamples),
      single: () => single(pairedSamples),
      intoView: () => intoView(pairedSamples),
      intoViewSliced: () => intoViewSliced(pairedSamples),
      objects: () => objects(false, pairedSamples),
      objectsRead: () => objects(true, pairedSamples),
    },
    pairedRounds,
  );
  const pairedOver = (name) => medianOver(paired, name, 'inModule');

  const native = median(t.native);
  rows.push(['native (lambdatwist-native bench, median of passes)', native]);
  rows.push(['wasm SIMD, one-at-a-time solve in module memory (10^4 cycled)', median(t.inModule)]);
  rows.push(['wasm SIMD, solveP3PInto from JS (10^4 cycled)', median(t.single)]);
  rows.push(['wasm SIMD, solveP3PInto into lt.poseView (no copy)', median(t.intoView)]);
  rows.push(['wasm SIMD, the same, inputs sliced (an ArrayBuffer each)', median(t.intoViewSliced)]);
  rows.push(['wasm SIMD, solveP3PInto, two subarray views made per call', median(t.singleViews)]);
  rows.push(['wasm SIMD, solveP3P (Pose objects, 10^4 cycled)', median(t.objects)]);
  rows.push(['wasm SIMD, solveP3P, R and t of every pose read', median(t.objectsRead)]);
  rows.push([`native p3p_batch (${isa})`, median(t.nativeBatch)]);
  rows.push(['wasm SIMD, solveP3PBatch (chunks of 10^4, two lanes)', median(t.batch)]);
  rows.push(['wasm SIMD module, solveP3PBatch { scalar: true }', median(t.batchScalar)]);
  rows.push(['wasm baseline, solveP3PBatch (scalar loop)', median(t.batchBase)]);
  rows.push(['wasm SIMD, solveBatch in module memory (no copies, two lanes)', median(t.inPlace)]);
  rows.push(['wasm SIMD, solveBatch in module memory { scalar: true }', median(t.inPlaceScalar)]);

  // Cold init(): a fresh Node process each time, timing import + init and init alone.
  const probe = `const t0 = performance.now(); const m = await import(${JSON.stringify(pathToFileURL(path.join(root, 'dist', 'index.js')).href)});
const t1 = performance.now(); const lt = await m.init(); const t2 = performance.now();
console.log(JSON.stringify({ importMs: t1 - t0, initMs: t2 - t1 }));`;
  const cold = [];
  for (let k = 0; k < 7; ++k) {
    const r = spawnSync(process.execPath, ['--input-type=module', '-e', probe], { encoding: 'utf8' });
    cold.push(JSON.parse(r.stdout));
  }
  rmSync(dir, { recursive: true, force: true });
  for (const b of batches) b.dispose();
  own.dispose();
  if (Number.isNaN(calls.sink)) console.log(''); // keeps the reads live
  lt.dispose();
  base.dispose();
  return {
    samples,
    repeat,
    rows: rows.map(([name, ns]) => ({ name, ns_per_solve: ns, ratio_to_native: ns / native })),
    // The SIMD batch's ratios: throughput of the two-lane wasm batch over the scalar
    // wasm batch (same module, and the baseline module), its time over native scalar, native
    // batch over native scalar.
    simd_batch: {
      wasm_lanes_vs_wasm_scalar: median(t.batchScalar) / median(t.batch),
      wasm_lanes_vs_wasm_scalar_in_place: median(t.inPlaceScalar) / median(t.inPlace),
      wasm_lanes_vs_wasm_baseline: median(t.batchBase) / median(t.batch),
      wasm_lanes_time_over_native_scalar: median(t.batch) / native,
      native_batch_vs_native_scalar: native / median(t.nativeBatch),
      native_isa: isa,
    },
    // What the JS path adds to the module's own one-at-a-time solve, measured in the same run.
    js_call: {
      rounds: pairedRounds,
      samples_per_pass: pairedSamples,
      module_ns: median(paired.inModule),
      into_over_module_ns: pairedOver('single'),
      into_view_over_module_ns: pairedOver('intoView'),
      into_view_sliced_over_module_ns: pairedOver('intoViewSliced'),
      objects_over_module_ns: pairedOver('objects'),
      objects_read_over_module_ns: pairedOver('objectsRead'),
      // The same figures as a difference of the medians of the main passes (above), as before.
      medians_difference: {
        into_over_module_ns: median(t.single) - median(t.inModule),
        into_view_over_module_ns: median(t.intoView) - median(t.inModule),
        objects_over_module_ns: median(t.objects) - median(t.inModule),
        objects_read_over_module_ns: median(t.objectsRead) - median(t.inModule),
      },
    },
    cold_init_ms: median(cold.map((c) => c.initMs)),
    cold_import_ms: median(cold.map((c) => c.importMs)),
  };
}

// A difference in ns with its sign (a paired estimate can come out below zero: noise).
const signed = (ns) => `${ns < 0 ? '-' : '+'}${Math.abs(ns).toFixed(0)}`;

export function printWasmBench(r) {
  console.log(`\nwasm vs native, generic, ${r.samples} samples, median of ${r.repeat} interleaved passes:`);
  for (const row of r.rows) {
    console.log(
      `  ${row.name.padEnd(62)} ${row.ns_per_solve.toFixed(1).padStart(8)} ns   ${row.ratio_to_native.toFixed(2)}x native`,
    );
  }
  const b = r.simd_batch;
  console.log(
    `  SIMD batch: wasm two-lane ${b.wasm_lanes_vs_wasm_scalar_in_place.toFixed(2)}x the wasm scalar batch in module memory, ` +
      `${b.wasm_lanes_vs_wasm_scalar.toFixed(2)}x with solveP3PBatch's copies (${b.wasm_lanes_vs_wasm_baseline.toFixed(2)}x the baseline module's), ` +
      `${b.wasm_lanes_time_over_native_scalar.toFixed(2)}x native scalar's time; native batch (${b.native_isa}) ${b.native_batch_vs_native_scalar.toFixed(2)}x native scalar`,
  );
  const j = r.js_call;
  const m = j.medians_difference;
  console.log(
    `  the JS call over the module's own solve (${j.module_ns.toFixed(1)} ns), median of ${j.rounds} rounds' differences ` +
      `(${j.samples_per_pass} solves a pass): solveP3PInto ${signed(j.into_over_module_ns)} ns ` +
      `(${signed(j.into_view_over_module_ns)} ns into lt.poseView, no copy; ${signed(j.into_view_sliced_over_module_ns)} ns so with sliced inputs), ` +
      `solveP3P ${signed(j.objects_over_module_ns)} ns (${signed(j.objects_read_over_module_ns)} ns with R and t read); ` +
      `as the difference of the medians above: ${signed(m.into_over_module_ns)}, ${signed(m.objects_over_module_ns)}, ` +
      `${signed(m.objects_read_over_module_ns)} ns`,
  );
  console.log(
    `  cold init() in a fresh Node process: ${r.cold_init_ms.toFixed(1)} ms (import of the package ${r.cold_import_ms.toFixed(1)} ms)`,
  );
}

if (process.argv[1] === fileURLToPath(import.meta.url)) {
  printWasmBench(await benchWasm());
}

// calibrateCamera's time from JS on the calibration scenario's problems:
// node scripts/calib-js-time.mjs [trials=100] [seed=1]. lambdatwist-native calib-generate writes
// each case's problems (build/native first); each is calibrated once to warm up, then timed over
// 5 calls; prints per case the median over problems of the per-problem median, in ms, for the
// SIMD and the baseline module.
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { CALIBRATION_OPTIONS } from '../dist/abi.js';
import { init } from '../dist/index.js';
import { nativeTool } from './build-native.mjs';

const trials = Number(process.argv[2] ?? 100);
const seed = Number(process.argv[3] ?? 1);
const CASES = [
  'marker, 12 views, 0.3 px',
  'marker, 12 views, 1 px',
  'chessboard, 10 views, 0.3 px',
  'chessboard, 10 views, 1 px',
];
const dir = mkdtempSync(path.join(tmpdir(), 'lambdatwist-calib-'));

// The problems of a calib-generate file: views and the true camera.
function problems(file) {
  const b = readFileSync(file);
  const v = new Float64Array(b.buffer, b.byteOffset, b.length / 8);
  const out = [];
  for (let o = 0; o < v.length; ) {
    const [width, height, count] = [v[o], v[o + 1], v[o + 2]];
    const counts = Array.from(v.subarray(o + 3, o + 3 + count));
    let p = o + 3 + count + CALIBRATION_OPTIONS.doubles;
    const total = counts.reduce((a, c) => a + c, 0);
    let q = p + 2 * total;
    const views = counts.map((n) => {
      const view = { pixels: v.slice(p, p + 2 * n), points: v.slice(q, q + 3 * n) };
      p += 2 * n;
      q += 3 * n;
      return view;
    });
    out.push({ width, height, views });
    o = q + 9;
  }
  return out;
}

const median = (a) => [...a].sort((x, y) => x - y)[Math.floor((a.length - 1) / 2)];
for (const simd of [true, false]) {
  const lt = await init({ simd });
  for (let k = 0; k < 4; ++k) {
    const file = path.join(dir, `case${k}.bin`);
    execFileSync(nativeTool, [
      'calib-generate',
      '--case',
      String(k),
      '--trials',
      String(trials),
      '--seed',
      String(seed),
      '--output',
      file,
    ]);
    const per = [];
    for (const p of problems(file)) {
      const image = { width: p.width, height: p.height };
      lt.calibrateCamera(p.views, image);
      const times = [];
      for (let r = 0; r < 5; ++r) {
        const t0 = performance.now();
        lt.calibrateCamera(p.views, image);
        times.push(performance.now() - t0);
      }
      per.push(median(times));
    }
    console.log(
      `${simd ? 'SIMD' : 'baseline'} module, ${CASES[k]}: median ${median(per).toFixed(3)} ms per calibration (${per.length} problems)`,
    );
  }
  lt.dispose();
}

// What the bench scenarios' wrappers (marker-scenario.ts, track-scenario.ts, pnp-scenario.ts,
// calib-scenario.ts) share: an instance of the evaluation module of their own, the scenario's
// constants copied out of it (a camera and noise levels among them), the checks of generate()'s
// arguments, generated data copied out, the records of an estimator's output, and the scorers'
// calls: their inputs copied in, their JSON reports and per-trial values copied out.
import { describe, LambdaTwistError } from '../errors.js';
import { cachedModule, loadModule, ModuleMemory } from '../loader.js';
import { EVAL_REQUIRED, evalWasmUrl, type EvalExports } from './evaluation.js';

/** The evaluation module, compiled once (shared with initEval()), in an instance of its own. */
export async function scenarioModule<E extends EvalExports>(
  required: readonly string[],
  what: string,
): Promise<ModuleMemory<E>> {
  const { exports, grown } = await loadModule<E>(
    await cachedModule(evalWasmUrl()),
    [...EVAL_REQUIRED, ...required],
    'lambdatwist evaluation module',
  );
  return new ModuleMemory<E>(exports, grown, what);
}

/**
 * scenarioModule for a scenario with constants: the values its export `constants` (lt_*_scenario)
 * writes (it returns how many, at most `layout.doubles`), copied out.
 */
export async function scenarioWithConstants<E extends EvalExports>(
  what: string,
  constants: keyof E & string,
  layout: { doubles: number },
): Promise<{ m: ModuleMemory<E>; w: E; v: Float64Array }> {
  const m = await scenarioModule<E>([constants], what);
  const tmp = m.alloc(8 * layout.doubles);
  const count = (m.wasm[constants] as (out: number) => number)(tmp);
  m.live();
  const v = m.f64.slice(tmp / 8, tmp / 8 + count);
  m.wasm.lt_free(tmp);
  return { m, w: m.wasm, v };
}

/**
 * A scorer's inputs: two Float64Arrays, `whole` (how many items the first holds) an integer and
 * the second `length` long; else WRONG_LENGTH, `message()` saying what they hold.
 */
export function checkScoreInputs(
  items: unknown,
  estimates: unknown,
  whole: number,
  length: number,
  message: () => string,
): void {
  if (
    !(items instanceof Float64Array) ||
    !(estimates instanceof Float64Array) ||
    !Number.isInteger(whole) ||
    estimates.length !== length
  )
    throw new LambdaTwistError('WRONG_LENGTH', message());
}

/** A bench scenario's pinhole camera (px) and image size. */
export interface ScenarioCamera {
  fx: number;
  fy: number;
  cx: number;
  cy: number;
  width: number;
  height: number;
}

/** Where a square-marker scenario's constants hold its camera, marker side and noise levels. */
type MarkerLayout = Record<keyof ScenarioCamera | 'marker_size' | 'sigma_count' | 'sigmas' | 'doubles', number>;

/**
 * A square-marker scenario (marker_scenario, track_scenario) in a module of its own: its
 * constants `v` (layout `at`, written by lt_<name>_scenario); `base`, what such scenarios have
 * alike (the camera, the noise levels in px, the marker's side, dispose()); and `generator`, its
 * generate() for `perItem` float64 per item written by lt_<name>_generate (a SigmaGenerate).
 */
export async function markerScenarioModule<E extends EvalExports>(what: string, name: string, at: MarkerLayout) {
  const { m, w, v } = await scenarioWithConstants<E>(what, `lt_${name}_scenario` as keyof E & string, at);
  const fill = (w as unknown as Record<string, SigmaGenerate>)[`lt_${name}_generate`];
  const base = {
    camera: { fx: v[at.fx], fy: v[at.fy], cx: v[at.cx], cy: v[at.cy], width: v[at.width], height: v[at.height] },
    sigmas: [...v.subarray(at.sigmas, at.sigmas + v[at.sigma_count])],
    size: v[at.marker_size],
    dispose() {
      m.disposed = true;
    },
  };
  const generator = (items: string, perItem: number) => sigmaGenerator(m, items, perItem, fill);
  return { m, w, v, base, generator };
}

/** A sigma scenario's lt_*_generate export: items first .. first + count - 1 at noise sigma, written at out. */
export type SigmaGenerate = (
  seedLo: number,
  seedHi: number,
  sigma: number,
  first: number,
  count: number,
  out: number,
) => number;

/**
 * A scenario's generate(seed, sigma, first, count): its arguments checked, then `perItem` float64
 * per item that `fill` (the module's lt_*_generate) writes, copied out.
 */
function sigmaGenerator(
  m: ModuleMemory<EvalExports>,
  items: string,
  perItem: number,
  fill: SigmaGenerate,
): (seed: number, sigma: number, first: number, count: number) => Float64Array {
  return (seed, sigma, first, count) => {
    m.live();
    checkGenerate(seed, sigma, first, count, items);
    return generated(m, seed, count * perItem, (lo, hi, out) => fill(lo, hi, sigma, first, count, out));
  };
}

/** generate()'s arguments: seed, first and count non-negative integers, sigma finite and >= 0, first + count <= 2^32. */
export function checkGenerate(seed: number, sigma: number, first: number, count: number, items: string): void {
  const check = (value: number, what: string) => {
    if (!Number.isSafeInteger(value) || value < 0)
      throw new LambdaTwistError('INVALID_ARGUMENT', `${what} must be a non-negative integer, got ${describe(value)}`);
  };
  check(seed, 'seed');
  check(first, 'first');
  check(count, 'count');
  if (typeof sigma !== 'number' || !(sigma >= 0) || !Number.isFinite(sigma)) {
    throw new LambdaTwistError('INVALID_ARGUMENT', `sigma must be a finite number >= 0, got ${describe(sigma)}`);
  }
  if (first + count > 2 ** 32) throw new LambdaTwistError('INVALID_ARGUMENT', `${items} indices must stay below 2^32`);
}

/** `doubles` float64 that `fill(seedLo, seedHi, out)` writes at out, copied out. */
export function generated(
  m: ModuleMemory<EvalExports>,
  seed: number,
  doubles: number,
  fill: (seedLo: number, seedHi: number, out: number) => void,
): Float64Array {
  const p = m.alloc(Math.max(8, 8 * doubles));
  try {
    fill(seed % 2 ** 32, Math.floor(seed / 2 ** 32), p);
    m.live();
    return m.f64.slice(p / 8, p / 8 + doubles);
  } finally {
    m.wasm.lt_free(p);
  }
}

/** The JSON report a scorer wrote at out: `length` bytes, cut to a buffer of `cap` with its NUL. */
export function reportAt<T>(m: ModuleMemory<EvalExports>, out: number, length: number, cap: number): T {
  return JSON.parse(new TextDecoder().decode(m.u8.subarray(out, out + Math.min(length, cap - 1)))) as T;
}

// Bytes for a scorer's JSON report, its NUL included.
const REPORT_CAP = 4096;

/**
 * A scorer's call in the module: `inputs` copied in one after the other, room for `perTrial`
 * float64 after them and a report of up to REPORT_CAP bytes after those; `score(at, per, out,
 * cap)` (`at`: the inputs' addresses) writes them and returns the report's length. The report,
 * parsed, and the per-trial values, copied out.
 */
export function scoreInModule<T>(
  m: ModuleMemory<EvalExports>,
  inputs: readonly Float64Array[],
  perTrial: number,
  score: (at: number[], per: number, out: number, cap: number) => number,
): { report: T; perTrial: Float64Array } {
  const doubles = inputs.reduce((sum, a) => sum + a.length, 0);
  const p = m.alloc(8 * (doubles + perTrial) + REPORT_CAP);
  try {
    const at: number[] = [];
    let next = p;
    for (const a of inputs) {
      m.f64.set(a, next / 8);
      at.push(next);
      next += 8 * a.length;
    }
    const out = next + 8 * perTrial;
    const len = score(at, next, out, REPORT_CAP);
    m.live();
    return { report: reportAt<T>(m, out, len, REPORT_CAP), perTrial: m.f64.slice(next / 8, next / 8 + perTrial) };
  } finally {
    m.wasm.lt_free(p);
  }
}

/** Record k of `doubles` float64 in out, zeroed: the view to write it through. */
export function clearedRecord(out: Float64Array, k: number, doubles: number): Float64Array {
  const record = out.subarray(k * doubles, (k + 1) * doubles);
  record.fill(0);
  return record;
}

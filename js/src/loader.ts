// Fetches, compiles and instantiates the standalone wasm modules (no emscripten glue), and the
// views and allocation over their memory that the solver and the evaluation API share.
import { LambdaTwistError } from './errors.js';

/** Where the module comes from: a URL or path, bytes, a compiled module, or a fetch Response. */
export type WasmSource = string | URL | ArrayBuffer | ArrayBufferView | WebAssembly.Module | Response;

/** What both modules export: memory, allocation and the pose layout's size. */
export interface ModuleExports {
  memory: WebAssembly.Memory;
  _initialize(): void;
  lt_alloc(bytes: number): number;
  lt_free(ptr: number): void;
  lt_pose_doubles(): number;
}

/** The production module's exports (wasm/build.mjs MODULES.production). */
export interface WasmExports extends ModuleExports {
  lt_p3p(problem: number, poses: number): number;
  lt_p3p_batch(bearings: number, points: number, n: number, poses: number, counts: number, status: number): number;
  lt_p3p_batch_scalar(
    bearings: number,
    points: number,
    n: number,
    poses: number,
    counts: number,
    status: number,
  ): number;
  lt_estimate_absolute_pose(
    points2d: number,
    points3d: number,
    n: number,
    camera: number,
    options: number,
    pose: number,
    inliers: number,
    stats: number,
  ): number;
  lt_estimate_absolute_pose_bearings(
    bearings: number,
    points3d: number,
    n: number,
    options: number,
    pose: number,
    inliers: number,
    stats: number,
  ): number;
  lt_refine_pose(
    points2d: number,
    points3d: number,
    n: number,
    camera: number,
    options: number,
    initial: number,
    pose: number,
    inliers: number,
    stats: number,
  ): number;
  lt_solve_p4p(points2d: number, points3d: number, camera: number, pose: number): number;
  // The planar four-point calls: each writes count (0..2) poses of 20 doubles (the 19-double pose,
  // then its rms error) and returns count | status << 4 (status: the PnPStatus).
  lt_solve_square_marker(corners: number, size: number, camera: number, poses: number): number;
  lt_solve_planar_p4p(points2d: number, points3d: number, camera: number, poses: number): number;
  // The marker tracker (wasm/tracker_wasm.cpp): options in the marker_tracker_options layout; a
  // handle (0: the options failed the check, or no memory); update returns the PnPStatus and
  // writes a marker_track_result on ok (corners 0: no corners this frame).
  lt_marker_tracker_check(options: number): number;
  lt_marker_tracker_new(options: number): number;
  lt_marker_tracker_update(tracker: number, corners: number, timeMs: number, result: number): number;
  lt_marker_tracker_reset(tracker: number): void;
  lt_marker_tracker_delete(tracker: number): void;
  // calibrate_camera (wasm/calibration_wasm.cpp): views' pixels and points one after another,
  // int32 counts; writes a calibration_result and one calibration_view per view; returns the
  // CalibrationStatus.
  lt_calibrate_camera(
    pixels: number,
    points: number,
    counts: number,
    views: number,
    width: number,
    height: number,
    options: number,
    result: number,
    viewResults: number,
  ): number;
}

/** Exports that identify the production module (loadModule's default check). */
export const PRODUCTION_REQUIRED = ['lt_p3p', 'lt_p3p_batch', 'lt_estimate_absolute_pose'] as const;

// (module (func (result v128) v128.const i64x2 0 0)): validates only where SIMD is supported.
const SIMD_PROBE = new Uint8Array([
  0, 97, 115, 109, 1, 0, 0, 0, 1, 5, 1, 96, 0, 1, 123, 3, 2, 1, 0, 10, 22, 1, 20, 0, 253, 12, 0, 0, 0, 0, 0, 0, 0, 0, 0,
  0, 0, 0, 0, 0, 0, 0, 11,
]);

/** Whether this engine runs wasm SIMD (probed once with WebAssembly.validate). */
export function simdSupported(): boolean {
  try {
    return WebAssembly.validate(SIMD_PROBE);
  } catch {
    return false;
  }
}

export function defaultWasmUrl(simd: boolean): URL {
  // Two literal URLs, so that bundlers that follow new URL(…, import.meta.url) (Vite, webpack,
  // Rollup with a plugin) emit both files and rewrite the URLs to them. esbuild does not: there
  // the app copies both files next to its bundle (docs/bundlers.md).
  return simd
    ? new URL('./lambdatwist-simd.wasm', import.meta.url)
    : new URL('./lambdatwist-baseline.wasm', import.meta.url);
}

const isNode = typeof process !== 'undefined' && typeof process.versions?.node === 'string';

// Node only: compile() reads file: URLs with it, and browsers never call it.
async function readFileUrl(url: URL): Promise<Uint8Array<ArrayBuffer>> {
  // process.getBuiltinModule (Node >= 20.16) is synchronous and cheap; older Node imports
  // node:fs. The specifier is a variable, not the literal 'node:fs' (which fails esbuild's
  // browser builds), so that no bundler resolves a Node module for the browser; the comments
  // tell webpack (webpackIgnore: else it makes a context module of the directory and warns)
  // and Vite (@vite-ignore) to leave the import as it is.
  type Fs = typeof import('node:fs');
  const getBuiltin = (process as unknown as { getBuiltinModule?: (id: string) => unknown }).getBuiltinModule;
  const fsName = 'node:fs';
  const fs = (
    getBuiltin ? getBuiltin(fsName) : await import(/* webpackIgnore: true */ /* @vite-ignore */ fsName)
  ) as Fs;
  return new Uint8Array(fs.readFileSync(url));
}

// A fetch Response, recognised without touching the global Response (which makes Node load its
// fetch implementation).
function isResponse(v: unknown): v is Response {
  return (
    typeof v === 'object' &&
    v !== null &&
    typeof (v as Response).arrayBuffer === 'function' &&
    typeof (v as Response).headers === 'object'
  );
}

async function compile(source: WasmSource): Promise<WebAssembly.Module> {
  if (source instanceof WebAssembly.Module) return source;
  if (source instanceof ArrayBuffer) return WebAssembly.compile(source);
  if (ArrayBuffer.isView(source)) {
    return WebAssembly.compile(new Uint8Array(source.buffer, source.byteOffset, source.byteLength).slice());
  }
  if (isResponse(source)) {
    if (
      typeof WebAssembly.compileStreaming === 'function' &&
      source.headers.get('content-type')?.startsWith('application/wasm')
    ) {
      return WebAssembly.compileStreaming(source);
    }
    return WebAssembly.compile(await source.arrayBuffer());
  }
  const url =
    source instanceof URL
      ? source
      : new URL(source as string, isNode ? `file://${process.cwd()}/` : globalThis.location?.href);
  if (url.protocol === 'file:' && isNode) return WebAssembly.compile(await readFileUrl(url));
  const response = await fetch(url);
  if (!response.ok) throw new Error(`fetch ${url.href}: HTTP ${response.status}`);
  return compile(response);
}

export interface LoadedModule<T extends ModuleExports = WasmExports> {
  exports: T;
  /** Set to true by the module whenever its memory grows (views must be remade). */
  grown: { value: boolean };
}

export async function compileModule(source: WasmSource): Promise<WebAssembly.Module> {
  try {
    return await compile(source);
  } catch (e) {
    throw new LambdaTwistError('WASM_LOAD_FAILED', `cannot load the wasm module: ${(e as Error).message}`);
  }
}

const moduleCache = new Map<string, Promise<WebAssembly.Module>>();

/** The packaged production module (defaultWasmUrl), compiled once; each caller still gets its own instance and memory. */
export function defaultModule(simd: boolean): Promise<WebAssembly.Module> {
  return cachedModule(defaultWasmUrl(simd));
}

/** The module at `url`, compiled once per URL. */
export function cachedModule(url: URL): Promise<WebAssembly.Module> {
  const key = url.href;
  let compiled = moduleCache.get(key);
  if (!compiled) {
    compiled = compileModule(url);
    moduleCache.set(key, compiled);
    compiled.catch(() => moduleCache.delete(key));
  }
  return compiled;
}

/**
 * Instantiates a module and checks that it is the expected one: it must export `required` (by
 * default the production module's calls) besides memory and allocation.
 */
export async function loadModule<T extends ModuleExports = WasmExports>(
  source: WasmSource,
  required: readonly string[] = PRODUCTION_REQUIRED,
  what = 'lambdatwist module',
): Promise<LoadedModule<T>> {
  const module = await compileModule(source);
  const grown = { value: false };
  const imports: WebAssembly.Imports = {
    env: {
      emscripten_notify_memory_growth: () => {
        grown.value = true;
      },
    },
    // Only reached if the C++ runtime aborts (e.g. out of memory): surface it as an error.
    wasi_snapshot_preview1: {
      proc_exit: (code: number) => {
        throw new LambdaTwistError('WASM_LOAD_FAILED', `the wasm module aborted (exit ${code})`);
      },
    },
  };
  let instance: WebAssembly.Instance;
  try {
    instance = await WebAssembly.instantiate(module, imports);
  } catch (e) {
    throw new LambdaTwistError('WASM_LOAD_FAILED', `cannot instantiate the wasm module: ${(e as Error).message}`);
  }
  const exports = instance.exports as unknown as T;
  // Any valid module instantiates with these imports; only ours has these exports.
  for (const name of ['memory', '_initialize', 'lt_alloc', 'lt_free', 'lt_pose_doubles', ...required]) {
    if (!(name in exports))
      throw new LambdaTwistError('WASM_LOAD_FAILED', `the wasm module has no export ${name}: not a ${what}`);
  }
  exports._initialize();
  return { exports, grown };
}

// The module's memory is at most 2 GB: a larger request cannot succeed, and above 4 GB it would
// wrap around as lt_alloc's uint32 argument and allocate a wrong, small block.
const MAX_ALLOC_BYTES = 2 ** 31 - 1;

export function wasmAlloc(wasm: ModuleExports, bytes: number): number {
  const p = bytes <= MAX_ALLOC_BYTES ? wasm.lt_alloc(bytes) : 0;
  if (p === 0) throw new LambdaTwistError('INVALID_ARGUMENT', `out of wasm memory allocating ${bytes} bytes`);
  return p;
}

/**
 * An instance's memory: typed-array views, remade after the memory grows (which detaches the old
 * buffer), and allocation. After dispose, live() throws NOT_INITIALIZED ("this <what> was disposed").
 */
export class ModuleMemory<T extends ModuleExports = WasmExports> {
  readonly wasm: T;
  f64!: Float64Array;
  u8!: Uint8Array;
  disposed = false;
  protected readonly grown: { value: boolean };
  private readonly what: string;

  constructor(wasm: T, grown: { value: boolean }, what: string) {
    this.wasm = wasm;
    this.grown = grown;
    this.what = what;
    this.views();
  }

  alloc(bytes: number): number {
    const p = wasmAlloc(this.wasm, bytes);
    this.views();
    return p;
  }

  protected views(): void {
    this.f64 = new Float64Array(this.wasm.memory.buffer);
    this.u8 = new Uint8Array(this.wasm.memory.buffer);
    this.grown.value = false;
  }

  // The module reports every growth of its memory (emscripten_notify_memory_growth).
  live(): void {
    if (this.disposed) throw new LambdaTwistError('NOT_INITIALIZED', `this ${this.what} was disposed`);
    if (this.grown.value) this.views();
  }
}

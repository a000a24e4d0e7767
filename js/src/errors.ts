/** Why a lambdatwist call failed. */
export type LambdaTwistErrorCode =
  /** An array has the wrong length (bearings, points, batch buffers, dataset bytes). */
  | 'WRONG_LENGTH'
  /** A NaN or an infinity in the input. */
  | 'NON_FINITE'
  /**
   * Degenerate geometry: from solveP3P only with `init({ degenerate: 'throw' })` (by default an
   * empty result); from the robust calls always (3D points identical or collinear, zero bearing).
   */
  | 'DEGENERATE'
  /** The solver was disposed. */
  | 'NOT_INITIALIZED'
  /** An argument of the wrong type or out of range (intrinsics, dataset name, sample count). */
  | 'INVALID_ARGUMENT'
  /** Fewer than 4 correspondences for a pose from many points. */
  | 'TOO_FEW_POINTS'
  /** Camera intrinsics not usable (fx, fy not finite and > 0, a non-finite coefficient). */
  | 'INVALID_CAMERA'
  /** Robust estimation found no pose with 4 or more inliers. */
  | 'NO_MODEL'
  /**
   * A marker tracker's update at a time not greater than the previous frame's (equal, earlier,
   * or after the tracker was given frames at a later time); the tracker is as before the call.
   */
  | 'TIME_NOT_INCREASING'
  /** The wasm module could not be fetched, compiled or instantiated. */
  | 'WASM_LOAD_FAILED';

export class LambdaTwistError extends Error {
  readonly code: LambdaTwistErrorCode;
  constructor(code: LambdaTwistErrorCode, message: string) {
    super(`${code}: ${message}`);
    this.name = 'LambdaTwistError';
    this.code = code;
  }
}

/** The error each value of one of the core's status enums is thrown as, by the value's name. */
export type StatusErrors<Name extends string> = Readonly<Record<Name, readonly [LambdaTwistErrorCode, string]>>;

/**
 * The code and message of the core's status value `status`: its entry in `table` by its name in
 * `names` (the enum's names by value); INVALID_ARGUMENT for a value the enum has no name for.
 */
export function statusEntry<Name extends string>(
  names: readonly Name[],
  table: StatusErrors<Name>,
  status: number,
): readonly [LambdaTwistErrorCode, string] {
  const name = names[status];
  return name ? table[name] : (['INVALID_ARGUMENT', `status ${status}`] as const);
}

/** The LambdaTwistError that statusEntry describes. */
export function statusError<Name extends string>(
  names: readonly Name[],
  table: StatusErrors<Name>,
  status: number,
): LambdaTwistError {
  const [code, message] = statusEntry(names, table, status);
  return new LambdaTwistError(code, message);
}

/** A short description of a value for an error message; never throws (symbols, prototype-less objects). */
export function describe(v: unknown): string {
  if (typeof v === 'string') return `'${v.length > 40 ? `${v.slice(0, 40)}...` : v}'`;
  if (typeof v === 'function') return 'a function';
  if (typeof v !== 'object' || v === null) return String(v);
  const name = (v as { constructor?: { name?: unknown } }).constructor?.name;
  const length = (v as { length?: unknown }).length;
  return `${typeof name === 'string' ? `a ${name}` : 'an object'}${typeof length === 'number' ? ` of length ${length}` : ''}`;
}

/** Throws INVALID_ARGUMENT unless v is a `type` (e.g. Float64Array): wrong types are not wrong lengths. */
export function requireType(v: unknown, type: Float64ArrayConstructor | Uint8ArrayConstructor, name: string): void {
  if (!(v instanceof type))
    throw new LambdaTwistError('INVALID_ARGUMENT', `${name} must be a ${type.name}, got ${describe(v)}`);
}

// A typed array of n elements; INVALID_ARGUMENT (not a RangeError) when the engine cannot make one.
export function jsArray<T>(type: new (n: number) => T, n: number): T {
  try {
    return new type(n);
  } catch (e) {
    throw new LambdaTwistError('INVALID_ARGUMENT', `cannot allocate ${n} values: ${(e as Error).message}`);
  }
}

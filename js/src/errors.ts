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

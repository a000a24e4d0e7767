// lambdatwist: the Lambda Twist P3P solver (Persson & Nordberg, ECCV 2018) in SIMD WebAssembly.
// Convention: lambda * y = R * x + t (x world point, y unit bearing); R row-major; q = (w, x, y, z).
export { init, createBatchResult, POSE_DOUBLES, POSE_R, POSE_T, POSE_Q, POSE_CENTER, P3P_STATUS } from './solver.js';
export type {
  LambdaTwist, InitOptions, Pose, P3PStatus, Intrinsics, Points2, Points3, Batch, BatchOptions, BatchResult, AccuracyReport,
  SampleStream, AccuracyRun,
} from './solver.js';
export type { Camera, RansacOptions, RansacResult, RobustLoss } from './robust-types.js';
export { LambdaTwistError } from './errors.js';
export type { LambdaTwistErrorCode } from './errors.js';
export { simdSupported } from './loader.js';
export type { WasmSource } from './loader.js';
export { DATASETS, SAMPLE_DOUBLES, SAMPLE_BYTES, samplesToBytes, bytesToSamples, samplesToProblems } from './eval/dataset.js';
export type { DatasetName } from './eval/dataset.js';

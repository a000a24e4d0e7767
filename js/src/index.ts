// lambdatwist: the Lambda Twist P3P solver (Persson & Nordberg, ECCV 2018) in SIMD WebAssembly.
// Convention: lambda * y = R * x + t (x world point, y unit bearing); R row-major; q = (w, x, y, z).
// Only what an app calls: the evaluation code (datasets, scorers) is in 'lambdatwist/eval'.
export { init, createBatchResult, POSE_DOUBLES, POSE_R, POSE_T, POSE_Q, POSE_CENTER, P3P_STATUS } from './solver.js';
export type {
  LambdaTwist,
  InitOptions,
  Pose,
  PoseInput,
  P3PStatus,
  Intrinsics,
  Points3,
  Points2,
  Batch,
  BatchOptions,
  BatchResult,
} from './solver.js';
export type {
  Camera,
  MarkerCorners,
  MarkerPose,
  MarkerTracker,
  MarkerTrackerOptions,
  MarkerTrackResult,
  RansacOptions,
  RansacResult,
  RobustLoss,
} from './robust-types.js';
export { markerViews } from './calibration.js';
export type {
  CalibrationOptions,
  CalibrationResult,
  CalibrationView,
  CalibrationViewResult,
  DistortionModel,
  FullCamera,
} from './calibration-types.js';
export { LambdaTwistError } from './errors.js';
export type { LambdaTwistErrorCode } from './errors.js';
export { simdSupported } from './loader.js';
export type { WasmSource } from './loader.js';

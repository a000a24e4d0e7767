// lambdatwist/eval: what the benchmark, the CLI and the tests use beside the solver (the core's
// dataset generator, the Table 1 scorer, the PnP, square-marker, marker-tracking and calibration
// bench scenarios), in a wasm module of its own.
// An app that only solves imports 'lambdatwist' and never loads this.
export { initEval, evalWasmUrl } from './evaluation.js';
export type { Evaluation, EvalOptions, AccuracyReport, AccuracyRun, SampleStream } from './evaluation.js';
export {
  DATASETS,
  SAMPLE_DOUBLES,
  SAMPLE_BYTES,
  samplesToBytes,
  bytesToSamples,
  samplesToProblems,
} from './dataset.js';
export type { DatasetName } from './dataset.js';
// The scenarios' record layouts (wasm/abi.json): each field's offset in float64, and `doubles`,
// the record's size. MARKER_TRIAL: R (9, row-major), t (3), corner pixels (8). MARKER_RESULT: pose
// count, R0 (9), t0 (3), R1 (9), t1 (3), µs per call. MARKER_SCORE: MarkerScores.perTrial's values
// per trial. TRACK_FRAME: time (ms), corners present (0 or 1), R (9), t (3), corners (8).
// TRACK_ESTIMATE: has a pose (0 or 1), R (9, row-major), µs. CALIB_ESTIMATE: ok (0 or 1), camera
// (9), ms per call, the focal's stated deviation. CALIB_SCORE: focal error, ray error (px), failed,
// within 2 sd (0 or 1).
export {
  MARKER_TRIAL,
  MARKER_RESULT,
  MARKER_SCORE,
  TRACK_FRAME,
  TRACK_ESTIMATE,
  CALIB_ESTIMATE,
  CALIB_SCORE,
} from '../abi.js';
export { createPnpScenario, trialView, writeEstimate } from './pnp-scenario.js';
export type { PnpCase, PnpReport, PnpCamera, PnpTrialView, PnpScenario } from './pnp-scenario.js';
export {
  createMarkerScenario,
  markerTrialView,
  writeMarkerResult,
} from './marker-scenario.js';
export type { MarkerScenario, MarkerReport, MarkerScores } from './marker-scenario.js';
export {
  createTrackScenario,
  trackFrameView,
  writeTrackEstimate,
} from './track-scenario.js';
export type { TrackScenario, TrackReport, TrackFrameView } from './track-scenario.js';
export {
  createCalibScenario,
  calibProblemView,
  writeCalibEstimate,
} from './calib-scenario.js';
export type {
  CalibScenario,
  CalibCase,
  CalibReport,
  CalibScores,
  CalibProblemView,
  CalibTarget,
} from './calib-scenario.js';

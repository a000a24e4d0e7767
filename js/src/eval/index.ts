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
export { createPnpScenario, trialView, writeEstimate } from './pnp-scenario.js';
export type { PnpCase, PnpReport, PnpCamera, PnpTrialView, PnpScenario } from './pnp-scenario.js';
export {
  createMarkerScenario,
  markerTrialView,
  writeMarkerResult,
  MARKER_TRIAL_DOUBLES,
  MARKER_RESULT_DOUBLES,
  MARKER_SCORE_VALUES,
} from './marker-scenario.js';
export type { MarkerScenario, MarkerReport, MarkerScores } from './marker-scenario.js';
export {
  createTrackScenario,
  trackFrameView,
  writeTrackEstimate,
  TRACK_FRAME_DOUBLES,
  TRACK_ESTIMATE_DOUBLES,
} from './track-scenario.js';
export type { TrackScenario, TrackReport, TrackFrameView } from './track-scenario.js';
export {
  createCalibScenario,
  calibProblemView,
  writeCalibEstimate,
  CALIB_ESTIMATE_DOUBLES,
  CALIB_SCORE_VALUES,
} from './calib-scenario.js';
export type {
  CalibScenario,
  CalibCase,
  CalibReport,
  CalibScores,
  CalibProblemView,
  CalibTarget,
} from './calib-scenario.js';

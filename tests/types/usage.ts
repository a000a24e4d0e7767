// Compiled with tsc --noEmit against the shipped .d.ts: the API's types say what the docs say,
// and misuse does not type-check (each @ts-expect-error must be an error, or tsc fails).
import {
  init,
  createBatchResult,
  LambdaTwistError,
  POSE_DOUBLES,
  type LambdaTwist,
  type Pose,
  type BatchResult,
  type LambdaTwistErrorCode,
  type P3PStatus,
  type BatchOptions,
  type Camera,
  type RansacOptions,
  type RansacResult,
  type MarkerPose,
  type MarkerCorners,
  type MarkerTracker,
  type MarkerTrackerOptions,
  type MarkerTrackResult,
  markerViews,
  type CalibrationResult,
  type CalibrationView,
  type DistortionModel,
} from 'lambdatwist';
import { initEval, type AccuracyReport, type DatasetName, type Evaluation } from 'lambdatwist/eval';

async function main(): Promise<void> {
  const lt: LambdaTwist = await init({ simd: 'auto', degenerate: 'empty' });
  const ev: Evaluation = await initEval();
  const poses: Pose[] = lt.solveP3P(
    [
      [0, 0, 5],
      [1, 0, 6],
      [0, 1, 4],
    ],
    new Float64Array(9),
  );
  const r: number[] = poses[0].R;
  const q: number[] = poses[0].q;
  lt.refinePose(
    new Float64Array(8),
    new Float64Array(12),
    { fx: 1, fy: 1, cx: 0, cy: 0 },
    { R: new Float64Array(9), t: [0, 0, 1] },
  );
  const s: P3PStatus = lt.lastStatus;
  lt.solveP3P(
    [
      [10, 20],
      [30, 40],
      [50, 60],
    ],
    [
      [0, 0, 5],
      [1, 0, 6],
      [0, 1, 4],
    ],
    { fx: 800, fy: 800, cx: 320, cy: 240 },
  );
  const out: BatchResult = lt.solveP3PBatch(new Float64Array(9), new Float64Array(9), createBatchResult(1));
  const counts: Uint8Array = out.counts;
  const batchOpts: BatchOptions = { scalar: true };
  lt.solveP3PBatch(new Float64Array(9), new Float64Array(9), out, batchOpts);
  const batch = lt.createBatch(2);
  const total: number = lt.solveBatch(batch, 2, { scalar: false });
  const n: number = lt.solveP3PInto(new Float64Array(9), new Float64Array(9), new Float64Array(4 * POSE_DOUBLES));
  const d: DatasetName = 'near-degenerate';
  const report: AccuracyReport = ev.accuracy(ev.generate(d, 10, 1n), lt);
  const p999: number | null = report.error_percentiles['p99.9'];
  try {
    lt.dispose();
  } catch (e) {
    if (e instanceof LambdaTwistError) {
      const code: LambdaTwistErrorCode = e.code;
      void code;
    }
  }
  // @ts-expect-error: simd takes a boolean or 'auto'
  await init({ simd: 'yes' });
  // @ts-expect-error: unknown dataset names are rejected
  ev.generate('random', 10, 1);
  // @ts-expect-error: the evaluation calls are not on the solver an app gets
  lt.generate('generic', 10, 1);
  // @ts-expect-error: accuracy needs the solver to score
  ev.accuracy(new Float64Array(30));
  // @ts-expect-error: batches take Float64Arrays
  lt.solveP3PBatch([1, 2, 3], [1, 2, 3]);
  // @ts-expect-error: the batch option is a boolean
  lt.solveBatch(batch, 2, { scalar: 'yes' });
  // biome-ignore format: the directive below must sit on the line before the call
  // @ts-expect-error: intrinsics need fx, fy, cx, cy
  lt.solveP3P([[1, 2], [3, 4], [5, 6]], [[0, 0, 5], [1, 0, 6], [0, 1, 4]], { f: 800 });
  // @ts-expect-error: poses are read-only facts, not strings
  const wrong: string = poses[0].t;
  // The robust estimator.
  const camera: Camera = { fx: 500, fy: 500, cx: 320, cy: 240, k1: -0.1 };
  const opts: RansacOptions = {
    threshold: 4,
    confidence: 0.999,
    minIterations: 0,
    maxIterations: 100,
    seed: 3,
    loss: 'huber',
    refine: true,
  };
  const rr: RansacResult = lt.estimateAbsolutePose(new Float64Array(8), new Float64Array(12), camera, opts);
  const mask: Uint8Array = rr.inliers;
  const refined: RansacResult = lt.refinePose(new Float64Array(8), new Float64Array(12), camera, rr.pose);
  const marker: Pose = lt.solveP4P(new Float64Array(8), new Float64Array(12), camera);
  const code: LambdaTwistErrorCode = 'NO_MODEL';
  // @ts-expect-error: unknown losses are rejected
  lt.estimateAbsolutePose(new Float64Array(8), new Float64Array(12), camera, { loss: 'l1' });
  // @ts-expect-error: the camera needs cx and cy
  lt.solveP4P(new Float64Array(8), new Float64Array(12), { fx: 1, fy: 1 });
  // Square markers: 8 numbers or four [u, v] pairs; MarkerPose is a Pose with rmsError.
  const squares: MarkerPose[] = lt.solveSquareMarker(new Float64Array(8), 0.1, camera);
  const best: Pose = squares[0];
  const ratio: number = squares.length === 2 ? squares[1].rmsError / squares[0].rmsError : Infinity;
  lt.solveSquareMarker([10, 20, 30, 20, 30, 40, 10, 40], 0.1, camera);
  const corners: MarkerCorners = [
    [10, 20],
    [30, 20],
    [30, 40],
    [10, 40],
  ];
  lt.solveSquareMarker(corners, 0.1, { fx: 800, fy: 800, cx: 320, cy: 240 });
  const planar: MarkerPose[] = lt.solvePlanarP4P(new Float64Array(8), new Float64Array(12), camera);
  const err: number = planar[0].rmsError;
  // biome-ignore format: the directive below must sit on the line before the call
  // @ts-expect-error: three corners are not a marker
  lt.solveSquareMarker([[10, 20], [30, 20], [30, 40]], 0.1, camera);
  // @ts-expect-error: a plain Pose has no rmsError
  const notMarker: MarkerPose = lt.solveP4P(new Float64Array(8), new Float64Array(12), camera);
  // The marker tracker: options with the tuning optional, corners or null per frame.
  const trackerOptions: MarkerTrackerOptions = { size: 0.1, camera, switchPenalty: 4, maxGapMs: 300 };
  const tracker: MarkerTracker = lt.createMarkerTracker(trackerOptions);
  const frame: MarkerTrackResult = tracker.update(corners, 33.3);
  const lost: MarkerTrackResult = tracker.update(null, 66.6);
  const drawn: Pose | null = frame.smoothed;
  const chosen: MarkerPose | null = frame.pose;
  const probability: number = frame.branchProbability;
  const spin: [number, number, number] = lost.angularVelocity;
  const why: LambdaTwistErrorCode | null = frame.frameStatus;
  const late: LambdaTwistErrorCode = 'TIME_NOT_INCREASING';
  tracker.reset();
  tracker.dispose();
  // @ts-expect-error: the tracker needs the marker's size
  lt.createMarkerTracker({ camera });
  // @ts-expect-error: the time is a number (ms)
  tracker.update(corners, '33');
  // @ts-expect-error: no corners is null, not an omitted argument
  tracker.update();
  // @ts-expect-error: frame.pose may be null
  const sure: MarkerPose = frame.pose;
  void [r, q, s, counts, n, p999, wrong, mask, refined, marker, code, total, best, ratio, err, notMarker];
  // Camera calibration: views of a planar target; the camera it returns is a Camera.
  const calibViews: CalibrationView[] = markerViews([corners, new Float64Array(8)], 0.1);
  calibViews.push({ pixels: new Float64Array(108), points: new Float64Array(162) });
  const calib: CalibrationResult = lt.calibrateCamera(calibViews, { width: 1280, height: 720 }, { distortion: 'k1' });
  const usable: Camera = calib.camera;
  const focalSd: number = calib.stddev.fx;
  const model: DistortionModel = calib.distortion;
  lt.solveSquareMarker(corners, 0.1, calib.camera);
  // @ts-expect-error: the image size is an object
  lt.calibrateCamera(calibViews, 1280, 720);
  // @ts-expect-error: no such distortion model
  lt.calibrateCamera(calibViews, { width: 1280, height: 720 }, { distortion: 'k4' });
  void [drawn, chosen, probability, spin, why, late, sure, usable, focalSd, model];
}
void main;

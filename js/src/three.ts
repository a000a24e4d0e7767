// lambdatwist/three: lambdatwist poses as three.js transforms. three is not imported: the
// functions use the objects you pass (any three.js version with Object3D.matrix).
//
// lambdatwist: lambda y = R x + t, the camera looks along +z with y down (OpenCV).
// three.js: a camera looks along its local -z with y up. So the camera's world matrix is
//   [ R^T diag(1, -1, -1) | c ],   c = -R^T t  (the camera centre).
import type { Matrix4, Object3D } from 'three';

export interface PoseLike {
  /** 3x3 row-major. */
  R: ArrayLike<number>;
  t: ArrayLike<number>;
}

/** Writes the camera-to-world matrix of a pose (three.js camera convention) into `m`. */
export function poseToMatrix4(pose: PoseLike, m: Matrix4): Matrix4 {
  const R = pose.R;
  const t = pose.t;
  const c = [0, 1, 2].map((k) => -(R[k] * t[0] + R[3 + k] * t[1] + R[6 + k] * t[2]));
  // Row r of [R^T diag(1,-1,-1) | c]: (R[0][r], -R[1][r], -R[2][r], c[r]).
  m.set(R[0], -R[3], -R[6], c[0], R[1], -R[4], -R[7], c[1], R[2], -R[5], -R[8], c[2], 0, 0, 0, 1);
  return m;
}

/** Places a three.js camera (or any Object3D without a parent transform) at the pose. */
export function applyPoseToObject3D<T extends Object3D>(pose: PoseLike, object: T): T {
  poseToMatrix4(pose, object.matrix);
  object.matrix.decompose(object.position, object.quaternion, object.scale);
  object.updateMatrixWorld(true);
  return object;
}

/**
 * The lambdatwist pose (R row-major, t; plain arrays, as a solved Pose's) of a three.js
 * camera-like Object3D's world matrix.
 */
export function object3DToPose(object: Object3D): { R: number[]; t: number[] } {
  object.updateMatrixWorld(true);
  const e = object.matrixWorld.elements; // column-major
  // World matrix columns: x axis (R row 0), -y axis (R row 1 negated), -z axis, centre.
  const R = [e[0], e[1], e[2], -e[4], -e[5], -e[6], -e[8], -e[9], -e[10]];
  const c = [e[12], e[13], e[14]];
  const t = [0, 1, 2].map((r) => -(R[3 * r] * c[0] + R[3 * r + 1] * c[1] + R[3 * r + 2] * c[2]));
  return { R, t };
}

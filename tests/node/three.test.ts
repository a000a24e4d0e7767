// lambdatwist/three: a point projected through a lambdatwist pose and through the three.js
// camera placed by the helper lands on the same pixel; the inverse gives the pose back.
import { expect, it } from 'vitest';
import * as THREE from 'three';
import { init } from '../../dist/index.js';
import { initEval } from '../../dist/eval/index.js';
import { applyPoseToObject3D, object3DToPose } from '../../dist/three.js';

it('places a three.js camera so that both projections agree, and round-trips', async () => {
  const lt = await init();
  const ev = await initEval();
  const samples = ev.generate('generic', 200, 13);
  const fov = 60;
  const f = 1 / Math.tan((fov * Math.PI) / 360); // focal length in NDC units (aspect 1)
  for (let i = 0; i < 200; ++i) {
    const R = samples.subarray(30 * i + 18, 30 * i + 27),
      t = samples.subarray(30 * i + 27, 30 * i + 30);
    const camera = new THREE.PerspectiveCamera(fov, 1, 0.01, 1000);
    applyPoseToObject3D({ R, t }, camera);
    camera.updateMatrixWorld(true);
    for (let k = 0; k < 3; ++k) {
      const x = samples.subarray(30 * i + 9 + 3 * k, 30 * i + 12 + 3 * k);
      const c = [0, 1, 2].map((r) => R[3 * r] * x[0] + R[3 * r + 1] * x[1] + R[3 * r + 2] * x[2] + t[r]);
      // lambdatwist pinhole (y down) -> NDC (y up).
      const ndc = new THREE.Vector3(x[0], x[1], x[2]).project(camera);
      expect(ndc.x).toBeCloseTo((f * c[0]) / c[2], 9);
      expect(ndc.y).toBeCloseTo((-f * c[1]) / c[2], 9);
    }
    const back = object3DToPose(camera);
    for (let v = 0; v < 9; ++v) expect(back.R[v]).toBeCloseTo(R[v], 12);
    for (let v = 0; v < 3; ++v) expect(back.t[v]).toBeCloseTo(t[v], 12);
  }
  lt.dispose();
});

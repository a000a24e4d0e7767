// The demo's "robust" mode: N world points seen by the true camera with Gaussian pixel noise,
// a fraction of them replaced by random pixels (outliers); lt.estimateAbsolutePose finds the
// pose and the inliers. Points are drawn green where the estimator calls them inliers, red
// where it calls them outliers; the estimated camera is the blue frustum.
import * as THREE from 'three';
import type { LambdaTwist, RansacResult } from 'lambdatwist';

export interface RobustSettings {
  n: number;
  outlierPct: number;
  noisePx: number;
  seed: number;
}
type K = { fx: number; fy: number; cx: number; cy: number };

// Deterministic per seed, so that a shared link shows the same cloud.
function mulberry32(seed: number): () => number {
  let s = seed >>> 0;
  return () => {
    s = (s + 0x6d2b79f5) >>> 0;
    let t = Math.imul(s ^ (s >>> 15), s | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

export interface RobustView {
  /** Makes a new cloud in front of the camera (R, t): world points, per-point noise and outlier pixels. */
  regenerate(settings: RobustSettings, R: number[], t: number[]): void;
  /** Projects the cloud with the (possibly moved) true camera and solves. */
  solve(R: number[], t: number[]): void;
  draw(ctx: CanvasRenderingContext2D): void;
  setVisible(on: boolean): void;
  /** For the legend and the browser test. */
  readonly last: RobustLast | null;
  problem(): { pixels: number[]; points: number[]; outlier: number[]; K: K };
  extent(): THREE.Box3;
}

export interface RobustLast {
  result: RansacResult | null;
  error: string;
  us: number;
  rotDeg: number;
  centreErr: number;
  recall: number;
  precision: number;
  visible: number;
}

export function createRobustView(lt: LambdaTwist, scene: THREE.Scene, estimate: THREE.Object3D, K: K): RobustView {
  const W = 2 * K.cx,
    H = 2 * K.cy;
  let world = new Float64Array(0);
  let noise = new Float64Array(0); // per point: Gaussian offset (u, v), pixels per unit sigma
  let outlierPx = new Float64Array(0); // per point: a random pixel, used if the point is an outlier
  let isOutlier = new Uint8Array(0);
  let noisePx = 1;
  // The current problem: the points in front of the true camera.
  let pixels = new Float64Array(0),
    points = new Float64Array(0),
    index = new Int32Array(0);
  let last: RobustLast | null = null;

  const geometry = new THREE.BufferGeometry();
  const cloud = new THREE.Points(geometry, new THREE.PointsMaterial({ size: 0.09, vertexColors: true }));
  scene.add(cloud);

  function regenerate(s: RobustSettings, R: number[], t: number[]): void {
    const r = mulberry32(s.seed);
    const gauss = () => Math.sqrt(-2 * Math.log(1 - r())) * Math.cos(2 * Math.PI * r());
    world = new Float64Array(3 * s.n);
    noise = new Float64Array(2 * s.n);
    outlierPx = new Float64Array(2 * s.n);
    isOutlier = new Uint8Array(s.n);
    noisePx = s.noisePx;
    const d0 = Math.max(2, Math.hypot(t[0], t[1], t[2])); // camera to world origin
    for (let i = 0; i < s.n; ++i) {
      // A pixel and a depth around the origin's, back-projected: x = R^T (z K^-1 (u, v, 1) - t).
      const u = W * r(),
        v = H * r(),
        z = d0 * (0.7 + 0.6 * r());
      const c = [(z * (u - K.cx)) / K.fx - t[0], (z * (v - K.cy)) / K.fy - t[1], z - t[2]];
      for (let k = 0; k < 3; ++k) world[3 * i + k] = R[k] * c[0] + R[3 + k] * c[1] + R[6 + k] * c[2];
      noise[2 * i] = gauss();
      noise[2 * i + 1] = gauss();
      outlierPx[2 * i] = W * r();
      outlierPx[2 * i + 1] = H * r();
    }
    // Exactly round(n * pct) outliers, chosen by a seeded shuffle.
    const order = Array.from({ length: s.n }, (_, i) => i);
    for (let i = s.n - 1; i > 0; --i) {
      const j = Math.floor(r() * (i + 1));
      [order[i], order[j]] = [order[j], order[i]];
    }
    for (let k = 0; k < Math.round((s.n * s.outlierPct) / 100); ++k) isOutlier[order[k]] = 1;
    geometry.setAttribute('position', new THREE.Float32BufferAttribute(Array.from(world), 3));
    geometry.setAttribute('color', new THREE.Float32BufferAttribute(new Float32Array(3 * s.n).fill(0.7), 3));
  }

  function project(R: number[], t: number[]): void {
    const px: number[] = [],
      pts: number[] = [],
      idx: number[] = [];
    for (let i = 0; i < isOutlier.length; ++i) {
      const x = world.subarray(3 * i, 3 * i + 3);
      const c = [0, 1, 2].map((k) => R[3 * k] * x[0] + R[3 * k + 1] * x[1] + R[3 * k + 2] * x[2] + t[k]);
      if (!(c[2] > 1e-6)) continue;
      let u = K.fx * (c[0] / c[2]) + K.cx,
        v = K.fy * (c[1] / c[2]) + K.cy;
      if (u < 0 || u > W || v < 0 || v > H) continue;
      if (isOutlier[i]) {
        u = outlierPx[2 * i];
        v = outlierPx[2 * i + 1];
      } else {
        u += noisePx * noise[2 * i];
        v += noisePx * noise[2 * i + 1];
      }
      px.push(u, v);
      pts.push(x[0], x[1], x[2]);
      idx.push(i);
    }
    pixels = new Float64Array(px);
    points = new Float64Array(pts);
    index = new Int32Array(idx);
  }

  function solve(R: number[], t: number[]): void {
    project(R, t);
    const colors = geometry.getAttribute('color') as THREE.BufferAttribute | undefined;
    colors?.array.fill(0.35); // points outside the image: grey
    let result: RansacResult | null = null,
      error = '';
    let us = 0;
    try {
      result = lt.estimateAbsolutePose(pixels, points, K, { seed: 1 });
      // Time per call from a short burst (browsers coarsen performance.now).
      const burst = 20;
      const t0 = performance.now();
      for (let k = 0; k < burst; ++k) lt.estimateAbsolutePose(pixels, points, K, { seed: 1 });
      us = ((performance.now() - t0) * 1000) / burst;
    } catch (e) {
      error = (e as Error).message;
    }
    let tp = 0,
      fp = 0,
      inl = 0;
    for (let j = 0; j < index.length; ++j) {
      const truthIn = !isOutlier[index[j]];
      inl += truthIn ? 1 : 0;
      const found = result ? result.inliers[j] === 1 : false;
      if (found && truthIn) ++tp;
      if (found && !truthIn) ++fp;
      if (colors) {
        const c = found ? [0.3, 0.95, 0.45] : [1, 0.3, 0.3];
        (colors.array as Float32Array).set(c, 3 * index[j]);
      }
    }
    if (colors) colors.needsUpdate = true;
    let rotDeg = NaN,
      centreErr = NaN;
    if (result) {
      let tr = 0;
      for (let k = 0; k < 9; ++k) tr += R[k] * result.pose.R[k];
      rotDeg = (Math.acos(Math.max(-1, Math.min(1, (tr - 1) / 2))) * 180) / Math.PI;
      const c = [0, 1, 2].map((k) => -(R[k] * t[0] + R[3 + k] * t[1] + R[6 + k] * t[2]));
      centreErr = Math.hypot(...c.map((v, k) => v - result!.pose.center[k]));
    }
    last = {
      result,
      error,
      us,
      rotDeg,
      centreErr,
      recall: inl ? tp / inl : 1,
      precision: tp + fp ? tp / (tp + fp) : 1,
      visible: index.length,
    };
  }

  function draw(ctx: CanvasRenderingContext2D): void {
    const sx = ctx.canvas.width / W,
      sy = ctx.canvas.height / H;
    for (let j = 0; j < index.length; ++j) {
      const found = last?.result ? last.result.inliers[j] === 1 : false;
      ctx.fillStyle = found ? '#4cf272' : '#ff4d4d';
      ctx.fillRect(pixels[2 * j] * sx - 2, pixels[2 * j + 1] * sy - 2, 4, 4);
    }
  }

  return {
    regenerate,
    solve,
    draw,
    setVisible(on: boolean) {
      cloud.visible = on;
      estimate.visible = on && !!last?.result;
    },
    get last() {
      return last;
    },
    problem: () => ({
      pixels: Array.from(pixels),
      points: Array.from(points),
      outlier: Array.from(index, (i) => isOutlier[i]),
      K,
    }),
    extent: () => new THREE.Box3().setFromBufferAttribute(geometry.getAttribute('position') as THREE.BufferAttribute),
  };
}

// The lambdatwist demo: drag world points, the true camera or image points, and watch every
// candidate camera pose P3P allows; or, in the "robust" mode, N noisy points with outliers and
// the pose and inliers estimateAbsolutePose finds.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { DragControls } from 'three/examples/jsm/controls/DragControls.js';
import { TransformControls } from 'three/examples/jsm/controls/TransformControls.js';
import { init, type Pose } from 'lambdatwist';
import { applyPoseToObject3D, object3DToPose } from 'lambdatwist/three';
import { PRESETS, type Preset } from './presets.js';
import { createRobustView, type RobustSettings } from './robust.js';

// The true camera's intrinsics (pixels of the 320 x 240 inset image).
const K = { fx: 200, fy: 200, cx: 160, cy: 120 };
const COLORS = [0x4fa3ff, 0xff7a45, 0xc46bff, 0x3fd6c4];
const CSS = ['#4fa3ff', '#ff7a45', '#c46bff', '#3fd6c4'];

const lt = await init();

// --- state (also in the URL hash, so a configuration can be shared)
interface State {
  preset: string;
  points: number[][]; // 4 world points (the 4th used when `fourth`)
  R: number[]; // true camera, lambda y = R x + t
  t: number[];
  pixels: (number[] | null)[]; // image points dragged away from the projection, or null
  fourth: boolean;
  mode?: 'p3p' | 'robust';
  robust?: RobustSettings;
}
const ROBUST_DEFAULT: RobustSettings = { n: 200, outlierPct: 50, noisePx: 1, seed: 1 };

function presetState(p: Preset, name: string): State {
  return {
    preset: name,
    points: [p.x.slice(0, 3), p.x.slice(3, 6), p.x.slice(6, 9), p.x4],
    R: p.R.slice(),
    t: p.t.slice(),
    pixels: [null, null, null, null],
    fourth: false,
    mode: 'p3p',
  };
}

function readHash(): State | null {
  try {
    const h = new URLSearchParams(location.hash.slice(1)).get('s');
    if (h) return JSON.parse(atob(h)) as State;
    const preset = new URLSearchParams(location.search).get('preset');
    if (preset && PRESETS[preset]) return presetState(PRESETS[preset], preset);
  } catch {
    // a broken link falls back to the first preset
  }
  return null;
}

let state: State = readHash() ?? presetState(PRESETS.generic4, 'generic4');

// --- scene
const view = document.getElementById('view')!;
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(Math.min(window.devicePixelRatio, 2));
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x10131a);
const camera = new THREE.PerspectiveCamera(50, 1, 0.05, 500);
const orbit = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.GridHelper(40, 40, 0x2c3444, 0x1c222e));
scene.add(new THREE.AxesHelper(2));
scene.add(new THREE.HemisphereLight(0xffffff, 0x223344, 2.2));

const handles = [0, 1, 2, 3].map((i) => {
  const m = new THREE.Mesh(
    new THREE.SphereGeometry(0.28, 24, 16),
    new THREE.MeshStandardMaterial({ color: i < 3 ? 0xf2f2f2 : 0xffd36b, roughness: 0.4 }),
  );
  m.userData.index = i;
  scene.add(m);
  return m;
});

// A camera drawn as a frustum (image plane at depth `d`) whose apex is the camera centre.
function frustum(color: number, d = 1.2): THREE.LineSegments {
  const w = (d * K.cx) / K.fx,
    h = (d * K.cy) / K.fy;
  // three.js camera frame: looking along -z, y up.
  const c = [
    [-w, h, -d],
    [w, h, -d],
    [w, -h, -d],
    [-w, -h, -d],
  ];
  const v: number[] = [];
  for (const p of c) v.push(0, 0, 0, ...p);
  for (let k = 0; k < 4; ++k) v.push(...c[k], ...c[(k + 1) % 4]);
  v.push(-w * 0.4, h, -d, 0, h * 1.4, -d, 0, h * 1.4, -d, w * 0.4, h, -d); // "up" tick
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
  return new THREE.LineSegments(g, new THREE.LineBasicMaterial({ color }));
}

const truth = new THREE.Group();
truth.add(frustum(0x9aa3b5, 1.6));
const truthBody = new THREE.Mesh(
  new THREE.BoxGeometry(0.5, 0.35, 0.3),
  new THREE.MeshStandardMaterial({ color: 0x9aa3b5 }),
);
truth.add(truthBody);
scene.add(truth);
const candidates = [0, 1, 2, 3].map((k) => {
  const f = frustum(COLORS[k], 1.25 + 0.1 * k);
  f.visible = false;
  scene.add(f);
  return f;
});
const estimated = frustum(COLORS[0], 1.4);
estimated.visible = false;
scene.add(estimated);
const robust = createRobustView(lt, scene, estimated, K);
const isRobust = () => state.mode === 'robust';
const rays = new THREE.LineSegments(new THREE.BufferGeometry(), new THREE.LineBasicMaterial({ color: 0x55607a }));
scene.add(rays);

const drag = new DragControls(handles, camera, renderer.domElement);
const move = new TransformControls(camera, renderer.domElement);
move.attach(truth);
move.setSize(0.8);
scene.add(move.getHelper());
drag.addEventListener('dragstart', () => {
  orbit.enabled = false;
});
drag.addEventListener('drag', (e) => {
  const i = (e.object as THREE.Object3D).userData.index as number;
  state.points[i] = e.object.position.toArray();
  state.pixels[i] = null;
  changed();
});
drag.addEventListener('dragend', () => {
  orbit.enabled = true;
  save();
});
move.addEventListener('dragging-changed', (e) => {
  orbit.enabled = !e.value;
  drag.enabled = !e.value;
  if (!e.value) save();
});
move.addEventListener('objectChange', () => {
  const p = object3DToPose(truth);
  state.R = Array.from(p.R);
  state.t = Array.from(p.t);
  state.pixels = [null, null, null, null];
  changed();
});
window.addEventListener('keydown', (e) => {
  if (e.key === 't') move.setMode('translate');
  if (e.key === 'r') move.setMode('rotate');
});

// --- the problem: pixels of the true camera (or dragged ones) -> bearings
function project(x: number[]): [number, number] | null {
  const c = [0, 1, 2].map(
    (r) => state.R[3 * r] * x[0] + state.R[3 * r + 1] * x[1] + state.R[3 * r + 2] * x[2] + state.t[r],
  );
  if (!(c[2] > 1e-9)) return null;
  return [K.fx * (c[0] / c[2]) + K.cx, K.fy * (c[1] / c[2]) + K.cy];
}
function pixelsOf(): ([number, number] | null)[] {
  return state.points.map((x, i) => (state.pixels[i] as [number, number] | null) ?? project(x));
}

// --- solve and draw
interface Candidate {
  pose: Pose;
  rotDeg: number;
  trans: number;
  isTruth: boolean;
  reproj4: number | null;
}
let last: { candidates: Candidate[]; us: number; status: string; pick: number } = {
  candidates: [],
  us: 0,
  status: '',
  pick: -1,
};

function rotationErrorDeg(R: ArrayLike<number>): number {
  // angle of R_true^T R
  let tr = 0;
  for (let r = 0; r < 3; ++r) for (let c = 0; c < 3; ++c) tr += state.R[3 * r + c] * R[3 * r + c];
  return (Math.acos(Math.max(-1, Math.min(1, (tr - 1) / 2))) * 180) / Math.PI;
}

function solve(): void {
  if (isRobust()) {
    robust.solve(state.R, state.t);
    last = { candidates: [], us: 0, status: '', pick: -1 };
    return;
  }
  const px = pixelsOf();
  if (px.slice(0, 3).some((p) => p === null)) {
    last = { candidates: [], us: 0, status: 'a point is behind the true camera', pick: -1 };
    return;
  }
  const poses = lt.solveP3P(px.slice(0, 3) as number[][], state.points.slice(0, 3), K);
  // The time of one solve, from a short burst (browsers coarsen performance.now to ~0.1 ms).
  const yb = new Float64Array(9),
    xb = new Float64Array(9),
    out = new Float64Array(76);
  for (let i = 0; i < 3; ++i) {
    yb.set([(px[i]![0] - K.cx) / K.fx, (px[i]![1] - K.cy) / K.fy, 1], 3 * i);
    xb.set(state.points[i], 3 * i);
  }
  const burst = 400;
  const t0 = performance.now();
  for (let k = 0; k < burst; ++k) lt.solveP3PInto(yb, xb, out);
  const us = ((performance.now() - t0) * 1000) / burst;
  const cands = poses.map((pose) => {
    let trans = 0,
      err = 0;
    for (let k = 0; k < 3; ++k) trans = Math.max(trans, Math.abs(pose.t[k] - state.t[k]));
    for (let v = 0; v < 9; ++v) err += Math.abs(pose.R[v] - state.R[v]);
    for (let k = 0; k < 3; ++k) err += Math.abs(pose.t[k] - state.t[k]);
    let reproj4: number | null = null;
    const p4 = px[3];
    if (state.fourth && p4) {
      const x = state.points[3];
      const c = [0, 1, 2].map(
        (r) => pose.R[3 * r] * x[0] + pose.R[3 * r + 1] * x[1] + pose.R[3 * r + 2] * x[2] + pose.t[r],
      );
      reproj4 =
        c[2] > 0 ? Math.hypot(K.fx * (c[0] / c[2]) + K.cx - p4[0], K.fy * (c[1] / c[2]) + K.cy - p4[1]) : Infinity;
    }
    return { pose, rotDeg: rotationErrorDeg(pose.R), trans, isTruth: err < 1e-6, reproj4 };
  });
  let pick = -1;
  if (state.fourth) {
    let best = Infinity;
    cands.forEach((c, k) => {
      if (c.reproj4 !== null && c.reproj4 < best) {
        best = c.reproj4;
        pick = k;
      }
    });
  }
  last = { candidates: cands, us, status: lt.lastStatus, pick };
}

function drawRobust(): void {
  handles.forEach((h) => {
    h.visible = false;
  });
  candidates.forEach((f) => {
    f.visible = false;
  });
  rays.visible = false;
  applyPoseToObject3D({ R: state.R, t: state.t }, truth);
  const r = robust.last;
  robust.setVisible(true);
  if (r?.result) applyPoseToObject3D(r.result.pose, estimated);
  document.body.dataset.frustums = r?.result ? '1' : '0';
  const s = state.robust ?? ROBUST_DEFAULT;
  const res = r?.result;
  document.getElementById('legend')!.innerHTML = res
    ? `<tr><th>estimated pose</th><th>rot. err</th><th>centre err</th><th>inliers</th></tr>
       <tr><td><span class="swatch" style="background:${CSS[0]}"></span>LO-RANSAC + LM</td><td>${r.rotDeg.toFixed(3)}°</td>
       <td>${r.centreErr.toExponential(2)}</td><td>${res.numInliers} / ${r.visible}</td></tr>
       <tr><td colspan="4">inlier recall ${(100 * r.recall).toFixed(1)}% · precision ${(100 * r.precision).toFixed(1)}% ·
       ${res.iterations} iterations · ${res.refinements} LM runs</td></tr>`
    : `<tr><td>no pose: ${r?.error ?? ''}</td></tr>`;
  document.getElementById('status')!.textContent =
    `${s.n} points, ${s.outlierPct}% outliers, σ = ${s.noisePx} px · estimate ${((r?.us ?? 0) / 1000).toFixed(3)} ms · ${lt.simd ? 'wasm SIMD' : 'wasm'}`;
  ctx.fillStyle = '#05070b';
  ctx.fillRect(0, 0, inset.width, inset.height);
  robust.draw(ctx);
}

function draw(): void {
  robustPanel.hidden = !isRobust();
  p3pPanel.hidden = isRobust();
  document.getElementById('help')!.textContent = isRobust() ? HELP_ROBUST : HELP_P3P;
  document.getElementById('insetLabel')!.textContent = isRobust()
    ? 'image of the true camera (green: inliers found, red: outliers)'
    : 'image of the true camera (drag the points)';
  if (isRobust()) {
    drawRobust();
    return;
  }
  robust.setVisible(false); // also hides the estimated frustum
  rays.visible = true;
  handles.forEach((h, i) => {
    h.position.fromArray(state.points[i]);
    h.visible = i < 3 || state.fourth;
  });
  applyPoseToObject3D({ R: state.R, t: state.t }, truth);
  candidates.forEach((f, k) => {
    const c = last.candidates[k];
    f.visible = !!c;
    if (c) applyPoseToObject3D(c.pose, f);
  });
  // rays from the true camera centre through each point
  const centre = [0, 1, 2].map(
    (k) => -(state.R[k] * state.t[0] + state.R[3 + k] * state.t[1] + state.R[6 + k] * state.t[2]),
  );
  const v: number[] = [];
  state.points.forEach((x, i) => {
    if (i < 3 || state.fourth) v.push(...centre, ...x);
  });
  rays.geometry.setAttribute('position', new THREE.Float32BufferAttribute(v, 3));
  document.body.dataset.frustums = String(last.candidates.length);
  // legend
  const rows = last.candidates.map(
    (c, k) => `<tr><td><span class="swatch" style="background:${CSS[k]}"></span>pose ${k + 1}
    ${c.isTruth ? '<span class="truth">= truth</span>' : ''}${k === last.pick ? ' <span class="pick">P4P pick</span>' : ''}</td>
    <td>${c.rotDeg.toFixed(c.rotDeg < 0.01 ? 6 : 2)}°</td><td>${c.trans.toExponential(1)}</td>
    <td>${c.reproj4 === null ? '' : `${c.reproj4.toFixed(2)} px`}</td></tr>`,
  );
  document.getElementById('legend')!.innerHTML =
    `<tr><th>candidate</th><th>rot. err</th><th>max |Δt|</th><th>${state.fourth ? '4th pt' : ''}</th></tr>${rows.join('')}`;
  document.getElementById('status')!.textContent =
    `${last.candidates.length} pose${last.candidates.length === 1 ? '' : 's'} · solve ${last.us.toFixed(1)} µs · ${lt.simd ? 'wasm SIMD' : 'wasm'} · ${last.status}`;
  drawInset();
}

// --- the inset image, with draggable points
const inset = document.getElementById('inset') as HTMLCanvasElement;
const ctx = inset.getContext('2d')!;
function drawInset(): void {
  ctx.fillStyle = '#05070b';
  ctx.fillRect(0, 0, inset.width, inset.height);
  ctx.strokeStyle = '#222a38';
  ctx.strokeRect(0.5, 0.5, inset.width - 1, inset.height - 1);
  pixelsOf().forEach((p, i) => {
    if (!p || (i === 3 && !state.fourth)) return;
    ctx.fillStyle = i < 3 ? (state.pixels[i] ? '#ff6b6b' : '#f2f2f2') : '#ffd36b';
    ctx.beginPath();
    ctx.arc(p[0], p[1], 6, 0, 2 * Math.PI);
    ctx.fill();
    ctx.fillStyle = '#aab';
    ctx.fillText(`x${i + 1}`, p[0] + 8, p[1] - 6);
  });
}
let dragging = -1;
inset.addEventListener('pointerdown', (e) => {
  const r = inset.getBoundingClientRect();
  const u = ((e.clientX - r.left) * inset.width) / r.width,
    v = ((e.clientY - r.top) * inset.height) / r.height;
  if (isRobust()) return;
  pixelsOf().forEach((p, i) => {
    if (p && (i < 3 || state.fourth) && Math.hypot(p[0] - u, p[1] - v) < 12) dragging = i;
  });
  if (dragging >= 0) inset.setPointerCapture(e.pointerId);
});
inset.addEventListener('pointermove', (e) => {
  if (dragging < 0) return;
  const r = inset.getBoundingClientRect();
  state.pixels[dragging] = [
    ((e.clientX - r.left) * inset.width) / r.width,
    ((e.clientY - r.top) * inset.height) / r.height,
  ];
  changed();
});
inset.addEventListener('pointerup', () => {
  dragging = -1;
  save();
});

// --- presets, URL state, the frame loop
const presetBar = document.getElementById('presets')!;
for (const [name, p] of Object.entries(PRESETS)) {
  const b = document.createElement('button');
  b.textContent = p.label;
  b.dataset.preset = name;
  b.onclick = () => loadPreset(name);
  presetBar.appendChild(b);
}
const robustButton = document.createElement('button');
robustButton.textContent = 'robust: N points + outliers';
robustButton.dataset.preset = 'robust';
robustButton.onclick = () => setMode('robust');
presetBar.appendChild(robustButton);
const robustPanel = document.getElementById('robustControls')!;
const HELP_P3P = document.getElementById('help')!.textContent ?? '';
const HELP_ROBUST =
  'Move or rotate the grey camera (truth; T/R): the cloud is re-projected and the pose estimated ' +
  'again. Sliders: number of points, share of outliers, pixel noise. Drag empty space to orbit.';
const p3pPanel = document.getElementById('p3pControls')!;
const sliders = {
  n: document.getElementById('robustN') as HTMLInputElement,
  outlierPct: document.getElementById('robustOutliers') as HTMLInputElement,
  noisePx: document.getElementById('robustNoise') as HTMLInputElement,
};
function syncSliders(): void {
  const s = state.robust ?? ROBUST_DEFAULT;
  for (const key of Object.keys(sliders) as (keyof typeof sliders)[]) {
    sliders[key].value = String(s[key]);
    document.getElementById(`${sliders[key].id}Value`)!.textContent = String(s[key]);
  }
}
function setRobust(s: RobustSettings): void {
  state.robust = s;
  robust.regenerate(s, state.R, state.t);
  syncSliders();
  changed();
  save();
}
for (const key of Object.keys(sliders) as (keyof typeof sliders)[]) {
  sliders[key].oninput = () => setRobust({ ...(state.robust ?? ROBUST_DEFAULT), [key]: Number(sliders[key].value) });
}
document.getElementById('robustNew')!.onclick = () => {
  const s = state.robust ?? ROBUST_DEFAULT;
  setRobust({ ...s, seed: s.seed + 1 });
};
// The robust mode keeps the current true camera; the cloud is made in front of it.
function setMode(mode: 'p3p' | 'robust', settings?: RobustSettings): void {
  state.mode = mode;
  state.preset = mode === 'robust' ? 'robust' : state.preset;
  if (mode === 'robust') {
    state.robust = settings ?? state.robust ?? ROBUST_DEFAULT;
    robust.regenerate(state.robust, state.R, state.t);
    syncSliders();
  }
  changed();
  frameView();
  save();
}
const fourthBox = document.getElementById('fourth') as HTMLInputElement;
fourthBox.onchange = () => {
  state.fourth = fourthBox.checked;
  changed();
  save();
};

function frameView(): void {
  const box = new THREE.Box3();
  if (isRobust()) box.union(robust.extent());
  else for (const x of state.points) box.expandByPoint(new THREE.Vector3().fromArray(x));
  box.expandByPoint(truth.position);
  const centre = box.getCenter(new THREE.Vector3());
  const size = box.getSize(new THREE.Vector3()).length();
  // Handles sized to the points' spread (a 20 cm marker and a 10 m scene alike).
  const spread = new THREE.Box3()
    .setFromPoints(state.points.map((x) => new THREE.Vector3().fromArray(x)))
    .getSize(new THREE.Vector3())
    .length();
  for (const h of handles) h.scale.setScalar(Math.min(1, Math.max(0.05, spread / 12)));
  orbit.target.copy(centre);
  camera.position.copy(centre).add(new THREE.Vector3(0.9, 0.7, 1.1).normalize().multiplyScalar(size * 1.1 + 4));
  orbit.update();
}
function loadPreset(name: string): void {
  state = presetState(PRESETS[name], name);
  fourthBox.checked = false;
  changed();
  applyPoseToObject3D({ R: state.R, t: state.t }, truth);
  frameView();
  save();
}
function save(): void {
  history.replaceState(null, '', `#s=${btoa(JSON.stringify(state))}`);
  for (const b of presetBar.querySelectorAll('button')) b.classList.toggle('active', b.dataset.preset === state.preset);
}
// Solving is coalesced to once per frame: a drag never queues more than one solve.
let dirty = true;
function changed(): void {
  dirty = true;
}
function resize(): void {
  renderer.setSize(window.innerWidth, window.innerHeight);
  camera.aspect = window.innerWidth / window.innerHeight;
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);
resize();
fourthBox.checked = state.fourth;
applyPoseToObject3D({ R: state.R, t: state.t }, truth);
if (isRobust()) {
  robust.regenerate(state.robust ?? ROBUST_DEFAULT, state.R, state.t);
  syncSliders();
}
frameView();
save();
renderer.setAnimationLoop(() => {
  if (dirty) {
    dirty = false;
    solve();
    draw();
  }
  renderer.render(scene, camera);
});

// A small hook for the browser test (and the curious): the problem, the result, the handles.
Object.assign(window, {
  __demo: {
    presets: Object.keys(PRESETS),
    presetInfo: (name: string) => ({
      label: PRESETS[name].label,
      solutions: PRESETS[name].solutions,
      R: PRESETS[name].R,
      t: PRESETS[name].t,
    }),
    loadPreset,
    // What the scene draws: the world matrix (three.js, column-major) of each visible candidate
    // frustum in candidate order, of the estimated (robust) frustum and of the true camera.
    drawn: () => {
      scene.updateMatrixWorld(true);
      const world = (o: THREE.Object3D) => Array.from(o.matrixWorld.elements);
      return {
        candidates: candidates
          .map((f, k) => ({
            k,
            visible: f.visible,
            matrix: world(f),
            color: (f.material as THREE.LineBasicMaterial).color.getHex(),
          }))
          .filter((f) => f.visible),
        estimated: estimated.visible ? world(estimated) : null,
        truth: world(truth),
      };
    },
    // The 3D view as rendered (the WebGL canvas alone, no overlays), scaled to w x h, as a PNG data URL.
    canvasPng: (w: number, h: number) => {
      const c = document.createElement('canvas');
      c.width = w;
      c.height = h;
      c.getContext('2d')!.drawImage(renderer.domElement, 0, 0, w, h);
      return c.toDataURL('image/png');
    },
    problem: () => ({ pixels: pixelsOf().slice(0, 3), points: state.points.slice(0, 3), K }),
    result: () =>
      last.candidates.map((c) => ({ R: Array.from(c.pose.R), t: Array.from(c.pose.t), isTruth: c.isTruth })),
    pick: () => last.pick,
    setMode,
    robust: () => {
      const r = robust.last;
      return {
        problem: robust.problem(),
        settings: state.robust,
        rotDeg: r?.rotDeg,
        centreErr: r?.centreErr,
        recall: r?.recall,
        precision: r?.precision,
        error: r?.error,
        inliers: r?.result ? Array.from(r.result.inliers) : null,
        R: r?.result ? Array.from(r.result.pose.R) : null,
        t: r?.result ? Array.from(r.result.pose.t) : null,
      };
    },
    setFourth: (on: boolean) => {
      state.fourth = on;
      fourthBox.checked = on;
      changed();
    },
    handleScreen: (i: number) => {
      const p = handles[i].position.clone().project(camera);
      const r = renderer.domElement.getBoundingClientRect();
      return [r.left + ((p.x + 1) / 2) * r.width, r.top + ((1 - p.y) / 2) * r.height];
    },
    frame: () => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve))),
  },
});
document.body.dataset.ready = '1';

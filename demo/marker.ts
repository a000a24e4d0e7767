// The live marker AR page: frames from a camera (getUserMedia) or from a synthetic source
// (three.js renders the printable marker at a known pose), js-aruco2 finds the markers' corners,
// a lt.createMarkerTracker per marker id follows each marker over the frames (the branch of the
// planar ambiguity chosen over time, a filtered pose for drawing), three.js draws a cube and axes
// on the markers (the second planar pose as a translucent ghost when the view is ambiguous).
// With tracking off, each frame's lt.solveSquareMarker best pose is drawn instead.
import * as THREE from 'three';
import { AR } from './aruco.js';
import { CalibrationSession, forgetCalibration, loadCalibration, saveCalibration } from './calibration.js';
import { refineCorners, type Grey } from './refine.js';
import { init, type Camera, type MarkerPose, type MarkerTracker, type MarkerTrackResult, type Pose } from 'lambdatwist';
import { applyPoseToObject3D, poseToMatrix4 } from 'lambdatwist/three';

// The frame the detector and the solver see (a camera's frames are scaled to this width).
let W = 640,
  H = 480;
const MARKER_ID = 0; // ARUCO_MIP_36h12 id 0 (demo/public/aruco-mip36h12-id0.svg)
const DICTIONARY = 'ARUCO_MIP_36h12'; // js-aruco2's default dictionary
const GHOST_RATIO = 2; // second pose drawn when rms[1] / rms[0] < this
const TIMING_REPEATS = 20; // solves per frame for the µs figure (performance.now is coarse)

const lt = await init();
const detector = new AR.Detector({ dictionaryName: DICTIONARY });
const dictionary = new AR.Dictionary(DICTIONARY);

const $ = <T extends HTMLElement>(id: string) => document.getElementById(id) as T;
const sourceSelect = $<HTMLSelectElement>('source');
const fovSlider = $<HTMLInputElement>('fov');
const fovValue = $('fovValue');
const sizeInput = $<HTMLInputElement>('size');
const ghostBox = $<HTMLInputElement>('ghost');
const refineBox = $<HTMLInputElement>('refine');
const trackBox = $<HTMLInputElement>('track');
const calibrateButton = $<HTMLButtonElement>('calibrate');
const forgetButton = $<HTMLButtonElement>('forget');
const stats = $('stats');
const status = $('status');

// --- camera model: the calibrated camera for this frame size when there is one (calibration
// mode, kept in localStorage), else square pixels, principal point at the image centre with
// pixel centres at integer coordinates (js-aruco2's corners are pixel indices), fx from the
// horizontal fov slider.
let calibrated: Camera | null = null;
let calibration: CalibrationSession | null = null; // collecting views
function intrinsics(): Camera {
  if (calibrated) return calibrated;
  const hfov = (Number(fovSlider.value) * Math.PI) / 180;
  const fx = W / 2 / Math.tan(hfov / 2);
  return { fx, fy: fx, cx: (W - 1) / 2, cy: (H - 1) / 2 };
}
// three.js's vertical fov (degrees) for a focal length fy (px).
function fovYOf(fy: number): number {
  return (2 * Math.atan(H / 2 / fy) * 180) / Math.PI;
}
const fovY = () => fovYOf(intrinsics().fy);
const markerSize = () => Math.max(1e-6, Number(sizeInput.value) || 40);

// --- the frame: a camera's frames are drawn into this 2D canvas to read their pixels.
const frameCanvas = document.createElement('canvas');
const frameCtx = frameCanvas.getContext('2d', { willReadFrequently: true })!;

// --- the AR view: the frame as background, the scene in marker coordinates, the three.js
// camera placed by the pose (lambdatwist/three) with the intrinsics' field of view.
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
$('view').appendChild(renderer.domElement);
const scene = new THREE.Scene();
// The background is the frame's pixels as the detector read them (its ImageData), uploaded as
// bytes: uploading the frame canvas itself reads the canvas back first, which costs more.
function frameTexture(image: ImageData): THREE.DataTexture {
  const t = new THREE.DataTexture(image.data, image.width, image.height);
  t.colorSpace = THREE.SRGBColorSpace;
  t.flipY = true; // ImageData rows run top down
  t.needsUpdate = true;
  return t;
}
let background = frameTexture(new ImageData(W, H));
scene.background = background;
function showFrame(image: ImageData): void {
  if (background.image.width === image.width && background.image.height === image.height) {
    background.image.data = image.data;
    background.needsUpdate = true;
    return;
  }
  background.dispose();
  background = frameTexture(image);
  scene.background = background;
}
const camera = new THREE.PerspectiveCamera(50, W / H, 0.1, 1e6);
scene.add(new THREE.HemisphereLight(0xffffff, 0x334455, 2.5));
const dirLight = new THREE.DirectionalLight(0xffffff, 1.2);
dirLight.position.set(1, 2, 3);
scene.add(dirLight);

// A cube standing on the marker (z from 0 to s, towards the viewer) with its edges, and axes:
// x red (right), y green (up), z blue (out of the marker).
function cube(color: number, opacity: number): THREE.Group {
  const g = new THREE.Group();
  const box = new THREE.BoxGeometry(1, 1, 1);
  box.translate(0, 0, 0.5);
  g.add(
    new THREE.Mesh(
      box,
      new THREE.MeshStandardMaterial({ color, transparent: true, opacity, depthWrite: opacity > 0.5 }),
    ),
  );
  g.add(
    new THREE.LineSegments(
      new THREE.EdgesGeometry(box),
      new THREE.LineBasicMaterial({ color: 0xffffff, transparent: true, opacity: Math.min(1, opacity + 0.3) }),
    ),
  );
  return g;
}
const marker = new THREE.Group(); // marker frame = three.js world
const best = cube(0x4fa3ff, 0.45);
// Axes 1.5 sides long, drawn over the cube (no depth test) so that they stay visible.
const axes = new THREE.AxesHelper(1.5);
(axes.material as THREE.LineBasicMaterial).depthTest = false;
axes.renderOrder = 1;
marker.add(best, axes);
scene.add(marker);
// The second pose's marker, seen through the first pose's camera: world matrix C0 C1^-1.
const ghost = cube(0xff7a45, 0.25);
ghost.matrixAutoUpdate = false;
scene.add(ghost);
marker.visible = false;
ghost.visible = false;
// Other markers in view (ids other than the one that places the camera), each seen through the
// camera's pose: world matrix C C_k^-1.
const others = new Map<number, THREE.Group>();

// --- sources
type SourceName = 'synthetic' | 'camera';
let source: SourceName = 'synthetic';
let video: HTMLVideoElement | null = null;
let stream: MediaStream | null = null;

// The synthetic source: the printable marker (white margin of one cell, black square of 8
// cells, 6 x 6 bits of the dictionary's code) on a plane at z = 0, marker x right / y up, seen
// by a three.js camera with the page's intrinsics at the true pose (lambda y = R x + t).
function markerCanvas(id: number, cell = 32): HTMLCanvasElement {
  const code: string = dictionary.codeList[id];
  const n = dictionary.markSize - 2; // 6 bits a side
  const c = document.createElement('canvas');
  c.width = c.height = (n + 4) * cell;
  const g = c.getContext('2d')!;
  g.fillStyle = '#fff';
  g.fillRect(0, 0, c.width, c.height);
  g.fillStyle = '#000';
  g.fillRect(cell, cell, (n + 2) * cell, (n + 2) * cell);
  g.fillStyle = '#fff';
  for (let y = 0; y < n; ++y)
    for (let x = 0; x < n; ++x) if (code[y * n + x] === '1') g.fillRect((x + 2) * cell, (y + 2) * cell, cell, cell);
  return c;
}
const synth = (() => {
  const r = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  const s = new THREE.Scene();
  s.background = new THREE.Color(0x8a8f99);
  const tex = new THREE.CanvasTexture(markerCanvas(MARKER_ID));
  tex.colorSpace = THREE.SRGBColorSpace;
  tex.anisotropy = r.capabilities.getMaxAnisotropy();
  // The plane is the whole printed square (10 cells), the black square (8 cells) is `size`.
  const plane = new THREE.Mesh(
    new THREE.PlaneGeometry(1, 1),
    new THREE.MeshBasicMaterial({ map: tex, side: THREE.DoubleSide }),
  );
  s.add(plane);
  // A second marker (id 1) in the same plane, shown only when a test places it.
  const tex2 = new THREE.CanvasTexture(markerCanvas(MARKER_ID + 1));
  tex2.colorSpace = THREE.SRGBColorSpace;
  const second = new THREE.Mesh(
    new THREE.PlaneGeometry(1, 1),
    new THREE.MeshBasicMaterial({ map: tex2, side: THREE.DoubleSide }),
  );
  second.visible = false;
  s.add(second);
  const cam = new THREE.PerspectiveCamera(50, W / H, 0.1, 1e6);
  return { renderer: r, scene: s, plane, second, camera: cam };
})();
// Where the second marker's centre is in the first one's plane, in marker sides (null: hidden).
let secondOffset: [number, number] | null = null;
// The synthetic camera's focal length (px) when a test sets one the page is not told; else it
// renders with the page's own camera.
let syntheticFocal: number | null = null;
let truth: { R: number[]; t: number[] } = { R: [1, 0, 0, 0, -1, 0, 0, 0, -1], t: [0, 0, 200] };
let animate = true;
const t0 = performance.now();
// A slow tumble in front of the camera when the synthetic source runs on its own.
function animatedTruth(ms: number): { R: number[]; t: number[] } {
  const a = ms / 1000;
  const s = markerSize();
  const m = new THREE.Matrix4().makeRotationFromEuler(
    new THREE.Euler(Math.PI + 0.55 * Math.sin(0.7 * a), 0.5 * Math.sin(0.45 * a), 0.6 * a, 'XYZ'),
  );
  const e = m.elements; // column-major: R[r][c] = e[4c + r]
  const R = [e[0], e[4], e[8], e[1], e[5], e[9], e[2], e[6], e[10]];
  return { R, t: [0.6 * s * Math.sin(0.3 * a), 0.4 * s * Math.cos(0.4 * a), s * (5 + 1.5 * Math.sin(0.25 * a))] };
}
function renderSynthetic(): void {
  const r = synth.renderer;
  if (r.domElement.width !== W || r.domElement.height !== H) r.setSize(W, H, false);
  synth.plane.scale.set((markerSize() * 10) / 8, (markerSize() * 10) / 8, 1);
  synth.second.visible = secondOffset !== null;
  if (secondOffset) {
    synth.second.scale.copy(synth.plane.scale);
    synth.second.position.set(secondOffset[0] * markerSize(), secondOffset[1] * markerSize(), 0);
  }
  synth.camera.fov = fovYOf(syntheticFocal ?? intrinsics().fy);
  synth.camera.aspect = W / H;
  synth.camera.updateProjectionMatrix();
  applyPoseToObject3D(truth, synth.camera);
  r.render(synth.scene, synth.camera);
}

async function setSource(name: SourceName): Promise<void> {
  source = name;
  sourceSelect.value = name;
  status.textContent = '';
  if (name === 'camera') {
    try {
      stream ??= await navigator.mediaDevices.getUserMedia({
        video: { width: { ideal: 640 }, height: { ideal: 480 }, facingMode: 'environment' },
        audio: false,
      });
      video ??= Object.assign(document.createElement('video'), { muted: true, playsInline: true });
      video.srcObject = stream;
      await video.play();
    } catch (e) {
      status.textContent = `no camera (${(e as Error).message}): back to the synthetic source`;
      source = 'synthetic';
      sourceSelect.value = 'synthetic';
    }
  } else if (stream) {
    for (const tr of stream.getTracks()) tr.stop();
    stream = null;
  }
  resize();
}
sourceSelect.addEventListener('change', () => {
  void setSource(sourceSelect.value as SourceName);
});

function resize(): void {
  if (source === 'camera' && video && video.videoWidth > 0) {
    W = Math.min(640, video.videoWidth);
    H = Math.round((W * video.videoHeight) / video.videoWidth);
  } else {
    W = 640;
    H = 480;
  }
  if (frameCanvas.width !== W || frameCanvas.height !== H) {
    frameCanvas.width = W;
    frameCanvas.height = H;
    renderer.setSize(W, H);
    calibrated = loadCalibration(W, H);
    calibration = null;
  }
}

// --- per frame: grab, detect, order the corners, solve, draw.
// js-aruco2's corner order: AR.Detector makes each candidate quad clockwise on screen (image y
// down: clockwiseCorners), then rotates it so that corner 0 is where the code's first bit row
// and column begin, i.e. the printed marker's top-left corner (generateSVG writes code[y*6+x]
// with y down); so its corners are top-left, top-right, bottom-right, bottom-left of the
// printed marker. solveSquareMarker wants OpenCV's SOLVEPNP_IPPE_SQUARE order: 0 (-s/2,+s/2),
// 1 (+s/2,+s/2), 2 (+s/2,-s/2), 3 (-s/2,-s/2) with marker y up: the same four corners in the
// same order. The browser test checks it: on noise-free synthetic frames these corners are the
// projections of the IPPE corners under the true pose (to a pixel).
const ARUCO_TO_IPPE = [0, 1, 2, 3]; // IPPE corner k is js-aruco2's corner ARUCO_TO_IPPE[k]
const corners = new Float64Array(8);
let lastPoses: MarkerPose[] = [];
// One tracker per marker id, made for the current intrinsics and size (remade when they change).
const trackers = new Map<number, MarkerTracker>();
let trackerKey = '';
let lastTrack: MarkerTrackResult | null = null; // MARKER_ID's tracker, this frame
const otherPoses = new Map<number, Pose>(); // the other ids' drawn poses, this frame
let lastTime = -Infinity;
let drawn: Pose | null = null; // the pose the cube is drawn with, this frame
let lastCorners: number[] | null = null; // handed to the solver (refined when on)
let rawCorners: number[] | null = null; // js-aruco2's, in IPPE order
let refined = 0; // corners the sub-pixel fit moved
let lastError = '';
let frames = 0,
  framesWithMarker = 0,
  framesSolved = 0;
let solveMicros = NaN; // µs per solve, this frame (mean of TIMING_REPEATS)
let solveMicrosMean = 0,
  timedFrames = 0;
const frameTimes: number[] = [];

// The synthetic frame's pixels, read once from its WebGL canvas (readPixels, rows bottom up) and
// turned top down. Drawing the WebGL canvas into the 2D one and reading that back instead waits
// on a second, slower readback of the same pixels.
let synthPixels: ImageData | null = null;
let synthRows = new Uint8Array(0);
function grabSynthetic(): ImageData {
  renderSynthetic();
  const gl = synth.renderer.getContext();
  if (!synthPixels || synthPixels.width !== W || synthPixels.height !== H) synthPixels = new ImageData(W, H);
  if (synthRows.length !== 4 * W * H) synthRows = new Uint8Array(4 * W * H);
  gl.readPixels(0, 0, W, H, gl.RGBA, gl.UNSIGNED_BYTE, synthRows);
  const row = 4 * W;
  for (let y = 0; y < H; ++y) synthPixels.data.set(synthRows.subarray((H - 1 - y) * row, (H - y) * row), y * row);
  return synthPixels;
}

// This frame's pixels (W x H), or null while the camera has no frame yet.
function grab(): ImageData | null {
  resize();
  if (source === 'synthetic') return grabSynthetic();
  if (!video || video.readyState < 2) return null;
  frameCtx.drawImage(video, 0, 0, W, H);
  return frameCtx.getImageData(0, 0, W, H);
}

// The trackers for the current camera model and size: all remade when either changed.
function trackersFor(K: Camera, size: number): Map<number, MarkerTracker> {
  const key = `${JSON.stringify(K)} ${size}`;
  if (key !== trackerKey) {
    for (const t of trackers.values()) t.dispose();
    trackers.clear();
    trackerKey = key;
  }
  return trackers;
}

// Calibration mode: a new view recalibrates; once the focal is certain enough the camera is kept
// (localStorage) and used from the next frame on.
function offerView(c: CalibrationSession, k8: ArrayLike<number>, pose: MarkerPose): void {
  if (!c.offer(k8, pose) || !c.progress.done) return;
  calibration = null;
  calibrateButton.textContent = 'calibrate';
  if (c.progress.camera && c.progress.error === '') {
    calibrated = c.progress.camera;
    saveCalibration(c.width, c.height, calibrated);
  }
}
function startCalibration(): void {
  calibration = new CalibrationSession(lt, W, H, markerSize());
  calibrateButton.textContent = 'stop calibrating';
}
calibrateButton.addEventListener('click', () => {
  if (calibration) {
    calibration = null;
    calibrateButton.textContent = 'calibrate';
  } else startCalibration();
});
forgetButton.addEventListener('click', () => {
  forgetCalibration();
  calibrated = null;
});

// One frame at timeMs (the tracker's clock; by default now).
function step(timeMs?: number): void {
  const image = grab();
  if (!image) return;
  frames++;
  // Frame times must increase; two frames within one performance.now() tick get 1 µs apart.
  const now = Math.max(timeMs ?? performance.now(), lastTime + 1e-3);
  lastTime = now;
  showFrame(image);
  const all = detector.detect(image) as { id: number; corners: { x: number; y: number }[] }[];
  lastPoses = [];
  lastCorners = null;
  rawCorners = null;
  refined = 0;
  lastError = '';
  lastTrack = null;
  otherPoses.clear();
  const K = intrinsics(),
    s = markerSize();
  const byId = trackersFor(K, s);
  const seen = new Set<number>();
  for (const m of all) {
    if (seen.has(m.id)) continue; // one quad per id: the first
    seen.add(m.id);
    const c = m.corners;
    const k8 = new Float64Array(8);
    for (let k = 0; k < 4; ++k) {
      k8[2 * k] = c[ARUCO_TO_IPPE[k]].x;
      k8[2 * k + 1] = c[ARUCO_TO_IPPE[k]].y;
    }
    if (m.id === MARKER_ID) {
      framesWithMarker++;
      corners.set(k8);
      rawCorners = Array.from(corners);
      refined = refineBox.checked ? refineCorners((detector as unknown as { grey: Grey }).grey, corners) : 0;
      lastCorners = Array.from(corners);
      k8.set(corners);
      try {
        lastPoses = lt.solveSquareMarker(corners, s, K);
        if (calibration && lastPoses.length > 0) offerView(calibration, corners, lastPoses[0]);
        const a = performance.now();
        for (let i = 0; i < TIMING_REPEATS; ++i) lt.solveSquareMarker(corners, s, K);
        solveMicros = ((performance.now() - a) * 1000) / TIMING_REPEATS;
        solveMicrosMean += (solveMicros - solveMicrosMean) / ++timedFrames;
        framesSolved++;
      } catch (e) {
        lastError = (e as Error).message;
      }
    }
    let tracker = byId.get(m.id);
    if (!tracker) {
      tracker = lt.createMarkerTracker({ size: s, camera: K });
      byId.set(m.id, tracker);
    }
    const r = tracker.update(k8, now);
    if (m.id === MARKER_ID) lastTrack = r;
    else if (r.smoothed) otherPoses.set(m.id, r.smoothed);
  }
  // Markers not in this frame: their trackers learn of the gap (and predict through short ones).
  for (const [id, tracker] of byId) {
    if (seen.has(id)) continue;
    const r = tracker.update(null, now);
    if (id === MARKER_ID) lastTrack = r;
  }
  draw();
}

const C0 = new THREE.Matrix4(),
  C1 = new THREE.Matrix4();
function draw(): void {
  camera.fov = fovY();
  camera.aspect = W / H;
  camera.near = markerSize() / 20;
  camera.far = markerSize() * 1e4;
  camera.updateProjectionMatrix();
  const s = markerSize();
  best.scale.setScalar(s);
  axes.scale.setScalar(s);
  const tracking = trackBox.checked;
  // Tracking: the filtered pose (also a short prediction while the marker is missed); the ghost
  // is the candidate the tracker did not choose. Off: this frame's best pose and its second.
  const t = lastTrack;
  drawn = tracking ? (t?.smoothed ?? null) : (lastPoses[0] ?? null);
  const p = tracking && t?.pose ? [t.pose, ...t.poses.filter((_, i) => i !== t.branch)] : lastPoses;
  marker.visible = drawn !== null;
  ghost.visible = false;
  for (const g of others.values()) g.visible = false;
  if (drawn) {
    applyPoseToObject3D(drawn, camera);
    poseToMatrix4(drawn, C0);
    for (const [id, q] of tracking ? otherPoses : []) {
      let g = others.get(id);
      if (!g) {
        g = cube(0x7bd88f, 0.45);
        g.matrixAutoUpdate = false;
        scene.add(g);
        others.set(id, g);
      }
      g.matrix
        .copy(C0)
        .multiply(poseToMatrix4(q, C1).invert())
        .multiply(new THREE.Matrix4().makeScale(s, s, s));
      g.visible = true;
    }
    if (p.length > 1 && ghostBox.checked && p[1].rmsError < GHOST_RATIO * p[0].rmsError) {
      poseToMatrix4(drawn, C0);
      poseToMatrix4(p[1], C1);
      ghost.matrix
        .copy(C0)
        .multiply(C1.invert())
        .multiply(new THREE.Matrix4().makeScale(s, s, s));
      ghost.visible = true;
    }
  }
  renderer.render(scene, camera);
  showStats();
}

function showStats(): void {
  const K = intrinsics();
  const now = performance.now();
  frameTimes.push(now);
  while (frameTimes.length > 0 && now - frameTimes[0] > 1000) frameTimes.shift();
  const p = lastPoses;
  const lines = [
    calibrated
      ? `camera   ${W} x ${H}, calibrated: fx ${K.fx.toFixed(1)}, fy ${K.fy.toFixed(1)} px, k1 ${(K.k1 ?? 0).toFixed(3)}, k2 ${(K.k2 ?? 0).toFixed(3)}`
      : `camera   ${W} x ${H}, hfov ${fovSlider.value}° → fx = fy = ${K.fx.toFixed(1)} px`,
    `         cx ${K.cx.toFixed(1)}, cy ${K.cy.toFixed(1)} (pixel centres at integers)`,
    `fps      ${frameTimes.length}   (frames ${frames}, marker in ${framesWithMarker}, solved ${framesSolved})`,
    // One frame's figure is coarse (performance.now ticks of up to 100 µs over 20 solves): the mean.
    `solve    ${timedFrames > 0 ? solveMicrosMean.toFixed(1) : '–'} µs (mean over ${timedFrames} frames of ${TIMING_REPEATS} solves)`,
  ];
  if (p.length > 0) {
    const ratio = p.length > 1 ? p[1].rmsError / Math.max(p[0].rmsError, 1e-12) : Infinity;
    lines.push(`corners  ${refineBox.checked ? `${refined} of 4 refined to sub-pixel` : "js-aruco2's (whole pixels)"}`);
    lines.push(
      `pose     t = (${Array.from(p[0].t, (v) => v.toFixed(1)).join(', ')}) mm, rms ${p[0].rmsError.toFixed(2)} px`,
    );
    lines.push(
      `second   ${p.length > 1 ? `rms ${p[1].rmsError.toFixed(2)} px, ratio ${ratio > 1e3 ? '>1000' : ratio.toFixed(2)}${ratio < GHOST_RATIO ? ' ambiguous: ghost' : ''}` : 'none'}`,
    );
    if (source === 'synthetic') lines.push(`truth    rotation error ${rotationErrorDeg(p[0].R, truth.R).toFixed(3)}°`);
  }
  const t = lastTrack;
  if (trackBox.checked && t) {
    const state = t.predicted ? 'predicted (marker missed)' : t.settled ? 'settled' : 'not settled yet';
    lines.push(
      `tracker  ${state}, branch odds ${t.margin >= 1e3 ? '>1e3' : t.margin.toFixed(1)} (p ${t.branchProbability.toFixed(3)}), ${t.frames} frames, corner noise ${t.cornerSigma.toFixed(2)} px, markers ${trackers.size}`,
    );
    if (source === 'synthetic' && drawn)
      lines.push(`drawn    rotation error ${rotationErrorDeg(drawn.R, truth.R).toFixed(3)}° (filtered)`);
  }
  const c = calibration?.progress;
  if (c) {
    const f = c.camera
      ? `fx ${c.camera.fx.toFixed(1)} ± ${c.focalStd.toFixed(1)} px (${((100 * c.focalStd) / c.camera.fx).toFixed(2)} %), rms ${c.rmsError.toFixed(2)} px`
      : 'no estimate yet';
    lines.push(`calib    ${c.views} views (show the marker at new angles): ${f}${c.error ? `; ${c.error}` : ''}`);
  }
  if (p.length === 0) {
    lines.push(lastError ? `solve failed: ${lastError}` : 'no marker in this frame');
  }
  stats.textContent = lines.join('\n');
  fovValue.textContent = `${fovSlider.value}°`;
}

function rotationErrorDeg(A: ArrayLike<number>, B: ArrayLike<number>): number {
  let tr = 0;
  for (let i = 0; i < 9; ++i) tr += A[i] * B[i]; // trace(A^T B)
  return (Math.acos(Math.min(1, Math.max(-1, (tr - 1) / 2))) * 180) / Math.PI;
}

resize();
renderer.setAnimationLoop(() => {
  if (source === 'synthetic' && animate) truth = animatedTruth(performance.now() - t0);
  step();
});
const wanted = new URLSearchParams(location.search).get('source');
void setSource(wanted === 'camera' ? 'camera' : 'synthetic');

// The test hook: counters, the last corners (IPPE order) and poses, the synthetic source's
// truth, one frame on demand.
Object.assign(window, {
  __marker: {
    get frames() {
      return frames;
    },
    get framesWithMarker() {
      return framesWithMarker;
    },
    get framesSolved() {
      return framesSolved;
    },
    get source() {
      return source;
    },
    markerId: MARKER_ID,
    dictionary: DICTIONARY,
    size: () => markerSize(),
    camera: () => ({ width: W, height: H, ...intrinsics() }),
    lastCorners: () => lastCorners,
    rawCorners: () => rawCorners,
    setRefine: (on: boolean) => {
      refineBox.checked = on;
    },
    lastPose: () =>
      lastPoses.length > 0
        ? { R: Array.from(lastPoses[0].R), t: Array.from(lastPoses[0].t), rmsError: lastPoses[0].rmsError }
        : null,
    lastPoses: () => lastPoses.map((p) => ({ R: Array.from(p.R), t: Array.from(p.t), rmsError: p.rmsError })),
    ghostVisible: () => ghost.visible,
    lastError: () => lastError,
    // The pose the cube was drawn with (the tracker's filtered pose, or with tracking off the
    // frame's best) and the tracker's state, this frame.
    drawnPose: () => (drawn ? { R: Array.from(drawn.R), t: Array.from(drawn.t) } : null),
    track: () =>
      lastTrack
        ? {
            settled: lastTrack.settled,
            margin: lastTrack.margin,
            predicted: lastTrack.predicted,
            branch: lastTrack.branch,
            frames: lastTrack.frames,
          }
        : null,
    trackers: () => trackers.size,
    // The other ids' drawn poses this frame (their trackers' filtered poses, marker to camera).
    otherPoses: () => [...otherPoses].map(([id, q]) => ({ id, R: Array.from(q.R), t: Array.from(q.t) })),
    // Shows a second marker (id 1) at this offset in the first one's plane (marker sides), or hides it.
    setSecondMarker: (offset: [number, number] | null) => {
      secondOffset = offset ? [offset[0], offset[1]] : null;
    },
    setTracking: (on: boolean) => {
      trackBox.checked = on;
    },
    solveMicros: () => solveMicrosMean,
    setSource,
    // Stops the synthetic animation and renders the marker at this pose from now on.
    setTruth: (pose: { R: number[]; t: number[] }) => {
      animate = false;
      truth = { R: pose.R.slice(), t: pose.t.slice() };
    },
    // Stops the animation loop: from then on frames come only from step().
    stopLoop: () => {
      renderer.setAnimationLoop(null);
    },
    resume: () => {
      animate = true;
    },
    resetCounters: () => {
      frames = framesWithMarker = framesSolved = 0;
    },
    // One frame now (grab, detect, solve, draw), outside the animation loop.
    // timeMs: the frame's time for the trackers (a test plays frames at video rate).
    step: (timeMs?: number) => {
      step(timeMs);
      return { corners: lastCorners, poses: lastPoses.length };
    },
    setFov: (deg: number) => {
      fovSlider.value = String(deg);
    },
    // Calibration mode: start it, its progress, the camera in use (calibrated or from the fov),
    // the synthetic camera's own focal length (px; null: the page's), forgetting the stored one.
    startCalibration,
    calibration: () => (calibration ? { ...calibration.progress } : null),
    calibrated: () => calibrated,
    intrinsics: () => intrinsics(),
    setSyntheticFocal: (fx: number | null) => {
      syntheticFocal = fx;
    },
    forgetCalibration: () => {
      forgetCalibration();
      calibrated = null;
    },
  },
});
document.body.dataset.ready = '1';

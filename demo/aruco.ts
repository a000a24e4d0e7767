// js-aruco2 (MIT): two plain scripts (cv.js, aruco.js) that set this.CV and this.AR, neither
// CommonJS nor ES modules that a bundler can read; so they are bundled as text and run here
// with `this` bound to a holder object (aruco.js finds this.CV and never calls require).
import cvSource from 'js-aruco2/src/cv.js?raw';
import arucoSource from 'js-aruco2/src/aruco.js?raw';

export interface ArucoMarker {
  id: number;
  corners: { x: number; y: number }[];
  hammingDistance: number;
}
export interface ArucoDetector {
  detect(image: { width: number; height: number; data: Uint8ClampedArray }): ArucoMarker[];
}
export interface ArucoDictionary {
  codeList: string[];
  markSize: number;
  nBits: number;
  generateSVG(id: number): string;
}
interface ArucoNamespace {
  Detector: new (config?: { dictionaryName?: string; maxHammingDistance?: number }) => ArucoDetector;
  Dictionary: new (name: string) => ArucoDictionary;
}

const holder: { CV?: unknown; AR?: ArucoNamespace } = {};
new Function(cvSource).call(holder);
new Function('require', arucoSource).call(holder, (m: string) => {
  throw new Error(`js-aruco2 wants ${m}`);
});
export const AR = holder.AR!;

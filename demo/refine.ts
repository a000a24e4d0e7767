// Sub-pixel marker corners: js-aruco2's corners are whole pixels of its contour (on the dark
// side of the edge). Each side of the black square is refitted to the image: at points along the
// side, the strongest dark-to-light step going outwards within ±`reach` px (bilinear grey
// samples every 1/4 px), located where it crosses halfway between its dark and light levels; a least-squares line through those; each
// corner the crossing of its two sides' lines. A corner is kept as it was when its side has too
// few edge points or it would move more than `reach` px.

export interface Grey {
  width: number;
  height: number;
  data: ArrayLike<number>;
}

function sample(g: Grey, x: number, y: number): number {
  const x0 = Math.floor(x),
    y0 = Math.floor(y);
  if (x0 < 0 || y0 < 0 || x0 + 1 >= g.width || y0 + 1 >= g.height) return NaN;
  const fx = x - x0,
    fy = y - y0,
    w = g.width,
    d = g.data,
    i = y0 * w + x0;
  return (d[i] * (1 - fx) + d[i + 1] * fx) * (1 - fy) + (d[i + w] * (1 - fx) + d[i + w + 1] * fx) * fy;
}

// A line n . p = c (|n| = 1) through the edge of the side a -> b, or null.
function sideLine(
  g: Grey,
  a: number[],
  b: number[],
  centre: number[],
  reach: number,
): { n: number[]; c: number } | null {
  const dx = b[0] - a[0],
    dy = b[1] - a[1],
    len = Math.hypot(dx, dy);
  if (!(len > 4)) return null;
  let n = [dy / len, -dx / len];
  // Outwards: away from the quad's centre.
  if (n[0] * (a[0] - centre[0]) + n[1] * (a[1] - centre[1]) < 0) n = [-n[0], -n[1]];
  const pts: number[][] = [];
  const samples = Math.max(6, Math.min(40, Math.floor(len / 3)));
  const step = 0.25,
    m = Math.round(reach / step);
  const prof = new Float64Array(2 * m + 1);
  for (let s = 0; s < samples; ++s) {
    const f = 0.12 + (0.76 * (s + 0.5)) / samples; // keep off the corners
    const px = a[0] + f * dx,
      py = a[1] + f * dy;
    for (let k = -m; k <= m; ++k) prof[k + m] = sample(g, px + k * step * n[0], py + k * step * n[1]);
    let best = -1,
      bestG = 0;
    for (let k = 1; k < 2 * m; ++k) {
      const gr = prof[k + 1] - prof[k - 1]; // outwards: dark -> light is positive
      if (gr > bestG) {
        bestG = gr;
        best = k;
      }
    }
    if (best < 1 || !(bestG > 20)) continue;
    // The edge: where the profile crosses halfway between its dark (inside) and light (outside)
    // levels, next to the steepest step (a blurred or anti-aliased step is a ramp, its
    // gradient's peak flat).
    let lo = Infinity,
      hi = -Infinity;
    for (let k = 0; k <= best; ++k) lo = Math.min(lo, prof[k]);
    for (let k = best; k <= 2 * m; ++k) hi = Math.max(hi, prof[k]);
    const mid = 0.5 * (lo + hi);
    let j = best;
    while (j > 0 && prof[j] > mid) --j;
    while (j < 2 * m - 1 && prof[j + 1] <= mid) ++j;
    if (!(prof[j] <= mid && prof[j + 1] > mid)) continue;
    const o = (j - m + (mid - prof[j]) / (prof[j + 1] - prof[j])) * step;
    pts.push([px + o * n[0], py + o * n[1]]);
  }
  if (pts.length < 4) return null;
  // Total least squares: the line through the mean along the principal direction.
  let mx = 0,
    my = 0;
  for (const p of pts) {
    mx += p[0];
    my += p[1];
  }
  mx /= pts.length;
  my /= pts.length;
  let sxx = 0,
    sxy = 0,
    syy = 0;
  for (const p of pts) {
    const u = p[0] - mx,
      v = p[1] - my;
    sxx += u * u;
    sxy += u * v;
    syy += v * v;
  }
  const theta = 0.5 * Math.atan2(2 * sxy, sxx - syy); // direction of the line
  const nn = [-Math.sin(theta), Math.cos(theta)];
  return { n: nn, c: nn[0] * mx + nn[1] * my };
}

/** Refines 4 corners (8 numbers, any order around the quad) in place; returns how many moved. */
export function refineCorners(g: Grey, corners: Float64Array, reach = 2.5): number {
  const P = [0, 1, 2, 3].map((k) => [corners[2 * k], corners[2 * k + 1]]);
  const centre = [(P[0][0] + P[1][0] + P[2][0] + P[3][0]) / 4, (P[0][1] + P[1][1] + P[2][1] + P[3][1]) / 4];
  const lines = [0, 1, 2, 3].map((k) => sideLine(g, P[k], P[(k + 1) % 4], centre, reach));
  let moved = 0;
  for (let k = 0; k < 4; ++k) {
    const l1 = lines[(k + 3) % 4],
      l2 = lines[k]; // the sides into and out of corner k
    if (!l1 || !l2) continue;
    const det = l1.n[0] * l2.n[1] - l1.n[1] * l2.n[0];
    if (Math.abs(det) < 1e-3) continue;
    const x = (l1.c * l2.n[1] - l2.c * l1.n[1]) / det,
      y = (l1.n[0] * l2.c - l2.n[0] * l1.c) / det;
    if (!(Math.hypot(x - P[k][0], y - P[k][1]) <= reach)) continue;
    corners[2 * k] = x;
    corners[2 * k + 1] = y;
    moved++;
  }
  return moved;
}

// Output of lambdatwist bench-marker: the text table (one per sigma), the JSON object and the
// report.html section.
import { num } from './bench-pnp.js';
import { esc } from './bench-pnp-report.js';
import type { MarkerBenchResult, MarkerRow, MarkerTarget } from './bench-marker.js';

const pct = (v: number | undefined, digits = 2) => (v === undefined ? '-' : `${(100 * v).toFixed(digits)}%`);

const COLUMNS: [string, (r: MarkerRow) => string][] = [
  ['flip', (r) => pct(r.flip_rate)],
  ['1 of 2 ≤5°', (r) => pct(r.within_rate)],
  ['no pose', (r) => pct(r.failure_rate)],
  ['rot p50°', (r) => num(r.median_rot_deg, 3)],
  ['rot p90°', (r) => num(r.p90_rot_deg, 3)],
  [
    'pos p50',
    (r) => (r.median_pos_rel === undefined ? '-' : r.median_pos_rel === null ? 'inf' : pct(r.median_pos_rel, 3)),
  ],
  ['µs p50', (r) => num(r.median_us, 1)],
  ['µs mean', (r) => num(r.mean_us, 1)],
];

function header(r: MarkerBenchResult): string {
  const s = r.scenario;
  const m = r.machine;
  return (
    `Square-marker bench (issue 16): ${r.trials} trials per sigma, seed ${r.seed}; camera ${s.camera.width}x${s.camera.height}, ` +
    `fx = fy = ${s.camera.fx.toFixed(1)} (60° horizontal FOV); marker ${s.size} m at ${s.min_distance}-${s.max_distance} m, tilt 0-${s.max_tilt_deg}°, ` +
    `anywhere in the image; flip: first pose > ${s.flip_deg}° off in rotation; 1 of 2: either returned pose within ${s.flip_deg}°; ` +
    "rot: first pose; pos: first pose's position error / distance; µs per call, timed around the call (failures count as infinite errors)\n" +
    `machine: ${m.cpu || 'unknown CPU'} (${m.cores} cores), ${m.platform}, Node ${m.node}; load average (1, 5, 15 min) at start ` +
    `${m.loadavg_start.map((v) => v.toFixed(2)).join(' ')}, at end ${m.loadavg_end.map((v) => v.toFixed(2)).join(' ')}`
  );
}

const verdict = (t: MarkerTarget) => (t.met === null ? 'n/a ' : t.met ? 'PASS' : 'FAIL');

export function formatMarkerText(r: MarkerBenchResult): string {
  const lines = [`\n${header(r)}`];
  for (const s of r.sigmas) {
    const w = Math.max(...s.rows.map((row) => row.name.length), 9);
    lines.push(`\nsigma = ${s.sigma} px`);
    lines.push(`${'estimator'.padEnd(w)} ${COLUMNS.map(([h]) => h.padStart(10)).join(' ')}`);
    for (const row of s.rows) {
      const cells =
        row.flip_rate === undefined ? `  ${row.note}` : ` ${COLUMNS.map(([, f]) => f(row).padStart(10)).join(' ')}`;
      lines.push(`${row.name.padEnd(w)}${cells}`);
    }
  }
  lines.push('\nissue 16 marker checks (lambdatwist):');
  for (const t of r.targets) lines.push(`  ${verdict(t)} sigma ${t.sigma} px: ${t.target} (${t.value})`);
  lines.push('\nnotes:');
  for (const row of r.sigmas[0]?.rows ?? []) lines.push(`  ${row.name}: ${row.note}`);
  lines.push(
    `\nversions: ${Object.entries(r.versions)
      .map(([k, v]) => `${k} ${v}`)
      .join(', ')}`,
  );
  return `${lines.join('\n')}\n`;
}

export function formatMarkerJson(r: MarkerBenchResult): string {
  return `${JSON.stringify(r)}\n`;
}

/**
 * The marker section of report.html: one table per sigma, the checks, and a bar chart of the
 * flip rate per sigma (one bar per estimator). Needs the page's Chart.js and its bars().
 */
export function formatMarkerHtmlSection(r: MarkerBenchResult): string {
  const tables = r.sigmas.map((s) => {
    const head = ['estimator', ...COLUMNS.map(([h]) => h), 'note'].map((h) => `<th>${esc(h)}</th>`).join('');
    const body = s.rows
      .map(
        (row) =>
          `<tr><td>${esc(row.name)}</td>${COLUMNS.map(([, f]) => `<td>${esc(f(row))}</td>`).join('')}<td>${esc(row.note)}</td></tr>`,
      )
      .join('\n');
    return `<h3>sigma = ${s.sigma} px</h3><table><thead><tr>${head}</tr></thead><tbody>${body}</tbody></table>`;
  });
  const names = [...new Set(r.sigmas.flatMap((s) => s.rows.map((row) => row.name)))];
  const series = names.map((name) => ({
    label: name,
    data: r.sigmas.map((s) => s.rows.find((row) => row.name === name)?.flip_rate ?? null),
  }));
  const labels = JSON.stringify(r.sigmas.map((s) => `sigma ${s.sigma} px`));
  const targets = r.targets
    .map(
      (t) =>
        `<tr><td>${t.sigma} px</td><td>${esc(t.target)}</td><td>${esc(t.value)}</td><td>${verdict(t).trim()}</td></tr>`,
    )
    .join('\n');
  return `<section><h2>Square-marker bench</h2><p>${esc(header(r))}</p>
${tables.join('\n')}
<h3>Issue 16 marker checks (lambdatwist)</h3><table><thead><tr><th>sigma</th><th>check</th><th>value</th><th></th></tr></thead><tbody>${targets}</tbody></table>
<div class="plots"><figure><canvas id="markerFlip"></canvas><figcaption>flip rate (first pose &gt; ${r.scenario.flip_deg}° off) per sigma, ${r.trials} trials each</figcaption></figure></div>
<script>bars('markerFlip', ${labels}, ${JSON.stringify(series)}, 'linear', 'flip rate');</script></section>`;
}

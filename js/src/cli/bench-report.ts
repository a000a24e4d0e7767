// Output of lambdatwist bench: aligned text tables, JSON, and report.html with Chart.js plots.
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';
import { ERROR_BINS, TIME_BINS, type BenchResult, type BenchRow } from './bench-p3p.js';
import type { PnpBenchResult } from './bench-pnp.js';
import { PNP_CHART_SCRIPT, esc, formatPnpHtmlSection } from './bench-pnp-report.js';
import type { MarkerBenchResult } from './bench-marker.js';
import { formatMarkerHtmlSection } from './bench-marker-report.js';

export class ReportError extends Error {}

const fmt = (v: number | null, digits = 1) => (v === null ? '-' : v.toFixed(digits));
const int = (v: number | null) => (v === null ? '-' : String(v));

function datasets(r: BenchResult): string[] {
  return [...new Set(r.rows.map((row) => row.dataset))];
}

export function formatText(r: BenchResult): string {
  const lines: string[] = [];
  for (const ds of datasets(r)) {
    const rows = r.rows.filter((row) => row.dataset === ds);
    const w = Math.max(...rows.map((row) => row.name.length), 6);
    lines.push(
      `\nTable 1: ${ds} (seed ${r.seed}; mean ns per solve, one timer around the whole loop, mean of ${r.repeat} passes)`,
    );
    lines.push(
      `${'solver'.padEnd(w)} ${'samples'.padStart(8)} ${'mean ns'.padStart(9)} ${'successes'.padStart(10)} ${'failures'.padStart(9)} ${'scale-free'.padStart(10)} ${'unique'.padStart(9)} ${'dups'.padStart(6)} ${'invalid'.padStart(8)}`,
    );
    for (const row of rows) {
      const sub = row.failures_on_peer_samples;
      const extra = sub
        ? `  (${sub.failures} in the first ${sub.samples})`
        : row.mean_ns === null
          ? `  ${row.note}`
          : '';
      lines.push(
        `${row.name.padEnd(w)} ${String(row.samples).padStart(8)} ${fmt(row.mean_ns).padStart(9)} ${int(row.successes).padStart(10)} ${int(row.failures).padStart(9)} ${int(row.scale_free_failures).padStart(10)} ${int(row.unique).padStart(9)} ${int(row.duplicates).padStart(6)} ${int(row.invalid).padStart(8)}${extra}`,
      );
    }
    lines.push(`\nTable 2: ${ds} (ns per solve: median, min, max of the per-pass means over ${r.repeat} passes)`);
    lines.push(`${'solver'.padEnd(w)} ${'median'.padStart(9)} ${'min'.padStart(9)} ${'max'.padStart(9)}  note`);
    for (const row of rows) {
      lines.push(
        `${row.name.padEnd(w)} ${fmt(row.median_ns).padStart(9)} ${fmt(row.min_ns).padStart(9)} ${fmt(row.max_ns).padStart(9)}  ${row.note}`,
      );
    }
  }
  lines.push(`\nmachine: ${r.machine.cpu || 'unknown CPU'}, ${r.machine.platform}, Node ${r.machine.node}`);
  lines.push(
    `versions: ${Object.entries(r.versions)
      .map(([k, v]) => `${k} ${v}`)
      .join(', ')}`,
  );
  return `${lines.join('\n')}\n`;
}

export function formatJson(r: BenchResult): string {
  // Plot data stays out of the JSON rows (it is in report.html).
  const rows = r.rows.map(({ error_hist: _e, time_hist: _t, ...row }) => row);
  return `${JSON.stringify({ ...r, rows })}\n`;
}

function table(rows: BenchRow[], cols: [string, (row: BenchRow) => string][]): string {
  const head = cols.map(([h]) => `<th>${esc(h)}</th>`).join('');
  const body = rows.map((row) => `<tr>${cols.map(([, f]) => `<td>${esc(f(row))}</td>`).join('')}</tr>`).join('\n');
  return `<table><thead><tr>${head}</tr></thead><tbody>${body}</tbody></table>`;
}

// The P3P bench's section per dataset: Tables 1-2 and Fig. 2a/2b.
function p3pSections(r: BenchResult): string[] {
  const errorLabels: string[] = [];
  for (let l = ERROR_BINS.from; l < ERROR_BINS.to - 1e-9; l += ERROR_BINS.step) errorLabels.push(l.toFixed(2));
  errorLabels.push('fail');
  const timeLabels: string[] = [];
  for (let l = TIME_BINS.from; l < TIME_BINS.to - 1e-9; l += TIME_BINS.step) timeLabels.push(l.toFixed(2));
  return datasets(r).map((ds, d) => {
    const rows = r.rows.filter((row) => row.dataset === ds);
    const t1 = table(rows, [
      ['solver', (x) => x.name],
      ['samples', (x) => String(x.samples)],
      ['mean ns', (x) => fmt(x.mean_ns)],
      ['successes', (x) => int(x.successes)],
      [
        'failures',
        (x) =>
          int(x.failures) +
          (x.failures_on_peer_samples
            ? ` (${x.failures_on_peer_samples.failures} in the first ${x.failures_on_peer_samples.samples})`
            : ''),
      ],
      ['scale-free failures', (x) => int(x.scale_free_failures)],
      ['unique', (x) => int(x.unique)],
      ['duplicates', (x) => int(x.duplicates)],
      ['invalid', (x) => int(x.invalid)],
      ['note', (x) => x.note],
    ]);
    const t2 = table(rows, [
      ['solver', (x) => x.name],
      ['median ns', (x) => fmt(x.median_ns)],
      ['min ns', (x) => fmt(x.min_ns)],
      ['max ns', (x) => fmt(x.max_ns)],
    ]);
    const errSets = rows.filter((x) => x.error_hist).map((x) => ({ label: x.name, data: x.error_hist }));
    const timeSets = rows.filter((x) => x.time_hist).map((x) => ({ label: x.name, data: x.time_hist }));
    return `<section><h2>${esc(ds)}</h2>
<h3>Table 1 (mean of ${r.repeat} passes, one timer around the whole loop)</h3>${t1}
<h3>Table 2 (per-pass means over ${r.repeat} passes)</h3>${t2}
<div class="plots"><figure><canvas id="err${d}"></canvas><figcaption>Fig. 2a: likelihood of log10 pose error (failures, error &gt; 1e-6 or no pose, at the right)</figcaption></figure>
<figure><canvas id="time${d}"></canvas><figcaption>Fig. 2b: distribution of per-sample time, log10 ns (single solves, each timed alone)</figcaption></figure></div>
<script>plot('err${d}', ${JSON.stringify(errorLabels)}, ${JSON.stringify(errSets)}, 'log10 error');
plot('time${d}', ${JSON.stringify(timeLabels)}, ${JSON.stringify(timeSets)}, 'log10 ns');</script></section>`;
  });
}

/**
 * report.html: the P3P tables and Fig. 2a/2b per dataset, then the PnP bench's tables and
 * plots, then the square-marker bench's (any may be absent), drawn by Chart.js (inlined).
 */
export function formatHtml(r: BenchResult | null, pnp?: PnpBenchResult, marker?: MarkerBenchResult): string {
  let chartJs: string;
  try {
    // The UMD build sits beside the CommonJS entry (the exports map does not expose it).
    const main = createRequire(import.meta.url).resolve('chart.js');
    chartJs = readFileSync(path.join(path.dirname(main), 'chart.umd.min.js'), 'utf8');
  } catch {
    throw new ReportError('report.html needs chart.js (npm install -D chart.js)');
  }
  return `<!doctype html><html><head><meta charset="utf-8"><title>lambdatwist bench</title>
<style>body{font-family:system-ui,sans-serif;margin:2em;max-width:1200px}table{border-collapse:collapse;margin:.5em 0}
td,th{border:1px solid #ccc;padding:.2em .5em;text-align:right}td:first-child,th:first-child,td:last-child{text-align:left}
.plots{display:flex;gap:1em}figure{flex:1;margin:0}</style>
<script>${chartJs}</script>
<script>const colors=['#1f77b4','#ff7f0e','#2ca02c','#d62728','#9467bd','#8c564b','#e377c2','#7f7f7f','#bcbd22','#17becf'];
function plot(id, labels, sets, x){new Chart(document.getElementById(id),{type:'line',data:{labels,datasets:sets.map((s,i)=>({label:s.label,data:s.data,borderColor:colors[i%10],backgroundColor:colors[i%10],pointRadius:0,borderWidth:1.5,stepped:true}))},options:{animation:false,scales:{x:{title:{display:true,text:x}},y:{type:'logarithmic',title:{display:true,text:'fraction of samples'}}}}});}
${PNP_CHART_SCRIPT}</script>
</head><body><h1>lambdatwist bench</h1>
${
  r
    ? `<p>seed ${r.seed}, ${r.repeat} passes; ${esc(r.machine.cpu)}, ${esc(r.machine.platform)}, Node ${esc(r.machine.node)};
${esc(
  Object.entries(r.versions)
    .map(([k, v]) => `${k} ${v}`)
    .join(', '),
)}</p>`
    : ''
}
${(r ? p3pSections(r) : []).join('\n')}
${pnp ? formatPnpHtmlSection(pnp) : ''}
${marker ? formatMarkerHtmlSection(marker) : ''}
</body></html>
`;
}

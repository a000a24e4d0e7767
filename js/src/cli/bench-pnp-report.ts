// Output of lambdatwist bench-pnp: the text table, the JSON object of the issue (cases[].rows[]
// with name, trials, success, median_rot_deg, median_ms, ...) and the report.html section.
import { num, type PnpBenchResult, type PnpRow } from './bench-pnp.js';

const pct = (v: number | undefined) => (v === undefined ? '-' : `${(100 * v).toFixed(1)}%`);

const COLUMNS: [string, (r: PnpRow) => string][] = [
  ['success', (r) => pct(r.success)],
  ['rot p50°', (r) => num(r.median_rot_deg, 3)],
  ['rot p90°', (r) => num(r.p90_rot_deg, 3)],
  ['pos p50', (r) => num(r.median_pos_rel, 4)],
  ['pos p90', (r) => num(r.p90_pos_rel, 4)],
  ['recall', (r) => num(r.recall, 3)],
  ['precision', (r) => num(r.precision, 3)],
  ['ms p50', (r) => num(r.median_ms, 3)],
  ['ms mean', (r) => num(r.mean_ms, 3)],
];

function header(r: PnpBenchResult): string {
  const m = r.machine;
  return (
    `PnP bench (issue 7): ${r.trials} trials per case, seed ${r.seed}, threshold ${r.threshold_px} px; success: rotation < 5° and ` +
    `camera centre < 5% of the distance; pos = centre error / distance; recall, precision: mean per trial of the inlier mask vs the ` +
    `true one; ms per call, timed around the call\nmachine: ${m.cpu || 'unknown CPU'} (${m.cores} cores), ${m.platform}, Node ${m.node}; ` +
    `load average (1, 5, 15 min) at start ${m.loadavg_start.map((v) => v.toFixed(2)).join(' ')}, at end ${m.loadavg_end.map((v) => v.toFixed(2)).join(' ')}`
  );
}

export function formatPnpText(r: PnpBenchResult): string {
  const lines = [`\n${header(r)}`];
  for (const c of r.cases) {
    const w = Math.max(...c.rows.map((row) => row.name.length), 6);
    lines.push(`\n${c.name}`);
    lines.push(`${'estimator'.padEnd(w)} ${COLUMNS.map(([h]) => h.padStart(9)).join(' ')}`);
    for (const row of c.rows) {
      const cells =
        row.success === undefined ? `  ${row.note}` : ` ${COLUMNS.map(([, f]) => f(row).padStart(9)).join(' ')}`;
      lines.push(`${row.name.padEnd(w)}${cells}`);
    }
  }
  lines.push('\nissue 7 targets (lambdatwist wasm):');
  for (const t of r.targets)
    lines.push(`  ${t.met === null ? 'n/a ' : t.met ? 'met ' : 'MISS'} ${t.case}: ${t.target} (${t.value})`);
  lines.push(
    `\nversions: ${Object.entries(r.versions)
      .map(([k, v]) => `${k} ${v}`)
      .join(', ')}`,
  );
  return `${lines.join('\n')}\n`;
}

export function formatPnpJson(r: PnpBenchResult): string {
  return `${JSON.stringify(r)}\n`;
}

/** HTML-escapes text for report.html (element content and quoted attribute values). */
export function esc(s: string): string {
  return s.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c] as string);
}

/**
 * The PnP section of report.html: one table per case and two bar charts (success and median ms
 * per case, one bar per estimator). Needs the page's Chart.js and its `colors` array.
 */
export function formatPnpHtmlSection(r: PnpBenchResult): string {
  const tables = r.cases.map((c) => {
    const head = ['estimator', ...COLUMNS.map(([h]) => h), 'note'].map((h) => `<th>${esc(h)}</th>`).join('');
    const body = c.rows
      .map(
        (row) =>
          `<tr><td>${esc(row.name)}</td>${COLUMNS.map(([, f]) => `<td>${esc(f(row))}</td>`).join('')}<td>${esc(row.note)}</td></tr>`,
      )
      .join('\n');
    return `<h3>${esc(c.name)}</h3><table><thead><tr>${head}</tr></thead><tbody>${body}</tbody></table>`;
  });
  const names = [...new Set(r.cases.flatMap((c) => c.rows.map((row) => row.name)))];
  const series = (f: (row: PnpRow) => number | null | undefined) =>
    names.map((name) => ({
      label: name,
      data: r.cases.map((c) => {
        const v = f(c.rows.find((row) => row.name === name) ?? ({} as PnpRow));
        return v === undefined || v === null ? null : v;
      }),
    }));
  const labels = JSON.stringify(r.cases.map((c) => c.name));
  const targets = r.targets
    .map(
      (t) =>
        `<tr><td>${esc(t.case)}</td><td>${esc(t.target)}</td><td>${esc(t.value)}</td><td>${t.met === null ? 'n/a' : t.met ? 'met' : 'MISSED'}</td></tr>`,
    )
    .join('\n');
  return `<section><h2>Robust pose (PnP) bench</h2><p>${esc(header(r))}</p>
${tables.join('\n')}
<h3>Issue 7 targets (lambdatwist wasm)</h3><table><thead><tr><th>case</th><th>target</th><th>value (ours vs theirs)</th><th></th></tr></thead><tbody>${targets}</tbody></table>
<div class="plots"><figure><canvas id="pnpSuccess"></canvas><figcaption>success per case (fraction of ${r.trials} trials)</figcaption></figure>
<figure><canvas id="pnpMs"></canvas><figcaption>median ms per call per case (log scale)</figcaption></figure></div>
<script>bars('pnpSuccess', ${labels}, ${JSON.stringify(series((row) => row.success))}, 'linear', 'success');
bars('pnpMs', ${labels}, ${JSON.stringify(series((row) => row.median_ms))}, 'logarithmic', 'median ms');</script></section>`;
}

/** The script report.html needs for formatPnpHtmlSection's charts. */
export const PNP_CHART_SCRIPT = `function bars(id, labels, sets, yType, y){new Chart(document.getElementById(id),{type:'bar',data:{labels,datasets:sets.map((s,i)=>({label:s.label,data:s.data,backgroundColor:colors[i%10]}))},options:{animation:false,scales:{y:{type:yType,title:{display:true,text:y}}}}});}`;

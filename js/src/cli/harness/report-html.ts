// report.html: the benches' sections in one page, with Chart.js inlined and the two chart kinds
// the sections draw: plot() (stepped lines, log y: Fig. 2a/2b) and bars() (one bar per row and
// group).
import { readFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import path from 'node:path';

export class ReportError extends Error {}

const CHARTS = `const colors=['#1f77b4','#ff7f0e','#2ca02c','#d62728','#9467bd','#8c564b','#e377c2','#7f7f7f','#bcbd22','#17becf'];
function plot(id, labels, sets, x){new Chart(document.getElementById(id),{type:'line',data:{labels,datasets:sets.map((s,i)=>({label:s.label,data:s.data,borderColor:colors[i%10],backgroundColor:colors[i%10],pointRadius:0,borderWidth:1.5,stepped:true}))},options:{animation:false,scales:{x:{title:{display:true,text:x}},y:{type:'logarithmic',title:{display:true,text:'fraction of samples'}}}}});}
function bars(id, labels, sets, yType, y){new Chart(document.getElementById(id),{type:'bar',data:{labels,datasets:sets.map((s,i)=>({label:s.label,data:s.data,backgroundColor:colors[i%10]}))},options:{animation:false,scales:{y:{type:yType,title:{display:true,text:y}}}}});}`;

/** The page, with the sections in order (each a `<section>`, or any HTML). */
export function reportHtml(sections: string[]): string {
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
<script>${CHARTS}</script>
</head><body><h1>lambdatwist bench</h1>
${sections.join('\n')}
</body></html>
`;
}

/**
 * A bar chart's data sets: one per row name (in the order the names first appear), one value per
 * group (null where the group has no such row or no value).
 */
export function barSeries<Row extends { name: string }, G>(
  groups: G[],
  rowsOf: (g: G) => Row[],
  value: (row: Row) => number | null | undefined,
): { label: string; data: (number | null)[] }[] {
  const names = [...new Set(groups.flatMap((g) => rowsOf(g).map((row) => row.name)))];
  return names.map((name) => ({
    label: name,
    data: groups.map((g) => {
      const row = rowsOf(g).find((r) => r.name === name);
      return row ? (value(row) ?? null) : null;
    }),
  }));
}

/** One bar chart of a section: a value per row (a bar each) in every group. */
export interface BarChart<Row> {
  /** The canvas's id. */
  id: string;
  /** The figure's caption (HTML). */
  caption: string;
  /** The y axis's title. */
  axis: string;
  value: (row: Row) => number | null | undefined;
  /** A logarithmic y axis (else linear). */
  log?: boolean;
}

/** A section's bar charts side by side, each over the groups (labelled `labels`), and the script that draws them. */
export function barCharts<Row extends { name: string }, G>(
  groups: G[],
  rowsOf: (g: G) => Row[],
  labels: string[],
  charts: BarChart<Row>[],
): string {
  const figures = charts.map(
    (c) => `<figure><canvas id="${c.id}"></canvas><figcaption>${c.caption}</figcaption></figure>`,
  );
  const draws = charts.map((c) => {
    const series = JSON.stringify(barSeries(groups, rowsOf, c.value));
    return `bars('${c.id}', ${JSON.stringify(labels)}, ${series}, '${c.log ? 'logarithmic' : 'linear'}', '${c.axis}');`;
  });
  return `<div class="plots">${figures.join('\n')}</div>\n<script>${draws.join('\n')}</script>`;
}

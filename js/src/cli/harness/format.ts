// The formatting every bench's output shares: numbers and rates, aligned text tables, HTML
// tables, and the machine and versions lines.
import { barCharts, type BarChart } from './report-html.js';
import type { BenchMachine } from './session.js';

/** A number with `digits` decimals; null (no finite value) is 'inf', undefined (not measured) '-'. */
export const num = (v: number | null | undefined, digits: number) =>
  v === null ? 'inf' : v === undefined ? '-' : v.toFixed(digits);

/** A fraction as a percentage with `digits` decimals; null and undefined as in `num`. */
export const pct = (v: number | null | undefined, digits: number) =>
  v === null ? 'inf' : v === undefined ? '-' : `${(100 * v).toFixed(digits)}%`;

/** HTML-escapes text for report.html (element content and quoted attribute values). */
export function esc(s: string): string {
  return s.replace(/[&<>"]/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;' })[c] as string);
}

/** A column of a table: its header and its cell per row (and, in text, its width). */
export type Column<Row> = [header: string, cell: (row: Row) => string, width?: number];

/** The median rotation error's column (deg). */
export const ROT_P50: Column<{ median_rot_deg?: number | null }> = ['rot p50°', (r) => num(r.median_rot_deg, 3)];
/** The 90th percentile rotation error's column (deg). */
export const ROT_P90: Column<{ p90_rot_deg?: number | null }> = ['rot p90°', (r) => num(r.p90_rot_deg, 3)];

/** The columns of the median and the mean time per call, in µs ('us': median_us, mean_us) or ms. */
export function timeColumns<Unit extends 'us' | 'ms'>(
  unit: Unit,
  digits: number,
): Column<Partial<Record<`median_${Unit}` | `mean_${Unit}`, number>>>[] {
  const shown = unit === 'us' ? 'µs' : 'ms';
  return [
    [`${shown} p50`, (r) => num(r[`median_${unit}`], digits)],
    [`${shown} mean`, (r) => num(r[`mean_${unit}`], digits)],
  ];
}

/**
 * An aligned text table, one line per row: the row's name padded to the longest (at least
 * `minWidth`), then each column right-aligned in its width (`width` where the column gives none),
 * then `tail(row)`. A row for which `ran` is false shows no cells (its tail says why).
 */
export function textTable<Row extends { name: string }>(
  rows: Row[],
  o: {
    nameHeader: string;
    minWidth: number;
    width?: number;
    columns: Column<Row>[];
    headTail?: string;
    ran?: (row: Row) => boolean;
    tail?: (row: Row) => string;
  },
): string[] {
  const w = Math.max(...rows.map((row) => row.name.length), o.minWidth);
  const cells = (f: (c: Column<Row>) => string) => o.columns.map((c) => ` ${f(c).padStart(c[2] ?? o.width ?? 0)}`);
  const lines = [`${o.nameHeader.padEnd(w)}${cells(([h]) => h).join('')}${o.headTail ?? ''}`];
  for (const row of rows) {
    const shown = (o.ran?.(row) ?? true) ? cells(([, f]) => f(row)).join('') : '';
    lines.push(`${row.name.padEnd(w)}${shown}${o.tail?.(row) ?? ''}`);
  }
  return lines;
}

/** An HTML table of the rows, every cell escaped. */
export function htmlTable<Row>(rows: Row[], columns: Column<Row>[]): string {
  const head = columns.map(([h]) => `<th>${esc(h)}</th>`).join('');
  const body = rows.map((row) => `<tr>${columns.map(([, f]) => `<td>${esc(f(row))}</td>`).join('')}</tr>`).join('\n');
  return `<table><thead><tr>${head}</tr></thead><tbody>${body}</tbody></table>`;
}

/** "k v, k v" of the versions a bench used. */
export function versionsText(versions: Record<string, string>): string {
  return Object.entries(versions)
    .map(([k, v]) => `${k} ${v}`)
    .join(', ');
}

/** The machine a bench ran on, with the load average at its start and end. */
export function machineText(m: BenchMachine): string {
  const load = (l: number[]) => l.map((v) => v.toFixed(2)).join(' ');
  return (
    `machine: ${m.cpu || 'unknown CPU'} (${m.cores} cores), ${m.platform}, Node ${m.node}; ` +
    `load average (1, 5, 15 min) at start ${load(m.loadavg_start)}, at end ${load(m.loadavg_end)}`
  );
}

/**
 * A figure of one group of a bench (a case, a sigma): lambdatwist's against a peer's or a
 * bound's ("a vs b"), for the reader to weigh (the tests hold lambdatwist to its figures).
 */
export interface Comparison {
  group: string;
  figure: string;
  value: string;
}

/**
 * The comparisons of every group (named by `name`), skipping those a missing row leaves without
 * a value: `compare` adds a group's figures, given its row of a solver where that row ran.
 */
export function groupComparisons<G extends { rows: Row[] }, Row extends { solver: string }>(
  groups: readonly G[],
  name: (g: G) => string,
  ran: (row: Row) => boolean,
  compare: (
    add: (figure: string, value: string | null) => void,
    row: (solver: string) => Row | undefined,
    g: G,
  ) => void,
): Comparison[] {
  const list: Comparison[] = [];
  for (const g of groups) {
    const group = name(g);
    const add = (figure: string, value: string | null) => value !== null && list.push({ group, figure, value });
    compare(add, (solver) => g.rows.find((r) => r.solver === solver && ran(r)), g);
  }
  return list;
}

/**
 * "a vs b" of one figure of two rows (lambdatwist's first), with its unit; for times (`faster`)
 * also how many times faster or slower the first is. Null where either is missing.
 */
export function versus(
  a: number | null | undefined,
  b: number | null | undefined,
  format: (v: number | null) => string,
  unit = '',
  faster = false,
): string | null {
  if (a === undefined || b === undefined) return null;
  const speed =
    !faster || !a || !b ? '' : a <= b ? ` (${(b / a).toFixed(1)}x faster)` : ` (${(a / b).toFixed(1)}x slower)`;
  return `${format(a)}${unit} vs ${format(b)}${unit}${speed}`;
}

/** The comparisons as text lines under a heading (none if there are none). */
export function comparisonsText(heading: string, list: Comparison[]): string[] {
  if (!list.length) return [];
  return [`\n${heading}:`, ...list.map((c) => `  ${c.group}: ${c.figure}: ${c.value}`)];
}

/** The comparisons as an HTML table under a heading ('' if there are none). */
export function comparisonsHtml(heading: string, list: Comparison[]): string {
  if (!list.length) return '';
  return `<h3>${esc(heading)}</h3>${htmlTable(list, [
    ['', (c) => c.group],
    ['figure', (c) => c.figure],
    ['value', (c) => c.value],
  ])}`;
}

/** The rows of one group of a bench (a case, a sigma) under its heading, and its label in the charts. */
export type GroupRows<Row> = { heading: string; label: string; rows: Row[] };

/** A sigma's name in the progress labels, the stderr lines, the comparisons and the charts. */
export const sigmaName = (sigma: number) => `sigma ${sigma} px`;

/** The groups of a bench of noise levels: "sigma = 0.3 px" over the tables, sigmaName in the charts. */
export function sigmaGroups<Row>(sigmas: readonly { sigma: number; rows: Row[] }[]): GroupRows<Row>[] {
  return sigmas.map((s) => ({ heading: `sigma = ${s.sigma} px`, label: sigmaName(s.sigma), rows: s.rows }));
}

/** What the result of every bench of trials holds beside its counts and its groups. */
export interface TrialResult {
  seed: number;
  machine: BenchMachine;
  versions: Record<string, string>;
  /** lambdatwist's figures against its peers' and bounds', per group. */
  comparisons: Comparison[];
}

/**
 * What the text and the report.html section of a bench of trials show: its header (what it
 * measured; the machine follows it), a table per group (a row that did not run shows its note
 * instead of its cells), the comparisons, the notes of the first group's rows (where the tables
 * leave them out), the versions; in report.html then the bar charts.
 */
export interface TrialReport<Row> {
  /** The section's heading in report.html. */
  title: string;
  header: string;
  groups: GroupRows<Row>[];
  columns: Column<Row>[];
  /** The text tables: the name column's least width, the cells' width. */
  minWidth: number;
  width: number;
  /** The comparisons' heading. */
  comparisons: string;
  notes: boolean;
  /** Bar charts of the groups, a bar per row. */
  charts: BarChart<Row>[];
}

/** A bench's report of a result, and whether a row ran (one that did not has a note saying why). */
export interface TrialReporter<Result, Row> {
  report(r: Result): TrialReport<Row>;
  ran(row: Row): boolean;
}

// The header and the machine it ran on.
const headerText = (header: string, result: TrialResult) => `${header}\n${machineText(result.machine)}`;

/** A bench's text output of a result. */
export function trialReportText<Result extends TrialResult, Row extends { name: string; note: string }>(
  b: TrialReporter<Result, Row>,
  result: Result,
): string {
  const r = b.report(result);
  const lines = [`\n${headerText(r.header, result)}`];
  for (const g of r.groups) {
    lines.push(`\n${g.heading}`);
    lines.push(
      ...textTable(g.rows, {
        nameHeader: 'estimator',
        minWidth: r.minWidth,
        width: r.width,
        columns: r.columns,
        ran: b.ran,
        tail: (row) => (b.ran(row) ? '' : `  ${row.note}`),
      }),
    );
  }
  lines.push(...comparisonsText(r.comparisons, result.comparisons));
  if (r.notes) lines.push('\nnotes:', ...(r.groups[0]?.rows ?? []).map((row) => `  ${row.name}: ${row.note}`));
  lines.push(`\nversions: ${versionsText(result.versions)}`);
  return `${lines.join('\n')}\n`;
}

/** A bench's report.html section of a result: its title, the header, the tables with the notes, the comparisons, the charts. */
export function trialReportHtml<Result extends TrialResult, Row extends { name: string; note: string }>(
  b: TrialReporter<Result, Row>,
  result: Result,
): string {
  const r = b.report(result);
  const columns: Column<Row>[] = [['estimator', (row) => row.name], ...r.columns, ['note', (row) => row.note]];
  const tables = r.groups.map((g) => `<h3>${esc(g.heading)}</h3>${htmlTable(g.rows, columns)}`).join('\n');
  const labels = r.groups.map((g) => g.label);
  return `<section><h2>${esc(r.title)}</h2><p>${esc(headerText(r.header, result))}</p>
${tables}
${comparisonsHtml(r.comparisons, result.comparisons)}
${barCharts(r.groups, (g) => g.rows, labels, r.charts)}</section>`;
}

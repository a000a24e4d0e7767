// What a bench of trials reports: its result's common part, its text and its report.html
// section (a table per group, the comparisons of lambdatwist against its peers, the notes, the
// versions, the bar charts), and the groups of a bench of noise levels.
import { esc, htmlTable, machineText, textTable, versionsText, type Column } from './format.js';
import { barCharts, type BarChart } from './report-html.js';
import type { BenchMachine } from './session.js';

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
export const sigmaName = (g: { sigma: number }) => `sigma ${g.sigma} px`;

/** The groups of a bench of noise levels: "sigma = 0.3 px" over the tables, sigmaName in the charts. */
export function sigmaGroups<Row>(sigmas: readonly { sigma: number; rows: Row[] }[]): GroupRows<Row>[] {
  return sigmas.map((s) => ({ heading: `sigma = ${s.sigma} px`, label: sigmaName(s), rows: s.rows }));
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

// The formatting every bench's output shares: numbers and rates, aligned text tables, HTML
// tables, and the machine and versions lines.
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

/** Collects comparisons, skipping those a missing row leaves without a value. */
export function comparisons(): { add(group: string, figure: string, value: string | null): void; list: Comparison[] } {
  const list: Comparison[] = [];
  return { add: (group, figure, value) => value !== null && list.push({ group, figure, value }), list };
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

/** The rows of one group of a bench (a case, a sigma) under its heading. */
export type GroupRows<Row> = { heading: string; rows: Row[] };

/**
 * What the text and the report.html section of a bench of trials show: its header (what it
 * measured, on which machine), a table per group (a row for which `ran` is false shows its note
 * instead of its cells), the comparisons, the notes of `notes` (when the tables leave them out),
 * the versions.
 */
export interface TrialReport<Row extends { name: string; note: string }> {
  header: string;
  groups: GroupRows<Row>[];
  columns: Column<Row>[];
  /** The text tables: the name column's least width, the cells' width. */
  minWidth: number;
  width: number;
  ran: (row: Row) => boolean;
  comparisons: { heading: string; list: Comparison[] };
  notes?: Row[];
  versions: Record<string, string>;
}

export function trialReportText<Row extends { name: string; note: string }>(r: TrialReport<Row>): string {
  const lines = [`\n${r.header}`];
  for (const g of r.groups) {
    lines.push(`\n${g.heading}`);
    lines.push(
      ...textTable(g.rows, {
        nameHeader: 'estimator',
        minWidth: r.minWidth,
        width: r.width,
        columns: r.columns,
        ran: r.ran,
        tail: (row) => (r.ran(row) ? '' : `  ${row.note}`),
      }),
    );
  }
  lines.push(...comparisonsText(r.comparisons.heading, r.comparisons.list));
  if (r.notes) lines.push('\nnotes:', ...r.notes.map((row) => `  ${row.name}: ${row.note}`));
  lines.push(`\nversions: ${versionsText(r.versions)}`);
  return `${lines.join('\n')}\n`;
}

/** The report.html section: its title, the header, the tables with the notes, the comparisons, then `charts`. */
export function trialReportHtml<Row extends { name: string; note: string }>(
  r: TrialReport<Row>,
  title: string,
  charts: string,
): string {
  const columns: Column<Row>[] = [['estimator', (row) => row.name], ...r.columns, ['note', (row) => row.note]];
  const tables = r.groups.map((g) => `<h3>${esc(g.heading)}</h3>${htmlTable(g.rows, columns)}`).join('\n');
  return `<section><h2>${esc(title)}</h2><p>${esc(r.header)}</p>
${tables}
${comparisonsHtml(r.comparisons.heading, r.comparisons.list)}
${charts}</section>`;
}

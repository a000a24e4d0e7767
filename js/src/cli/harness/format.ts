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

/** The rows of one group of a bench (a case, a sigma) under its heading. */
export type GroupRows<Row> = { heading: string; rows: Row[] };

/**
 * The text tables of a bench of trials: per group its heading, then a line per row (a row for
 * which `ran` is false: its note instead of its cells).
 */
export function groupTablesText<Row extends { name: string; note: string }>(
  groups: GroupRows<Row>[],
  o: { columns: Column<Row>[]; minWidth: number; width: number; ran: (row: Row) => boolean },
): string[] {
  return groups.flatMap((g) => [
    `\n${g.heading}`,
    ...textTable(g.rows, {
      nameHeader: 'estimator',
      minWidth: o.minWidth,
      width: o.width,
      columns: o.columns,
      ran: o.ran,
      tail: (row) => (o.ran(row) ? '' : `  ${row.note}`),
    }),
  ]);
}

/** The same tables in HTML, one per group under its heading, with the rows' notes. */
export function groupTablesHtml<Row extends { name: string; note: string }>(
  groups: GroupRows<Row>[],
  columns: Column<Row>[],
): string {
  const all: Column<Row>[] = [['estimator', (row) => row.name], ...columns, ['note', (row) => row.note]];
  return groups.map((g) => `<h3>${esc(g.heading)}</h3>${htmlTable(g.rows, all)}`).join('\n');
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

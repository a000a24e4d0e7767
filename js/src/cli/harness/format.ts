// The formatting every bench's output shares: numbers and rates, the columns several tables
// show alike, aligned text tables, HTML tables, and the machine and versions lines.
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

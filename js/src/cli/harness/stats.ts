// The statistics the benches compute in JS (the accuracy figures come from the core's scorers):
// the summary of a row's timed passes, and log10 histograms for report.html's plots.

/** Mean, median (of the middle two when even), min and max of the passes' ns per solve. */
export function passStats(passes: number[]) {
  const sorted = [...passes].sort((a, b) => a - b);
  const mid = sorted.length >> 1;
  return {
    mean_ns: passes.reduce((a, b) => a + b, 0) / passes.length,
    median_ns: sorted.length % 2 ? sorted[mid] : 0.5 * (sorted[mid - 1] + sorted[mid]),
    min_ns: sorted[0],
    max_ns: sorted[sorted.length - 1],
  };
}

/** Bins of log10(value): [from, to) in steps of `step`. */
export type LogBins = { from: number; to: number; step: number };

/**
 * The fraction of the values per bin of log10(value) (the ends clamped into the first and last
 * bins); with `failAbove`, values above it (or NaN) go to one more bin at the end instead.
 */
export function histogram(values: ArrayLike<number>, bins: LogBins, failAbove?: number): number[] {
  const n = Math.round((bins.to - bins.from) / bins.step);
  const withFailures = failAbove !== undefined;
  const h = new Array(n + (withFailures ? 1 : 0)).fill(0);
  for (let i = 0; i < values.length; ++i) {
    const v = values[i];
    if (withFailures && !(v <= failAbove)) {
      h[n] += 1;
      continue;
    }
    const l = v > 0 ? Math.log10(v) : bins.from;
    const b = Math.min(n - 1, Math.max(0, Math.floor((l - bins.from) / bins.step)));
    h[b] += 1;
  }
  return h.map((c) => c / Math.max(1, values.length));
}

/** The labels of the bins (their lower ends), and 'fail' for the failures' bin. */
export function binLabels(bins: LogBins, withFailures: boolean): string[] {
  const labels: string[] = [];
  for (let l = bins.from; l < bins.to - 1e-9; l += bins.step) labels.push(l.toFixed(2));
  if (withFailures) labels.push('fail');
  return labels;
}

// How npm test counts one vitest run: from its JSON report and its exit status.
//
// vitest's own counts are of tests, so a file that fails outside every test (it throws on
// import, a beforeAll/afterAll hook throws, it defines no test) adds nothing to them while
// vitest exits 1. Here every such file counts as one failure, a skipped or pending test as one
// failure, and a non-zero exit that nothing in the report explains (an unhandled error, a
// crash of a worker) as one more. A missing or unreadable report is an error for the caller.
import { spawnSync } from 'node:child_process';
import { readFileSync, rmSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

/**
 * @param {string} reportFile vitest's --reporter=json output
 * @param {number | null} status vitest's exit status (null: killed by a signal)
 * @returns {{ passed: number, failed: number, problems: string[] }}
 */
export function countVitest(reportFile, status) {
  let report;
  try {
    report = JSON.parse(readFileSync(reportFile, 'utf8'));
  } catch (e) {
    throw new Error(`vitest (exit ${status}) left no readable JSON report: ${e.message}`);
  }
  const problems = [];
  let passed = 0;
  let failed = 0;
  const files = Array.isArray(report.testResults) ? report.testResults : [];
  for (const file of files) {
    const tests = file.assertionResults ?? [];
    let failedHere = 0;
    for (const t of tests) {
      if (t.status === 'passed') passed += 1;
      else if (t.status === 'failed') failedHere += 1;
      else {
        failedHere += 1;
        problems.push(`${file.name}: test "${t.fullName ?? t.title}" was ${t.status}: counted as failed`);
      }
    }
    failed += failedHere;
    // A file whose failure no single test carries: it could not run (import, hook, no test).
    if ((file.status !== 'passed' || tests.length === 0) && failedHere === 0) {
      failed += 1;
      const why = String(file.message || 'no test ran').split('\n')[0];
      problems.push(`${file.name}: the file failed outside its tests (${why}): counted as one failure`);
    }
  }
  if (files.length === 0) {
    failed += 1;
    problems.push('vitest ran no test file: counted as one failure');
  }
  if (status !== 0 && failed === 0) {
    failed += 1;
    problems.push(`vitest exited with ${status} although every test passed: counted as one failure`);
  }
  return { passed, failed, problems };
}

/**
 * Runs `vitest run` (from this checkout's node_modules) with its default and JSON reporters and
 * counts it as above: npm test's vitest suite, and tests/node/test-runner.test.ts on fixtures.
 * `env`: variables added to this process's for the run.
 * @param {{ out: string, args?: string[], stdio?: 'inherit' | 'pipe', env?: Record<string, string> }} o
 */
export function runVitest({ out, args = [], stdio = 'inherit', env = {} }) {
  rmSync(out, { force: true });
  const vitest = path.join(root, 'node_modules', 'vitest', 'vitest.mjs');
  const r = spawnSync(
    process.execPath,
    [vitest, 'run', ...args, '--reporter=default', '--reporter=json', `--outputFile.json=${out}`],
    { cwd: root, stdio, encoding: 'utf8', env: { ...process.env, ...env, NO_COLOR: '1' } },
  );
  return { status: r.status, ...countVitest(out, r.status) };
}

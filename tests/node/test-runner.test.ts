// npm test's vitest counting (scripts/vitest-count.mjs, the code scripts/test.mjs runs): a file
// that fails outside its tests, a skipped test and a non-zero exit all count as failures, so
// that no broken file disappears from "N passed, N failed". Runs vitest on the fixtures in
// tests/runner-fixtures/ (their own config, not in the main include).
import { describe, expect, it } from 'vitest';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
// @ts-expect-error: a plain .mjs script without types
import { countVitest, runVitest } from '../../scripts/vitest-count.mjs';

// Not helpers.ts: this file must run even where dist/ was not built.
const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..', '..');
const tempDir = () => mkdtempSync(path.join(tmpdir(), 'lambdatwist-runner-'));

type Count = { status: number | null; passed: number; failed: number; problems: string[] };
const config = path.join(root, 'tests', 'runner-fixtures', 'vitest.config.ts');

function run(...files: string[]): Count {
  const out = path.join(tempDir(), 'vitest.json');
  return runVitest({ out, args: ['--config', config, ...files.map((f) => `${f}.fixture.ts`)], stdio: 'pipe' });
}

describe('npm test counts vitest honestly', () => {
  it('a clean file: exit 0, its tests passed, none failed', () => {
    const c = run('passes');
    expect(c.status).toBe(0);
    expect([c.passed, c.failed]).toEqual([2, 0]);
  });

  it('a failed test counts once', () => {
    const c = run('passes', 'fails');
    expect(c.status).not.toBe(0);
    expect([c.passed, c.failed]).toEqual([3, 1]);
  });

  // vitest's own JSON says numFailedTests 0 for each of these, and exits 1.
  for (const [file, what, why] of [
    ['throws-on-import', 'throws on import', /throws on import/],
    ['throws-in-afterall', 'throws in afterAll', /throws in afterAll/],
    ['no-test', 'defines no test', /No test suite found/],
  ] as const) {
    it(`a file that ${what} counts as one failure`, () => {
      const c = run('passes', file);
      expect(c.status).not.toBe(0);
      expect(c.failed).toBe(1);
      expect(c.passed).toBe(file === 'throws-in-afterall' ? 3 : 2);
      expect(c.problems.join('\n')).toMatch(why);
    });
  }

  it('a skipped test counts as failed', () => {
    const c = run('skips');
    expect([c.passed, c.failed]).toEqual([1, 1]);
  });

  it('all at once', () => {
    const c = run();
    expect(c.status).not.toBe(0);
    expect([c.passed, c.failed]).toEqual([5, 5]);
  });

  it('a non-zero exit that the report does not explain is a failure; no report is an error', () => {
    const dir = tempDir();
    const file = path.join(dir, 'report.json');
    writeFileSync(
      file,
      JSON.stringify({
        testResults: [
          { name: 'a', status: 'passed', message: '', assertionResults: [{ status: 'passed', title: 'x' }] },
        ],
      }),
    );
    expect(countVitest(file, 0)).toMatchObject({ passed: 1, failed: 0 });
    expect(countVitest(file, 1)).toMatchObject({ passed: 1, failed: 1 });
    expect(countVitest(file, null)).toMatchObject({ passed: 1, failed: 1 });
    writeFileSync(file, JSON.stringify({ testResults: [] }));
    expect(countVitest(file, 0)).toMatchObject({ passed: 0, failed: 1 });
    expect(() => countVitest(path.join(dir, 'missing.json'), 1)).toThrow(/no readable JSON report/);
  });
});

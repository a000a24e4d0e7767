// Every test file's temporary directories (the helpers' tempDir(), packed tarballs, Chromium
// profiles) go under one directory of this run, removed when the run ends, so that repeated
// runs do not fill the machine's temporary directory. Vitest runs this once per project: the
// first call makes the directory, the others find it. Its name is short: Chromium's singleton
// socket lives under it, and a socket path has at most 107 characters.
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

const MARK = 'LAMBDATWIST_TEST_TMPDIR';

export default function setup(): () => void {
  if (process.env[MARK]) return () => {};
  const previous = process.env.TMPDIR;
  const dir = mkdtempSync(path.join(tmpdir(), 'lt-test-'));
  process.env.TMPDIR = dir;
  process.env[MARK] = dir;
  return () => {
    if (previous === undefined) delete process.env.TMPDIR;
    else process.env.TMPDIR = previous;
    delete process.env[MARK];
    rmSync(dir, { recursive: true, force: true });
  };
}

// Fixtures for tests/node/test-runner.test.ts only (not in the main vitest include): one file
// of each kind that npm test must count, run by their own vitest process.
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: { include: ['*.fixture.ts'], root: path.dirname(fileURLToPath(import.meta.url)) },
});

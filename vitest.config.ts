import { defineConfig } from 'vitest/config';

export default defineConfig({
  test: {
    include: ['tests/node/**/*.test.ts', 'tests/packaging/**/*.test.ts', 'tests/browser/**/*.test.ts', 'tests/soak/**/*.test.ts'],
    testTimeout: 300_000,
    hookTimeout: 300_000,
    // Timing checks and the packaging test want a machine to themselves.
    fileParallelism: false,
  },
});

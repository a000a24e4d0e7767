import { defineConfig } from 'vitest/config';

// Files that time things (ratios in one process), drive Chromium, or pack the package want the
// machine to themselves: they run one at a time, after everything else. The rest run two at a
// time (one per core of the 2-core CI machine), which keeps npm test within its CI budget.
const alone = [
  'tests/node/memory-timing.test.ts',
  'tests/browser/**/*.test.ts',
  'tests/soak/**/*.test.ts',
  'tests/packaging/pack.test.ts',
  'tests/packaging/bundlers.test.ts',
];
const all = [
  'tests/node/**/*.test.ts',
  'tests/packaging/**/*.test.ts',
  'tests/browser/**/*.test.ts',
  'tests/soak/**/*.test.ts',
];

export default defineConfig({
  test: {
    testTimeout: 300_000,
    hookTimeout: 300_000,
    globalSetup: ['tests/global-setup.ts'],
    projects: [
      {
        extends: true,
        test: { name: 'shared', include: all, exclude: alone, maxWorkers: 2, sequence: { groupOrder: 0 } },
      },
      { extends: true, test: { name: 'alone', include: alone, fileParallelism: false, sequence: { groupOrder: 1 } } },
    ],
  },
});

// npm run bench's background native build (scripts/build-native.mjs, buildNativeAsync): it
// reports a failing build with the log's tail and its path, and resolves on a built tree.
// build/native is configured and built by npm test's native suite before vitest runs.
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { describe, expect, it } from 'vitest';
import { buildNativeAsync } from '../../scripts/build-native.mjs';
import { root } from './helpers.js';

const log = path.join(root, 'build', 'native-build.log');

describe('buildNativeAsync', () => {
  it('rejects a failing build with the log tail and where the log is', async () => {
    expect(existsSync(path.join(root, 'build', 'native', 'CMakeCache.txt')), 'run node scripts/build-native.mjs').toBe(
      true,
    );
    const failed = buildNativeAsync({ target: 'no-such-target' });
    await expect(failed).rejects.toThrow(
      /unknown target 'no-such-target'[\s\S]*exited with 1 \(log: .*native-build\.log\)/,
    );
    expect(readFileSync(log, 'utf8')).toContain("unknown target 'no-such-target'");
  });

  it('resolves to its seconds on a built tree', async () => {
    const seconds = await buildNativeAsync({ target: 'lambdatwist-native' });
    expect(seconds).toBeGreaterThanOrEqual(0);
    expect(existsSync(path.join(root, 'build', 'native', 'cpp', 'lambdatwist-native'))).toBe(true);
  });
});

// The README's usage example runs as written (against the built package).
import { expect, it } from 'vitest';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { root, tempDir } from './helpers.js';

it('the README example runs and prints poses', async () => {
  const readme = readFileSync(path.join(root, 'README.md'), 'utf8');
  const block = /```ts\n([\s\S]*?)```/.exec(readme);
  expect(block).not.toBeNull();
  const code = block![1].replace("from 'lambdatwist'", `from ${JSON.stringify(pathToFileURL(path.join(root, 'dist', 'index.js')).href)}`);
  expect(code.split('\n').filter((l) => l.trim()).length).toBeLessThanOrEqual(10);
  const file = path.join(tempDir(), 'example.mjs');
  const logged: unknown[][] = [];
  writeFileSync(file, code.replace(/console\.log/g, 'globalThis.__log'));
  (globalThis as unknown as { __log: (...a: unknown[]) => void }).__log = (...a) => logged.push(a);
  await import(pathToFileURL(file).href);
  expect(logged.length).toBeGreaterThanOrEqual(1);
  const [R, , q] = logged[0] as Float64Array[];
  expect(R.length).toBe(9);
  expect(Math.hypot(...q)).toBeCloseTo(1, 12);
});

// The dataset file and the CLI: byte-identical to the native tool in both directions.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { readFileSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { bytesToSamples, initEval, samplesToBytes } from '../../dist/eval/index.js';
import { cli, runCli, runNative, tempDir } from './helpers.js';

describe('dataset files', () => {
  it.each(['generic', 'narrow', 'near-degenerate', 'wide-depth', 'extreme-depth', 'narrow-far'])(
    '%s: CLI and native generate identical bytes',
    (dataset) => {
      const dir = tempDir();
      const generate = ['generate', '--dataset', dataset, '--samples', '20000', '--seed', '11', '--output'];
      runCli([...generate, path.join(dir, 'w.bin')]);
      runNative([...generate, path.join(dir, 'n.bin')]);
      const w = readFileSync(path.join(dir, 'w.bin'));
      const n = readFileSync(path.join(dir, 'n.bin'));
      expect(w.length).toBe(20000 * 240);
      expect(w.equals(n)).toBe(true);
    },
  );

  it('a native file reads back in the CLI (and the reverse) with identical reports', () => {
    const dir = tempDir();
    const file = path.join(dir, 'n.bin');
    runNative(['generate', '--dataset', 'near-degenerate', '--samples', '30000', '--seed', '2', '--output', file]);
    expect(runCli(['accuracy', '--input', file, '--json'])).toBe(runNative(['accuracy', '--input', file, '--json']));
    expect(runCli(['accuracy', '--input', file])).toBe(runNative(['accuracy', '--input', file]));
    const file2 = path.join(dir, 'w.bin');
    runCli(['generate', '--dataset', 'narrow', '--samples', '30000', '--seed', '3', '--output', file2]);
    expect(runNative(['accuracy', '--input', file2, '--json'])).toBe(runCli(['accuracy', '--input', file2, '--json']));
  });

  it('samplesToBytes and bytesToSamples round-trip and match the generator', async () => {
    const ev = await initEval();
    const s = ev.generate('generic', 500, 1);
    const bytes = samplesToBytes(s);
    expect(bytes.length).toBe(500 * 240);
    expect(bytesToSamples(bytes)).toEqual(s);
    const dir = tempDir();
    writeFileSync(path.join(dir, 'js.bin'), bytes);
    runNative([
      'generate',
      '--dataset',
      'generic',
      '--samples',
      '500',
      '--seed',
      '1',
      '--output',
      path.join(dir, 'n.bin'),
    ]);
    expect(readFileSync(path.join(dir, 'n.bin')).equals(Buffer.from(bytes))).toBe(true);
    expect(() => bytesToSamples(new Uint8Array(241))).toThrow(/not a multiple of 240/);
    ev.dispose();
  });
});

describe('CLI', () => {
  it('matches the native JSON for a generated stream, with --simd and --no-simd', () => {
    const native = runNative(['accuracy', '--dataset', 'wide-depth', '--samples', '20000', '--seed', '4', '--json']);
    for (const flag of ['--simd', '--no-simd']) {
      expect(runCli(['accuracy', '--dataset', 'wide-depth', '--samples', '20000', '--seed', '4', '--json', flag])).toBe(
        native,
      );
    }
    const report = JSON.parse(native);
    for (const key of ['samples', 'successes', 'failures', 'mean_solutions', 'unique', 'duplicates', 'invalid']) {
      expect(report).toHaveProperty(key);
    }
  });

  it.each([
    ['accuracy', '--dataset', 'nope'],
    ['accuracy', '--samples', '-4'],
    ['accuracy', '--samples', '1.5'],
    ['generate', '--samples', '10'],
    ['frobnicate'],
    ['accuracy', '--input', '/nonexistent/file.bin'],
    ['accuracy', '--bogus', '1'],
  ])('exits 2 with a message for %s %s %s', (...args) => {
    const r = spawnSync(process.execPath, [cli, ...args], { encoding: 'utf8' });
    expect(r.status).toBe(2);
    expect(r.stderr).toMatch(/lambdatwist: /);
  });

  it('rejects a truncated file like the native tool does', () => {
    const dir = tempDir();
    const file = path.join(dir, 'bad.bin');
    writeFileSync(file, new Uint8Array(1000));
    const r = spawnSync(process.execPath, [cli, 'accuracy', '--input', file], { encoding: 'utf8' });
    expect(r.status).toBe(2);
    expect(r.stderr).toMatch(/not a multiple of 240/);
  });
});

// lambdatwist bench: its scoring on hand-made peer output, and the whole command end to end.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import path from 'node:path';
import { init } from '../../dist/index.js';
import { SOLVERS, scorePoses } from '../../dist/cli/bench.js';
import { cli, tempDir } from './helpers.js';

describe('bench scoring (the paper\'s post-processing, then Table 1)', () => {
  it('counts a known failure, a duplicate, an invalid pose and NaN correctly', async () => {
    const lt = await init();
    const samples = lt.generate('generic', 5, 21);
    const poses = new Float64Array(5 * 76);
    const counts = new Uint8Array(5);
    const truth = (i: number, slot: number) => {
      poses.set(samples.subarray(30 * i + 18, 30 * i + 27), 76 * i + 19 * slot);
      poses.set(samples.subarray(30 * i + 27, 30 * i + 30), 76 * i + 19 * slot + 9);
    };
    truth(0, 0); counts[0] = 1;                                          // exact: success
    truth(1, 0); poses[76 + 9] += 1e-3; counts[1] = 1;                    // t off by 1e-3: failure
    truth(2, 0); truth(2, 1); counts[2] = 2;                              // the truth twice: a duplicate
    truth(3, 0); truth(3, 1); for (let k = 0; k < 9; ++k) poses[3 * 76 + 19 + k] *= 1.1; counts[3] = 2;  // + non-SO(3)
    truth(4, 0); poses[4 * 76 + 4] = NaN; counts[4] = 1;                  // NaN: invalid, and a failure
    const { report, errors } = scorePoses(lt, samples, poses, counts);
    expect(report.samples).toBe(5);
    expect(report.successes).toBe(3);
    expect(report.failures).toBe(2);
    expect(report.duplicates).toBe(1);
    expect(report.invalid).toBe(2);
    expect(report.unique).toBe(4);
    expect(report.solutions).toBe(7);
    expect(errors[0]).toBe(0);
    expect(errors[1]).toBeCloseTo(1e-3, 12);
    expect(errors[4]).toBe(Infinity);
    lt.dispose();
  });
});

describe('lambdatwist bench', () => {
  it('bench --samples 2000 --json runs end to end with every row, and writes report.html', () => {
    const out = tempDir();
    const r = spawnSync(process.execPath, [cli, 'bench', '--samples', '2000', '--repeat', '2', '--pnp-trials', '0', '--json', '--out', out, '--quiet'],
      { encoding: 'utf8', maxBuffer: 1 << 26 });
    expect(r.status, r.stderr).toBe(0);
    const result = JSON.parse(r.stdout);
    expect(result.rows.length).toBe(6 * SOLVERS.length);  // six datasets
    for (const row of result.rows) {
      for (const key of ['name', 'samples', 'mean_ns', 'successes', 'failures', 'unique', 'duplicates', 'invalid']) {
        expect(row, `${row.name}: ${row.note}`).toHaveProperty(key);
      }
      // Every peer ran here (npm packages and PyPI are reachable on this machine).
      expect(typeof row.mean_ns, `${row.dataset} ${row.name}: ${row.note}`).toBe('number');
      expect(row.samples).toBe(2000);
      expect(row.successes + row.failures).toBe(row.samples);
    }
    // lambdatwist rows agree with each other exactly (one core, one scorer).
    for (const ds of ['generic', 'narrow', 'near-degenerate', 'wide-depth', 'extreme-depth', 'narrow-far']) {
      const lt = result.rows.filter((x: { dataset: string; solver: string }) => x.dataset === ds && x.solver.startsWith('lt-'));
      expect(new Set(lt.map((x: { failures: number; unique: number }) => `${x.failures}/${x.unique}`)).size).toBe(1);
    }
    const html = readFileSync(path.join(out, 'report.html'), 'utf8');
    expect(html).toContain('Fig. 2a');
    expect(html).toContain('new Chart(');
    expect(JSON.parse(readFileSync(path.join(out, 'bench.json'), 'utf8')).rows.length).toBe(result.rows.length);
  });

  it('rejects unknown solvers and bad files with exit 2', () => {
    const bad = spawnSync(process.execPath, [cli, 'bench', '--solvers', 'nope'], { encoding: 'utf8' });
    expect(bad.status).toBe(2);
    expect(bad.stderr).toMatch(/unknown solver/);
    const missing = spawnSync(process.execPath, [cli, 'bench', '--input', '/nonexistent.bin'], { encoding: 'utf8' });
    expect(missing.status).toBe(2);
  });
});

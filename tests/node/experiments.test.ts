// The measurement patches (bench/experiments, used by scripts/variant-costs.sh and
// scripts/cost-of-extras.sh) still apply to the sources, so that the costs the docs quote can be
// measured again on today's solver.
import { expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { readdirSync } from 'node:fs';
import path from 'node:path';
import { root } from './helpers.js';

const dir = path.join(root, 'bench', 'experiments');
const patches = readdirSync(dir).filter((f) => f.endsWith('.patch'));

it('bench/experiments holds the measurement patches', () => {
  expect(patches.sort()).toEqual([
    'default-options-instance.patch',
    'no-fixes.patch',
    'skip-second-plane.patch',
    'stage-stops.patch',
    'strip-extras.patch',
  ]);
});

it.each(patches)('%s applies to the committed sources', (file) => {
  const r = spawnSync('git', ['apply', '--check', path.join(dir, file)], { cwd: root, encoding: 'utf8' });
  expect(r.stderr).toBe('');
  expect(r.status).toBe(0);
});

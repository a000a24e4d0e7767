// Soak scale and figures: SOAK=full (npm run soak) runs the sizes, otherwise a scaled-down
// run for npm test; each soak prints its figures and writes them to build/soak/<name>.json.
import { mkdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { root } from '../node/helpers.js';

export const FULL = process.env.SOAK === 'full';

export function report(name: string, figures: Record<string, unknown>): void {
  const dir = path.join(root, 'build', 'soak');
  mkdirSync(dir, { recursive: true });
  const text = JSON.stringify({ name, full: FULL, ...figures }, null, 1);
  writeFileSync(path.join(dir, `${name}.json`), `${text}\n`);
  console.log(`soak ${name}: ${JSON.stringify(figures)}`);
}

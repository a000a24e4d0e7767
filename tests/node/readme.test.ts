// The README's usage example runs as written (against the built package); the README stays
// short, and every relative link of the README and docs/*.md reaches a file and a heading.
import { describe, expect, it } from 'vitest';
import { existsSync, readdirSync, readFileSync, statSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { pathToFileURL } from 'node:url';
import { root, tempDir } from './helpers.js';

it('the README example runs and prints poses', async () => {
  const readme = readFileSync(path.join(root, 'README.md'), 'utf8');
  const block = /```ts\n([\s\S]*?)```/.exec(readme);
  expect(block).not.toBeNull();
  const code = block![1].replace(
    "from 'lambdatwist'",
    `from ${JSON.stringify(pathToFileURL(path.join(root, 'dist', 'index.js')).href)}`,
  );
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

// Markdown outside fenced code blocks, with inline code spans emptied of what could look like a link.
function prose(text: string): string[] {
  const out: string[] = [];
  let fenced = false;
  for (const line of text.split('\n')) {
    if (/^\s*```/.test(line)) {
      fenced = !fenced;
      continue;
    }
    if (!fenced) out.push(line);
  }
  return out;
}
// GitHub's heading anchors: lower case, backticks and punctuation dropped, spaces to hyphens,
// repeats numbered -1, -2, ...
function anchors(file: string): Set<string> {
  const seen = new Map<string, number>();
  const out = new Set<string>();
  for (const line of prose(readFileSync(file, 'utf8'))) {
    const m = /^#{1,6}\s+(.*?)\s*#*\s*$/.exec(line);
    if (!m) continue;
    const text = m[1].replace(/\[([^\]]*)\]\([^)]*\)/g, '$1').replace(/`/g, '');
    const base = text
      .toLowerCase()
      .replace(/[^\p{L}\p{N}\p{M}\p{Pc} -]/gu, '')
      .replace(/ /g, '-');
    const n = seen.get(base) ?? 0;
    seen.set(base, n + 1);
    out.add(n ? `${base}-${n}` : base);
  }
  return out;
}
const docFiles = [
  'README.md',
  ...readdirSync(path.join(root, 'docs'))
    .filter((f) => f.endsWith('.md'))
    .sort()
    .map((f) => `docs/${f}`),
];

describe('the README and docs/', () => {
  it('README.md has at most 200 lines', () => {
    const lines = readFileSync(path.join(root, 'README.md'), 'utf8').replace(/\n$/, '').split('\n');
    expect(lines.length).toBeLessThanOrEqual(200);
  });

  it('every relative link in README.md and docs/*.md points to an existing file and heading', () => {
    let links = 0,
      withAnchor = 0;
    for (const doc of docFiles) {
      const from = path.join(root, doc);
      for (const line of prose(readFileSync(from, 'utf8'))) {
        for (const m of line.replace(/`[^`]*`/g, 'code').matchAll(/\]\(([^)\s]+)(?:\s+"[^"]*")?\)/g)) {
          const target = m[1];
          if (/^[a-z][a-z0-9+.-]*:/i.test(target)) continue; // http:, https:, mailto:
          ++links;
          const [file, anchor] = target.split('#') as [string, string | undefined];
          const to = file ? path.resolve(path.dirname(from), decodeURI(file)) : from;
          const what = `${doc}: (${target})`;
          expect(to.startsWith(root + path.sep), `${what} leaves the repository`).toBe(true);
          expect(existsSync(to), `${what}: no such file`).toBe(true);
          if (anchor === undefined) continue;
          expect(
            statSync(to).isFile() && to.endsWith('.md'),
            `${what}: an anchor into a file that is not Markdown`,
          ).toBe(true);
          expect([...anchors(to)], `${what}: no such heading`).toContain(decodeURIComponent(anchor));
          ++withAnchor;
        }
      }
    }
    expect(links).toBeGreaterThan(20); // the scan found the links (the README alone has 10)
    expect(withAnchor).toBeGreaterThan(10);
  });

  it('the README links every file of docs/', () => {
    const readme = readFileSync(path.join(root, 'README.md'), 'utf8');
    for (const doc of docFiles.slice(1)) expect(readme, doc).toContain(`](${doc})`);
  });
});

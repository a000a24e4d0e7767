// The packed package in a small app built by each bundler a web app uses (Vite, webpack, esbuild,
// Rollup), as docs/bundlers.md says to: the page solves a known problem in Chromium with the
// same poses as Node and no console error, and no bundler prints a warning about the package.
import { afterAll, beforeAll, describe, expect, it } from 'vitest';
import { createHash } from 'node:crypto';
import { mkdirSync, readdirSync, readFileSync, rmSync, symlinkSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import type { Browser } from 'playwright-core';
import { launchChromium, serveDir } from '../node/browser.js';
import { root, tempDir } from '../node/helpers.js';
import { createApp, openPage, packTarball, run } from './packed.js';

// The pose R = 90 degrees about z, t = (0.5, -0.25, 8); bearings y = R x + t.
const R = [0, -1, 0, 1, 0, 0, 0, 0, 1];
const T = [0.5, -0.25, 8];
const SOLVE = `import { init } from 'lambdatwist';

const points = [[0, 0, 5], [1, 0, 6], [0, 1, 4]];
const bearings = [[0.5, -0.25, 13], [0.5, 0.75, 14], [-0.5, -0.25, 12]];
const result = {};
try {
  const lt = await init();
  result.simd = lt.simd;
  result.poses = lt.solveP3P(bearings, points);
  result.baseline = (await init({ simd: false })).solveP3P(bearings, points);
} catch (e) {
  result.error = \`\${e.code}: \${e.message}\`;
}
`;
const BROWSER_APP = `${SOLVE}document.getElementById('result').textContent = JSON.stringify(result);
document.body.dataset.done = '1';
`;
const pageHtml = (script: string) =>
  `<!doctype html><html><head><link rel="icon" href="data:,"></head><body><pre id="result"></pre>${script}</body></html>\n`;
const moduleScript = (src: string) => pageHtml(`<script type="module" src="${src}"></script>`);

interface Bundler {
  name: string;
  /** The app's dev packages (linked from this repository's node_modules). */
  packages: string[];
  /** App files besides src/index.js. */
  files?: Record<string, string>;
  /** The build as docs/bundlers.md gives it, and the flag that keeps its output to warnings and errors. */
  build: string;
  quiet: string;
  /** The documented step after the build, if the bundler needs one. */
  step?: string;
  /** The built site, and its index.html if the build makes none. */
  out: string;
  html?: string;
}

const ROLLUP_CONFIG = `// rollup.config.js
import { nodeResolve } from '@rollup/plugin-node-resolve';
import { importMetaAssets } from '@web/rollup-plugin-import-meta-assets';

export default {
  input: 'src/index.js',
  output: { dir: 'out', format: 'es' },
  plugins: [nodeResolve(), importMetaAssets()],
};
`;

const BUNDLERS: Bundler[] = [
  {
    name: 'Vite',
    packages: ['vite'],
    files: { 'index.html': moduleScript('/src/index.js') },
    build: 'vite build',
    quiet: '--logLevel warn',
    out: 'dist',
  },
  {
    name: 'webpack',
    packages: ['webpack', 'webpack-cli'],
    build: 'webpack --mode production',
    quiet: '--stats errors-warnings',
    out: 'dist',
    html: pageHtml('<script src="main.js"></script>'),
  },
  {
    name: 'esbuild',
    packages: ['esbuild'],
    build: 'esbuild src/index.js --bundle --format=esm --outdir=out',
    quiet: '--log-level=warning',
    step: 'cp node_modules/lambdatwist/dist/lambdatwist-simd.wasm node_modules/lambdatwist/dist/lambdatwist-baseline.wasm out/',
    out: 'out',
    html: moduleScript('index.js'),
  },
  {
    name: 'Rollup',
    packages: ['rollup', '@rollup/plugin-node-resolve', '@web/rollup-plugin-import-meta-assets'],
    files: { 'rollup.config.js': ROLLUP_CONFIG },
    build: 'rollup -c',
    quiet: '--logLevel warn',
    out: 'out',
    html: moduleScript('index.js'),
  },
];

// The bundlers run as an app's own would under npm run: their packages linked into the app's
// node_modules, the repository's node_modules/.bin first on PATH.
const PATH = process.env.PATH ?? '';
const BIN_PATH = `${path.join(root, 'node_modules', '.bin')}:${PATH}`;
const docs = readFileSync(path.join(root, 'docs', 'bundlers.md'), 'utf8');

function filesUnder(dir: string): string[] {
  return readdirSync(dir, { recursive: true, encoding: 'utf8' });
}
const digest = (file: string) => createHash('sha256').update(readFileSync(file)).digest('hex');
const PRODUCTION_WASM = ['simd', 'baseline']
  .map((m) => digest(path.join(root, 'dist', `lambdatwist-${m}.wasm`)))
  .sort();

describe('bundlers', () => {
  let dir: string;
  let tarball: string;
  let nodeResult: { simd: boolean; poses: { R: number[]; t: number[] }[]; baseline: unknown; error?: string };
  let browser: Browser;

  beforeAll(async () => {
    dir = tempDir();
    ({ tarball } = packTarball(dir));
    // The same solve in Node, from the same tarball.
    const app = createApp(dir, 'node', tarball, PATH);
    writeFileSync(path.join(app, 'node.mjs'), `${SOLVE}console.log(JSON.stringify(result));\n`);
    nodeResult = JSON.parse(run('node', ['node.mjs'], app, PATH).stdout);
    browser = await launchChromium();
  });
  afterAll(async () => {
    await browser?.close();
    // Removes the links into node_modules, not what they point to.
    if (dir) rmSync(dir, { recursive: true, force: true });
  });

  it('Node solves the problem the pages solve', () => {
    expect(nodeResult.error).toBeUndefined();
    const near = (a: number[], b: number[]) => a.every((v, i) => Math.abs(v - b[i]) < 1e-9);
    expect(nodeResult.poses.filter((p) => near(p.R, R) && near(p.t, T)).length).toBe(1);
    expect(nodeResult.baseline).toEqual(nodeResult.poses);
  });

  for (const b of BUNDLERS) {
    it(`${b.name}: builds without a warning about the package, and the page solves in Chromium`, async () => {
      // The docs give the build and the step word for word.
      expect(docs).toContain(b.build);
      if (b.step) expect(docs).toContain(b.step);
      for (const text of Object.values(b.files ?? {})) if (!text.startsWith('<')) expect(docs).toContain(text);

      const app = createApp(dir, b.name.toLowerCase(), tarball, PATH);
      for (const p of b.packages) {
        mkdirSync(path.dirname(path.join(app, 'node_modules', p)), { recursive: true });
        symlinkSync(path.join(root, 'node_modules', p), path.join(app, 'node_modules', p));
      }
      mkdirSync(path.join(app, 'src'));
      writeFileSync(path.join(app, 'src', 'index.js'), BROWSER_APP);
      for (const [name, text] of Object.entries(b.files ?? {})) writeFileSync(path.join(app, name), text);

      const built = run('sh', ['-c', `${b.build} ${b.quiet}`], app, BIN_PATH);
      const output = `${built.stdout}\n${built.stderr}`;
      // Quiet, the bundlers print only warnings and errors: none may name the package.
      expect(
        output.split('\n').filter((l) => /lambdatwist|loader\.js/i.test(l)),
        output,
      ).toEqual([]);
      if (b.step) run('sh', ['-c', b.step], app, BIN_PATH);
      const out = path.join(app, b.out);
      if (b.html) writeFileSync(path.join(out, 'index.html'), b.html);
      // The two production modules, and not the evaluation module the app never imports.
      const wasm = filesUnder(out).filter((f) => f.endsWith('.wasm'));
      expect(wasm.map((f) => digest(path.join(out, f))).sort(), wasm.join(', ')).toEqual(PRODUCTION_WASM);

      const { url, server } = await serveDir(out);
      try {
        const { page, errors } = await openPage(browser, url);
        const result = JSON.parse((await page.textContent('#result')) ?? '');
        expect(result).toEqual(nodeResult);
        expect(errors).toEqual([]);
        await page.close();
      } finally {
        server.close();
      }
    });
  }
});

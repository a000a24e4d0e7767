// The package as users get it: npm pack, install into a scratch project with no compilers on
// PATH, then (a) import and solve in Node ESM, (b) vite build a page and solve in Chromium.
import { describe, expect, it } from 'vitest';
import { spawnSync } from 'node:child_process';
import { readdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { launchChromium, serveDir } from '../node/browser.js';
import { root, tempDir } from '../node/helpers.js';
import { createApp, openPage, packTarball, restrictedPath, run } from './packed.js';

const APP = `import { init } from 'lambdatwist';
const X = [[0, 0, 5], [1, 0, 6], [0, 1, 4]];
const result = {};
for (const simd of [true, false]) {
  const lt = await init({ simd });
  const poses = lt.solveP3P(X, X);
  result[simd ? 'simd' : 'baseline'] = {
    count: poses.length,
    identity: poses.some((p) => Math.abs(p.R[0] - 1) < 1e-12 && Math.abs(p.R[4] - 1) < 1e-12),
  };
}
`;

describe('npm package', () => {
  it('installs without a toolchain, solves in Node ESM, and in a Vite-built page in Chromium', async () => {
    const dir = tempDir();
    const PATH = restrictedPath(dir);
    for (const tool of ['emcc', 'em++', 'cmake', 'g++', 'c++', 'gcc', 'clang', 'cc']) {
      expect(spawnSync('/bin/sh', ['-c', `command -v ${tool}`], { env: { PATH } }).status, tool).not.toBe(0);
    }
    // The tarball, from the current build (npm test builds before it runs this).
    const { tarball, files } = packTarball(dir);
    expect(files).toContain('dist/lambdatwist-simd.wasm');
    expect(files).toContain('dist/lambdatwist-baseline.wasm');
    expect(files).toContain('dist/index.d.ts');
    expect(files.filter((f) => /\.(cpp|hpp|ts)$/.test(f) && !f.endsWith('.d.ts'))).toEqual([]);

    const app = createApp(dir, 'app', tarball, PATH);

    // (a) Node ESM
    writeFileSync(path.join(app, 'node.mjs'), `${APP}console.log(JSON.stringify(result));\n`);
    const nodeResult = JSON.parse(run('node', ['node.mjs'], app, PATH).stdout);
    expect(nodeResult.simd.identity).toBe(true);
    expect(nodeResult.baseline).toEqual(nodeResult.simd);

    // (b) vite build, then headless Chromium
    writeFileSync(
      path.join(app, 'index.html'),
      '<!doctype html><html><head><link rel="icon" href="data:,"></head><body><script type="module" src="./main.js"></script></body></html>\n',
    );
    writeFileSync(path.join(app, 'main.js'), `${APP}window.__result = result;\ndocument.body.dataset.done = '1';\n`);
    const vite = path.join(root, 'node_modules', 'vite', 'bin', 'vite.js');
    run('node', [vite, 'build', '--logLevel', 'warn'], app, PATH);
    const distDir = path.join(app, 'dist');
    const assets = readdirSync(path.join(distDir, 'assets'));
    // The two production modules, and not the evaluation module (lambdatwist/eval) an app never imports.
    expect(assets.filter((f) => f.endsWith('.wasm')).length).toBe(2);
    expect(assets.filter((f) => f.includes('eval'))).toEqual([]);

    // Vite's dev server, with the package excluded from dependency pre-bundling (README, Browser support).
    writeFileSync(path.join(app, 'vite.config.js'), "export default { optimizeDeps: { exclude: ['lambdatwist'] } };\n");
    const { spawn } = await import('node:child_process');
    const dev = spawn(process.execPath, [vite, '--host', '127.0.0.1', '--port', '0', '--strictPort', 'false'], {
      cwd: app,
      env: { ...process.env, PATH, NO_COLOR: '1' },
    });
    const devUrl = await new Promise<string>((resolve, reject) => {
      let log = '';
      const timer = setTimeout(() => reject(new Error(`vite dev did not start:\n${log}`)), 60_000);
      const onData = (d: Buffer) => {
        log += d.toString();
        const m = /(http:\/\/127\.0\.0\.1:\d+\/)/.exec(log);
        if (m) {
          clearTimeout(timer);
          resolve(m[1]);
        }
      };
      dev.stdout.on('data', onData);
      dev.stderr.on('data', onData);
    });

    const { url, server } = await serveDir(distDir);
    const browser = await launchChromium();
    try {
      const { page, errors } = await openPage(browser, url);
      const browserResult = await page.evaluate(() => (window as unknown as { __result: unknown }).__result);
      expect(browserResult).toEqual(nodeResult);
      expect(errors).toEqual([]);
      // The same page under vite dev.
      const { page: devPage, errors: devErrors } = await openPage(browser, devUrl, 60_000);
      expect(await devPage.evaluate(() => (window as unknown as { __result: unknown }).__result)).toEqual(nodeResult);
      expect(devErrors).toEqual([]);
    } finally {
      await browser.close();
      server.close();
      dev.kill();
    }
  });
});

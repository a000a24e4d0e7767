// Shared by the packaging tests: the tarball of the built tree (npm pack), scratch apps with it
// installed, commands run in them, and a page of such an app opened in Chromium.
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdirSync, symlinkSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import type { Browser, Page } from 'playwright-core';
import { root } from '../node/helpers.js';

/** A PATH directory with only node and npm: no emcc, cmake or C++ compiler can be found. */
export function restrictedPath(dir: string): string {
  const bin = path.join(dir, 'bin');
  mkdirSync(bin);
  symlinkSync(process.execPath, path.join(bin, 'node'));
  const npmCli = execFileSync('sh', ['-c', 'readlink -f "$(command -v npm)"'], { encoding: 'utf8' }).trim();
  symlinkSync(npmCli, path.join(bin, 'npm'));
  return bin;
}

/** Runs a command to completion; throws with its output unless it exits with 0. */
export function run(cmd: string, args: string[], cwd: string, PATH: string): { stdout: string; stderr: string } {
  const r = spawnSync(cmd, args, {
    cwd,
    encoding: 'utf8',
    env: { ...process.env, PATH, npm_config_update_notifier: 'false', NO_COLOR: '1' },
  });
  if (r.status !== 0) throw new Error(`${cmd} ${args.join(' ')} failed (${r.status}):\n${r.stdout}\n${r.stderr}`);
  return { stdout: r.stdout, stderr: r.stderr };
}

/** npm pack of the current build into dir (no prepack build: the tests run on what was built). */
export function packTarball(dir: string): { tarball: string; files: string[] } {
  const out = execFileSync('npm', ['pack', '--ignore-scripts', '--json', '--pack-destination', dir], {
    cwd: root,
    encoding: 'utf8',
  });
  const info = JSON.parse(out)[0];
  return {
    tarball: path.join(dir, info.filename),
    files: info.files.map((f: { path: string }) => f.path).sort(),
  };
}

/** A new ESM app in dir/name with the tarball installed (offline: the package has no dependencies). */
export function createApp(dir: string, name: string, tarball: string, PATH: string): string {
  const app = path.join(dir, name);
  mkdirSync(app);
  writeFileSync(path.join(app, 'package.json'), JSON.stringify({ name, private: true, type: 'module' }));
  run('npm', ['install', '--no-audit', '--no-fund', '--offline', tarball], app, PATH);
  return app;
}

/**
 * Opens url and waits until the page sets body[data-done="1"]. errors collects what went wrong on
 * the page: console errors, uncaught exceptions, requests that failed or answered 4xx/5xx.
 */
export async function openPage(
  browser: Browser,
  url: string,
  timeout = 30_000,
): Promise<{ page: Page; errors: string[] }> {
  const page = await browser.newPage();
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(e.message));
  page.on('requestfailed', (r) => errors.push(`${r.url()}: ${r.failure()?.errorText}`));
  page.on('response', (r) => {
    if (r.status() >= 400) errors.push(`${r.url()}: HTTP ${r.status()}`);
  });
  await page.goto(url);
  try {
    await page.waitForSelector('body[data-done="1"]', { state: 'attached', timeout });
  } catch (e) {
    throw new Error(`${url} never finished: ${(e as Error).message}\n${errors.join('\n')}`);
  }
  return { page, errors };
}

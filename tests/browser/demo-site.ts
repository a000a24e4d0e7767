// Shared by the demo's browser tests: demo/ built by vite into build/demo/, and one of its pages
// opened in Chromium with its console errors collected.
import { spawnSync } from 'node:child_process';
import path from 'node:path';
import type { Browser } from 'playwright-core';
import { root } from '../node/helpers.js';

/** Where buildDemo writes the site. */
export const demoSite = path.join(root, 'build', 'demo');

/** vite build of demo/ (demo/vite.config.ts) into demoSite; the process's status and stderr. */
export function buildDemo() {
  const vite = path.join(root, 'node_modules', 'vite', 'bin', 'vite.js');
  return spawnSync(
    process.execPath,
    [vite, 'build', '--config', path.join(root, 'demo', 'vite.config.ts'), '--logLevel', 'warn'],
    { cwd: path.join(root, 'demo'), encoding: 'utf8' },
  );
}

/**
 * The page at `address` in a new tab of that viewport, once it says it is ready
 * (body[data-ready="1"]); `errors` collects its console errors and exceptions from the start.
 */
export async function openPage(browser: Browser, address: string, viewport: { width: number; height: number }) {
  const page = await browser.newPage({ viewport });
  const errors: string[] = [];
  page.on('console', (m) => {
    if (m.type() === 'error') errors.push(m.text());
  });
  page.on('pageerror', (e) => errors.push(e.message));
  await page.goto(address);
  await page.waitForSelector('body[data-ready="1"]', { state: 'attached', timeout: 30_000 });
  return { page, errors };
}

// The page-test harness: a registry of tests and the helpers they share (opening the page, waiting
// for it, screenshots of the canvas, drops through a real DataTransfer). Suites in tests/web/suites/
// register their tests with `test`; tests/web/run.mjs runs them.

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { initSync } from '../../www/pkg/motion_signatures.js';
import { decodePng } from './png.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
/** Where screenshots go. */
export const SHOTS = path.join(HERE, 'screenshots');
fs.mkdirSync(SHOTS, { recursive: true });
initSync({ module: fs.readFileSync(path.join(HERE, '../../www/pkg/motion_signatures_bg.wasm')) });

/** Pixels in the figures' warm colour (bones and joints), not the grid or the background. */
export const figurePixel = (r, g, b) => r > 110 && g > 80 && r - b > 50;

/** Every registered test, in registration order. */
export const tests = [];
/** Registers a page test: `fn(ctx)` gets `{ url, browser }`. */
export const test = (name, fn) => tests.push({ name, fn });

/** Opens a page, recording console errors and page errors; fails the test on any. */
export async function open(ctx, url, page = null) {
  page ??= await ctx.browser.newPage({ viewport: { width: 1200, height: 900 } });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(url);
  return { page, problems };
}

/** Waits until the page has built its model (or failed, which throws with the status text). */
export async function waitReady(page) {
  await page.waitForFunction(() => ['ready', 'failed'].includes(document.body.dataset.state), null, { timeout: 60000 });
  const state = await page.evaluate(() => document.body.dataset.state);
  if (state !== 'ready') throw new Error(`page failed: ${await page.textContent('#status')}`);
}

/** Screenshots the canvas into tests/web/screenshots/NAME.png and decodes it. */
export async function canvasShot(page, name) {
  const png = await page.locator('#view').screenshot({ path: path.join(SHOTS, `${name}.png`) });
  return decodePng(png);
}

/** Drops files `[{ name, text }]` on the drop zone through a real DataTransfer, as a given role. */
export async function drop(page, files, role) {
  await page.selectOption('#drop-role', role);
  await page.evaluate(async (list) => {
    const dt = new DataTransfer();
    for (const f of list) {
      const body = f.url ? await (await fetch(f.url)).text() : f.text;
      dt.items.add(new File([body], f.name, { type: 'text/plain' }));
    }
    const zone = document.getElementById('drop-zone');
    zone.dispatchEvent(new DragEvent('dragenter', { dataTransfer: dt, bubbles: true }));
    zone.dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true }));
  }, files);
}

/** Waits until the person table lists every action with numbers. */
export async function waitPersonTable(page) {
  await page.waitForFunction(() => document.querySelectorAll('#person-table tbody tr').length >= 6, null, { timeout: 60000 });
  return page.$$eval('#person-table tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
}

/** Figures in the scene. */
export const figureCount = (page) => page.evaluate(() => window.mosig.scene.figures.length);


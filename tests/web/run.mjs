// Page tests in real headless Chromium (playwright-core + /usr/bin/chromium) against www/.
// Usage: node tests/web/run.mjs [name-filter]. Screenshots go to tests/web/screenshots/.

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import assert from 'node:assert/strict';
import { serve } from './server.mjs';
import { launch } from './browser.mjs';
import { decodePng, countPixels } from './png.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const SHOTS = path.join(HERE, 'screenshots');
fs.mkdirSync(SHOTS, { recursive: true });

/** Pixels in the figures' warm colour (bones and joints), not the grid or the background. */
const figurePixel = (r, g, b) => r > 110 && g > 80 && r - b > 50;

const tests = [];
const test = (name, fn) => tests.push({ name, fn });

/** Opens a page, recording console errors and page errors; fails the test on any. */
async function open(ctx, url) {
  const page = await ctx.browser.newPage({ viewport: { width: 1200, height: 900 } });
  const problems = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console error: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
  page.on('requestfailed', (r) => problems.push(`request failed: ${r.url()} ${r.failure()?.errorText}`));
  page.on('response', (r) => { if (r.status() >= 400) problems.push(`HTTP ${r.status()}: ${r.url()}`); });
  await page.goto(url);
  return { page, problems };
}

async function waitReady(page) {
  await page.waitForFunction(() => ['ready', 'failed'].includes(document.body.dataset.state), null, { timeout: 60000 });
  const state = await page.evaluate(() => document.body.dataset.state);
  if (state !== 'ready') throw new Error(`page failed: ${await page.textContent('#status')}`);
}

async function canvasShot(page, name) {
  const png = await page.locator('#view').screenshot({ path: path.join(SHOTS, `${name}.png`) });
  return decodePng(png);
}

test('opens without errors and draws a walking stick figure', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const first = await canvasShot(page, 'main-walk');
  const lit = countPixels(first, figurePixel);
  assert.ok(lit > 300, `expected a stick figure on the canvas, found ${lit} figure-coloured pixels`);
  // It moves: a later frame differs.
  await page.waitForTimeout(400);
  const later = await canvasShot(page, 'main-walk-later');
  let changed = 0;
  for (let i = 0; i < first.rgba.length; i += 4) {
    if (Math.abs(first.rgba[i] - later.rgba[i]) + Math.abs(first.rgba[i + 1] - later.rgba[i + 1]) > 60) changed++;
  }
  assert.ok(changed > 50, `the figure should move between frames (${changed} pixels changed)`);
  assert.match(await page.textContent('#credit'), /Bandai Namco Research Motion Dataset[\s\S]*CC BY-NC 4\.0/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('playback controls pause, step and resize with the window', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await page.keyboard.press('Space');
  assert.equal(await page.textContent('#play'), 'Play');
  const before = await page.inputValue('#scrub');
  await page.keyboard.press('ArrowRight');
  await page.keyboard.press('ArrowRight');
  const after = await page.inputValue('#scrub');
  assert.notEqual(before, after, 'frame step moves the scrub position');
  await page.waitForTimeout(200);
  assert.equal(await page.inputValue('#scrub'), after, 'paused playback stays put');
  await page.setViewportSize({ width: 700, height: 600 });
  await page.waitForTimeout(200);
  const size = await page.evaluate(() => {
    const c = document.getElementById('view');
    return [c.width, c.clientWidth * Math.min(devicePixelRatio, 2)];
  });
  assert.equal(size[0], Math.round(size[1]), 'the drawing buffer follows the display size');
  await canvasShot(page, 'paused-small');
  assert.deepEqual(problems, []);
  await page.close();
});

test('embed.html shows <motion-figure> elements', async (ctx) => {
  const { page, problems } = await open(ctx, `${ctx.url}embed.html`);
  await page.waitForFunction(() => [...document.querySelectorAll('motion-figure')].every((f) => f.scene.figures.length === 1), null, { timeout: 30000 });
  await page.waitForTimeout(300);
  for (const id of ['happy', 'tired']) {
    const shot = decodePng(await page.locator(`#${id}`).screenshot({ path: path.join(SHOTS, `embed-${id}.png`) }));
    const lit = countPixels(shot, (r, g, b) => Math.max(r, g, b) > 120 && Math.max(r, g, b) - Math.min(r, g, b) > 50);
    assert.ok(lit > 200, `#${id} shows a figure (${lit} coloured pixels)`);
  }
  assert.deepEqual(problems, []);
  await page.close();
});

const filter = process.argv[2] || '';
const selected = tests.filter((t) => t.name.includes(filter));
if (selected.length === 0) throw new Error(`no page test matches '${filter}'`);
const server = await serve();
const ctx = { url: server.url, ...(await launch()) };
let failed = 0;
for (const { name, fn } of selected) {
  const t0 = performance.now();
  try {
    await fn(ctx);
    console.log(`ok   ${name} (${((performance.now() - t0) / 1000).toFixed(1)} s)`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${name}\n     ${String(e.stack || e).split('\n').join('\n     ')}`);
  }
}
await ctx.close();
await server.close();
console.log(`${selected.length - failed}/${selected.length} page tests passed; screenshots in ${path.relative(process.cwd(), SHOTS)}/`);
process.exit(failed ? 1 : 0);

// The page's core: opening, playback, embedding, drops, held-out people, options, plots, own data.

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { Clip } from '../../../www/pkg/motion_signatures.js';
import { decodePng, countPixels } from '../png.mjs';
import { test, open, waitReady, canvasShot, drop, waitPersonTable, figureCount, figurePixel, SHOTS } from '../harness.mjs';

const HERE = path.dirname(fileURLToPath(import.meta.url));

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

test('embed.html shows <motion-figure> elements from the viewer build alone', async (ctx) => {
  const page = await ctx.browser.newPage({ viewport: { width: 1200, height: 900 } });
  const modules = [];
  page.on('request', (r) => { if (r.url().endsWith('.wasm')) modules.push(new URL(r.url()).pathname); });
  const { problems } = await open(ctx, `${ctx.url}embed.html`, page);
  await page.waitForFunction(() => [...document.querySelectorAll('motion-figure')].every((f) => f.scene.figures.length === 1), null, { timeout: 30000 });
  await page.waitForTimeout(300);
  for (const id of ['happy', 'tired']) {
    const shot = decodePng(await page.locator(`#${id}`).screenshot({ path: path.join(SHOTS, `embed-${id}.png`) }));
    const lit = countPixels(shot, (r, g, b) => Math.max(r, g, b) > 120 && Math.max(r, g, b) - Math.min(r, g, b) > 50);
    assert.ok(lit > 200, `#${id} shows a figure (${lit} coloured pixels)`);
  }
  assert.deepEqual(modules, ['/pkg-viewer/motion_signatures_bg.wasm'], 'the figures load the viewer module only');
  // The viewer's cycle is the engine's: the same loop, bit for bit, as Workspace.cycle.
  const same = await page.evaluate(async () => {
    const api = await import('./motion-signatures.js');
    const shown = document.getElementById('tired').scene.figures[0].positions;
    await api.load();
    const url = 'data/dataset-1_walk_tired_001.bvh';
    const ws = new api.Workspace();
    const info = ws.addFile('dataset-1_walk_tired_001.bvh', new Uint8Array(await (await fetch(url)).arrayBuffer()));
    const engine = api.inPlace(ws.cycle(info.index));
    ws.free();
    return { length: shown.length, equal: shown.length === engine.length && shown.every((v, i) => Object.is(v, engine[i])) };
  });
  assert.ok(same.length > 21 * 3 * 10, `the cycle figure has frames (${same.length} values)`);
  assert.ok(same.equal, "the viewer's cycle equals the engine's Workspace.cycle");
  assert.ok(modules.includes('/pkg/motion_signatures_bg.wasm'), 'load() fetched the engine');
  assert.deepEqual(problems, []);
  await page.close();
});

test('a BVH dropped via DataTransfer becomes a new person with synthesized actions; its BVH downloads and parses again', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const before = await figureCount(page);
  await drop(page, [{ name: 'my walk.bvh', url: 'data/dataset-1_walk_old_001.bvh' }], 'person');
  const rows = await waitPersonTable(page);
  assert.equal(rows.length, 6, 'one row per action');
  assert.ok(rows.some((r) => r[1] === 'observed' && r[0] === 'walk'), 'the dropped walk is the observed action');
  assert.ok(rows.filter((r) => r[1] === 'synthesized').length === 5);
  assert.ok(await figureCount(page) >= before + 6, 'a synthesized row of six figures joins the grid');
  assert.equal(await page.$eval('#held-out', (s) => s.selectedOptions[0].textContent), 'my walk (dropped)', 'the dropped walk is the held-out person');
  await canvasShot(page, 'new-person-dropped');
  // Download the synthesized run and parse it with the engine again.
  const run = rows.findIndex((r) => r[0] === 'run');
  const [download] = await Promise.all([
    page.waitForEvent('download'),
    page.click(`#person-table tbody tr:nth-child(${run + 1}) button`),
  ]);
  const text = fs.readFileSync(await download.path(), 'utf8');
  const clip = Clip.parse(text, download.suggestedFilename());
  assert.ok(clip.frameCount >= 20, `downloaded BVH has ${clip.frameCount} frames`);
  assert.equal(clip.canonical().positions.length, clip.frameCount * 21 * 3, 'it maps onto the canonical skeleton again');
  // Its joints are named as in the dropped file (every canonical joint of a Bandai rig is one of its joints).
  const original = Clip.parse(fs.readFileSync(new URL('../../../www/data/dataset-1_walk_old_001.bvh', import.meta.url), 'utf8'));
  const own = original.canonical().mapping.joints.map((j) => j.source.name);
  original.free();
  assert.equal(own[0], 'Hips');
  assert.deepEqual(clip.jointNames(), own, 'the download names its joints as the dropped file does');
  clip.free();
  assert.match(download.suggestedFilename(), /^synthesized_run_.*\.bvh$/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a broken file shows file, line and problem next to the drop zone and the earlier state stays', async (ctx) => {
  const { page, problems } = await open(ctx, `${ctx.url}#person=old&observed=walk`);
  await waitReady(page);
  const rowsBefore = await waitPersonTable(page);
  const figures = await figureCount(page);
  const good = await page.evaluate(async () => (await fetch('data/dataset-1_walk_sad_001.bvh')).text());
  const broken = good.replace(/OFFSET[^\n]*\n/, 'OFFSET 0 x 0\n');
  for (let k = 0; k < 3; k++) await drop(page, [{ name: 'broken.bvh', text: broken }, { name: 'notes.txt', text: 'hello' }], 'person');
  await page.waitForFunction(() => document.getElementById('errors').children.length >= 2);
  const errors = await page.$$eval('#errors li', (li) => li.map((l) => l.textContent));
  assert.ok(errors.some((e) => /broken\.bvh line \d+.*not a number: 'x'/.test(e)), errors.join('\n'));
  assert.ok(errors.some((e) => /notes\.txt.*not a \.bvh file/.test(e)), errors.join('\n'));
  assert.equal(await figureCount(page), figures, 'no figure lost or added');
  assert.deepEqual(await waitPersonTable(page), rowsBefore, 'the new-person results are intact');
  assert.equal(await page.evaluate(() => document.body.dataset.state), 'ready');
  await page.screenshot({ path: path.join(SHOTS, 'broken-drop.png') });
  assert.deepEqual(problems, []);
  await page.close();
});

test('a joint name with HTML renders as text, never as markup', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const xss = '<img src=x onerror="window.__xss=1">';
  const text = `HIERARCHY\nROOT Hips\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n JOINT ${xss}\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation Xrotation Yrotation bogus\n }\n}\nMOTION\nFrames: 1\nFrame Time: 0.03\n0 0 0 0 0 0 0 0 0\n`;
  await drop(page, [{ name: `${xss}.bvh`, text }], 'recognize');
  await page.waitForFunction(() => document.getElementById('errors').children.length >= 1);
  const shown = await page.textContent('#errors');
  assert.ok(shown.includes('<img src=x'), `the name is shown as text: ${shown}`);
  assert.equal(await page.$$eval('#errors img, #labels img, table img', (n) => n.length), 0, 'no element was made from file text');
  assert.equal(await page.evaluate(() => window.__xss), undefined);
  assert.deepEqual(problems, []);
  await page.close();
});

test('held-out person from the URL: synthesized vs real with errors and NN verdicts; state goes back to the URL', async (ctx) => {
  const { page, problems } = await open(ctx, `${ctx.url}#person=childish&observed=walk,run&method=centred`);
  await waitReady(page);
  const rows = await waitPersonTable(page);
  assert.equal(await page.inputValue('#held-out'), 'childish');
  assert.equal(await page.inputValue('#method'), 'centred');
  assert.deepEqual(rows.filter((r) => r[1] === 'observed').map((r) => r[0]).sort(), ['run', 'walk']);
  for (const r of rows) {
    assert.ok(Number(r[2]) > 0 && Number(r[2]) < 60, `MPJPE of ${r[0]}: ${r[2]} cm`);
    assert.match(r[5], /^[✓✗] \S+ \S+/, 'NN verdict among all real motions');
  }
  await page.selectOption('#held-out', 'old');
  await page.waitForFunction(() => location.hash.includes('person=old'));
  assert.match(await page.evaluate(() => location.hash), /method=centred/);
  await canvasShot(page, 'held-out-old');
  assert.deepEqual(problems, []);
  await page.close();
});

test('the mirror prior: an observed walk-left gives the walk-right, closer to the real one; the option turns it off', async (ctx) => {
  const { page, problems } = await open(ctx, `${ctx.url}#person=old&observed=walk-left`);
  await waitReady(page);
  const right = (rows) => rows.find((r) => r[0] === 'walk-right');
  const mirrored = right(await waitPersonTable(page));
  assert.equal(mirrored[1], 'mirrored');
  await page.click('[data-tab=method]');
  assert.equal(await page.isChecked('#mirror'), true);
  await page.uncheck('#mirror');
  await page.waitForFunction(() => location.hash.includes('mirror=off'));
  await page.waitForFunction(() => [...document.querySelectorAll('#person-table tbody tr')].some((r) => r.cells[0].textContent === 'walk-right' && r.cells[1].textContent === 'synthesized'));
  const modelled = right(await waitPersonTable(page));
  assert.ok(Number(mirrored[2]) < Number(modelled[2]), `walk-right: mirrored ${mirrored[2]} cm vs model ${modelled[2]} cm`);
  // The paper's plain method is never mirrored.
  await page.check('#mirror');
  await page.selectOption('#method', 'plain');
  assert.equal(await page.isDisabled('#mirror'), true);
  await page.waitForFunction(() => location.hash.includes('method=plain'));
  assert.equal(right(await waitPersonTable(page))[1], 'synthesized');
  assert.deepEqual(problems, []);
  await page.close();
});

test('recognition, new action (basis C), style blend and method options work in the page', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await page.click('[data-tab=recognize]');
  const walkSad = await page.$eval('#recognize-file', (s) => [...s.options].find((o) => o.textContent.includes('walk_sad_001')).value);
  await page.selectOption('#recognize-file', walkSad);
  assert.match(await page.textContent('#recognize-verdict'), /nearest person sad, action walk/);
  assert.ok((await page.$$('#recognize-table tbody tr')).length === 15);

  await page.click('[data-tab=action]');
  await page.selectOption('#held-out-action', 'dash');
  await page.selectOption('#action-person', 'happy');
  await page.waitForFunction(() => document.querySelectorAll('#action-table tbody tr').length === 15);
  const action = await page.$$eval('#action-table tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  assert.ok(action.every((r) => Number(r[2]) >= 0), 'MPJPE for every person');

  await page.click('[data-tab=blend]');
  const before = await figureCount(page);
  await page.selectOption('#blend-a', 'old');
  await page.selectOption('#blend-b', 'active');
  await page.fill('#blend-t', '0.25');
  await page.dispatchEvent('#blend-t', 'input');
  await page.waitForFunction(() => location.hash.includes('blend=old%2Cactive%2C0.25'));
  assert.ok(await figureCount(page) >= before, 'the blended row is shown');
  await canvasShot(page, 'blend');

  await page.click('[data-tab=method]');
  await page.selectOption('#method', 'plain');
  assert.match(await page.textContent('#method-description'), /paper/);
  assert.match(await page.evaluate(() => location.hash), /method=plain/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a dropped clip of a known person becomes a new action synthesized for everyone (basis C)', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const before = await figureCount(page);
  await drop(page, [{ name: 'mystery.bvh', url: 'data/dataset-1_walk_happy_002.bvh' }], 'action');
  await page.waitForFunction(() => document.querySelectorAll('#action-table tbody tr').length === 15, null, { timeout: 60000 });
  const rows = await page.$$eval('#action-table tbody tr', (r) => r.map((x) => [...x.cells].map((c) => c.textContent)));
  assert.deepEqual(rows.filter((r) => r[1] === 'observed').map((r) => r[0]), ['happy'], 'its performer is recognized from the motion');
  assert.equal(await figureCount(page), before + 15, 'a new column of 15 figures');
  assert.ok((await page.$$eval('#labels span', (s) => s.map((x) => x.textContent))).includes('mystery'));
  await canvasShot(page, 'new-action-dropped');
  assert.deepEqual(problems, []);
  await page.close();
});

test('plots and the leave-one-out table are computed in the browser', async (ctx) => {
  const { page, problems } = await open(ctx, `${ctx.url}#view=plots`);
  await waitReady(page);
  assert.ok((await page.$$('#plot-spectra polyline')).length >= 3, 'one spectrum per mode');
  assert.equal((await page.$$('#plot-people circle')).length, 15);
  assert.equal((await page.$$('#plot-actions circle')).length, 6);
  await page.click('#run-loo');
  await page.waitForFunction(() => document.querySelectorAll('#loo-table tbody tr').length > 5, null, { timeout: 120000 });
  const table = await page.$$eval('#loo-table tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  assert.ok(table.some((r) => r[1] === 'plain'), 'the paper method is a row');
  assert.ok(table.some((r) => /noise floor/.test(r[0])), 'the noise floor is a row');
  assert.match(await page.textContent('#loo-time'), /\d+ cases in \d+ ms/);
  // The browser's table is the CLI's: same data, same reference body, same phase alignment, to
  // the two decimals it shows. The summary is a part of the table; "every variant" is all of it.
  const cli = JSON.parse(execFileSync('cargo', ['run', '--release', '--quiet', '--bin', 'mosig', '--', 'eval', '--data', path.join(HERE, '../../../www/data'), '--json'], { maxBuffer: 64 << 20 }));
  const same = (mine, row) => {
    assert.ok(mine, `the page's table has the CLI's row ${row.section} / ${row.method}`);
    const near = (a, b, tol, what) => assert.ok(Math.abs(Number(a) - b) <= tol, `${what} of ${row.section} / ${row.method}: page ${a}, CLI ${b}`);
    near(mine[3], row.mpjpe_cm, 0.0051, 'MPJPE');
    if (row.nn_action_pct == null) assert.equal(mine[7], '', `NN-action of ${row.section} / ${row.method}`);
    else near(mine[7], row.nn_action_pct, 0.051, 'NN-action');
  };
  for (const mine of table) same(mine, cli.table.rows.find((r) => r.section === mine[0] && r.method === mine[1]) ?? { section: mine[0], method: mine[1] });
  assert.ok(table.length < cli.table.rows.length, 'the summary is shorter than the whole table');
  // Every variant on two web workers, each computing a part of the held-out rows: the merged
  // table is the CLI's too.
  await page.check('#loo-all');
  await page.evaluate(() => window.mosig.runLeaveOneOut({ workers: 2 }));
  assert.match(await page.textContent('#loo-time'), /\d+ cases in \d+ ms on 2 workers/);
  const all = await page.$$eval('#loo-table tbody tr', (rows) => rows.map((r) => [...r.cells].map((c) => c.textContent)));
  assert.equal(all.length, cli.table.rows.length);
  for (const row of cli.table.rows) same(all.find((r) => r[0] === row.section && r[1] === row.method), row);
  await page.screenshot({ path: path.join(SHOTS, 'leave-one-out.png'), fullPage: true });
  assert.deepEqual(problems, []);
  await page.close();
});

test('a dropped folder of files with labels builds a model of its own', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const people = ['happy', 'sad', 'angry'];
  const actions = ['walk', 'run'];
  const files = people.flatMap((p) => actions.map((a) => ({ name: `mine/${p}-${a}.bvh`, url: `data/dataset-1_${a}_${p}_001.bvh` })));
  await drop(page, files, 'dataset');
  await page.waitForFunction(() => document.querySelectorAll('#data-table tbody tr').length === 6);
  await page.fill('#pattern', '{person}-{action}');
  await page.click('#apply-pattern');
  // Files are listed by name: mine/angry-run.bvh first.
  await page.waitForFunction(() => document.querySelector('#data-table tbody tr input').value === 'angry');
  // Rename that person by hand in both of their rows.
  for (const row of [1, 2]) {
    const input = page.locator(`#data-table tbody tr:nth-child(${row}) input`).first();
    await input.fill('furious');
    await input.dispatchEvent('change');
  }
  await page.click('#build-own');
  await page.waitForFunction(() => /your data: 3 people × 2 actions/.test(document.getElementById('status').textContent));
  assert.equal(await figureCount(page), 6);
  const labels = await page.$$eval('#labels span', (s) => s.map((x) => x.textContent));
  assert.ok(labels.includes('furious') && labels.includes('run') && !labels.includes('angry'), labels.join(','));
  await canvasShot(page, 'own-data');
  await page.click('#back-default');
  assert.ok(await figureCount(page) >= 90, `${await figureCount(page)} figures; ${await page.textContent('#errors')}`);
  assert.deepEqual(problems, []);
  await page.close();
});


// The page as a first-time visitor meets it: no dead ends or wrong states, the story and legend,
// the focus view, plots that read, small screens, keyboard and accessibility (large files:
// bigfiles.mjs).

import assert from 'node:assert/strict';
import { test, open, waitReady, waitPersonTable, SHOTS } from '../harness.mjs';
import { decodePng } from '../png.mjs';

/** Opens the page at 1400 × 1000 (optionally with a hash) and waits until it is ready. */
async function ready(ctx, hash = '', viewport = { width: 1400, height: 1000 }) {
  const page = await ctx.browser.newPage({ viewport });
  const { problems } = await open(ctx, `${ctx.url}${hash}`, page);
  await waitReady(page);
  return { page, problems };
}

/** Figures in the scene drawn in the synthesized or observed colours. */
const synthesizedFigures = (page) => page.evaluate(() => window.mosig.scene.figures
  .filter((f) => (f.color[0] === 1 && f.color[1] === 0.45) || (f.color[0] === 0.45 && f.color[1] === 0.85)).length);

test('visitor: loop off stops the figures at the end, the button says Play, and Play starts them again', async (ctx) => {
  const { page, problems } = await ready(ctx);
  for (let k = 0; k < 8; k++) await page.keyboard.press('+');
  await page.keyboard.press('l');
  assert.equal(await page.isChecked('#loop'), false);
  await page.waitForFunction(() => document.getElementById('play').textContent === 'Play', null, { timeout: 5000 });
  const end = await page.inputValue('#scrub');
  await page.waitForTimeout(300);
  assert.equal(await page.inputValue('#scrub'), end, 'stopped at the end');
  const restarted = await page.evaluate(() => {
    document.getElementById('play').click();
    const { time, playing } = window.mosig.view.playback;
    return { time, playing, label: document.getElementById('play').textContent };
  });
  assert.deepEqual(restarted, { time: 0, playing: true, label: 'Pause' }, 'Play starts again from the beginning');
  await page.waitForFunction(() => window.mosig.view.playback.time > 0, null, { timeout: 5000 });
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: Recognition shows a verdict when opened, each ranking in its own order', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await page.click('#tabs button[data-tab=recognize]');
  await page.waitForFunction(() => document.getElementById('recognize-verdict').textContent !== '', null, { timeout: 10000 });
  const verdict = await page.textContent('#recognize-verdict');
  const column = (table, k) => page.$$eval(`#${table} tbody tr`, (rows, k) => rows.map((r) => r.cells[k].textContent), k);
  const residuals = (await column('recognize-actions', 1)).map(Number);
  assert.ok(residuals.length >= 6, 'every action is ranked');
  assert.deepEqual([...residuals].sort((a, b) => a - b), residuals, 'actions ranked by fit residual');
  const distances = (await column('recognize-table', 1)).map(Number);
  assert.deepEqual([...distances].sort((a, b) => a - b), distances, 'people ranked by distance');
  const [bestAction] = await column('recognize-actions', 0);
  const [bestPerson] = await column('recognize-table', 0);
  assert.match(verdict, new RegExp(`nearest person ${bestPerson}, action ${bestAction}\\b`));
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: New action shows its column when opened and gives it back on another tab', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await page.click('#tabs button[data-tab=action]');
  await page.waitForFunction(() => document.querySelectorAll('#action-table tbody tr').length >= 10, null, { timeout: 20000 });
  assert.ok(await synthesizedFigures(page) >= 10, 'the held-out action is synthesized for everyone');
  await page.click('#tabs button[data-tab=method]');
  assert.equal(await synthesizedFigures(page), 0, 'the recordings are back in the column');
  assert.equal(await page.textContent('#status'), '', 'the New action status goes with its panel');
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: an unknown method in the address is said, replaced by the default, and holding out works', async (ctx) => {
  const { page } = await ready(ctx, '#method=bogus');
  assert.match(await page.textContent('#errors'), /no method "bogus"/);
  assert.ok(await page.evaluate(() => window.mosig.page.model !== null), 'a model is built');
  assert.equal(await page.evaluate(() => window.mosig.page.method), 'best');
  assert.doesNotMatch(await page.evaluate(() => location.hash), /bogus/);
  await page.selectOption('#held-out', 'old');
  await page.waitForFunction(() => document.querySelectorAll('#person-table tbody tr').length >= 6, null, { timeout: 20000 });
  await page.close();
});

test('visitor: editing the address hash on an open page applies it', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await page.evaluate(() => { location.hash = '#person=old&method=plain&view=method'; });
  await page.waitForFunction(() => document.querySelectorAll('#person-table tbody tr').length >= 6, null, { timeout: 20000 });
  assert.equal(await page.inputValue('#method'), 'plain');
  assert.equal(await page.inputValue('#held-out'), 'old');
  assert.equal(await page.isHidden('#panel-method'), false, 'the hash opens its tab');
  assert.match(await page.textContent('#method-description'), /plain|paper/i);
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: a person rank beyond the people is said and replaced by their number', async (ctx) => {
  const { page, problems } = await ready(ctx, '#view=method');
  const people = await page.evaluate(() => window.mosig.page.people.length);
  await page.fill('#rank-person', '99');
  await page.dispatchEvent('#rank-person', 'change');
  assert.match(await page.textContent('#errors'), new RegExp(`99 is more than the ${people} people`));
  assert.equal(await page.inputValue('#rank-person'), String(people));
  assert.equal(await page.evaluate(() => window.mosig.page.ranks.person), people);
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: +/− keep the speed in the slider range; arrows on the focused slider change the speed', async (ctx) => {
  const { page, problems } = await ready(ctx);
  for (let k = 0; k < 25; k++) await page.keyboard.press('+');
  assert.equal(await page.textContent('#speed-value'), '3.00×');
  for (let k = 0; k < 40; k++) await page.keyboard.press('-');
  assert.equal(await page.textContent('#speed-value'), '0.10×');
  await page.focus('#speed');
  await page.keyboard.press('ArrowRight');
  assert.equal(await page.textContent('#play'), 'Pause', 'an arrow on the slider does not step (and pause) the frames');
  assert.equal(await page.textContent('#speed-value'), '0.15×');
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: the Style blend hint names the row the blend is drawn in', async (ctx) => {
  const { page } = await ready(ctx, '#view=blend');
  const hint = await page.textContent('#panel-blend .hint');
  assert.doesNotMatch(hint, /top row/);
  assert.match(hint, /front row/);
  // The blend's figures are the row nearest the camera: the largest z.
  const rows = await page.evaluate(() => {
    const z = window.mosig.scene.figures.map((f) => f.offset[2]);
    const blend = window.mosig.scene.figures.filter((f) => f.color[0] === 0.75).map((f) => f.offset[2]);
    return { front: Math.max(...z), blend: Math.min(...blend) };
  });
  assert.equal(rows.blend, rows.front);
  await page.close();
});

test('visitor: with no observed action ticked the held-out person is not synthesized from walk', async (ctx) => {
  const { page, problems } = await ready(ctx, '#person=old');
  await page.waitForFunction(() => document.querySelectorAll('#person-table tbody tr').length >= 6, null, { timeout: 20000 });
  await page.uncheck('#observed input[value=walk]');
  await page.waitForFunction(() => document.querySelectorAll('#person-table tbody tr').length === 0, null, { timeout: 10000 });
  assert.match(await page.textContent('#status'), /no observed action/);
  assert.equal(await synthesizedFigures(page), 0);
  assert.deepEqual(problems, []);
  await page.close();
});

/** Visible labels of `host` overlapping one another: pairs of their texts. */
const overlaps = (page, host) => page.$$eval(`${host} span`, (spans) => {
  const boxes = spans.filter((s) => !s.hidden && s.offsetParent !== null).map((s) => [s.textContent, s.getBoundingClientRect()]);
  const out = [];
  for (let i = 0; i < boxes.length; i++) {
    for (let j = i + 1; j < boxes.length; j++) {
      const [a, b] = [boxes[i][1], boxes[j][1]];
      if (a.left < b.right && b.left < a.right && a.top < b.bottom && b.top < a.bottom) out.push(`${boxes[i][0]} / ${boxes[j][0]}`);
    }
  }
  return out;
});

/** Heights in CSS pixels of the figures drawn now (the focus view's or the grid's). */
const figureHeights = (page) => page.evaluate(() => window.mosig.view.boxes().map((b) => b.y1 - b.y0));

test('visitor: the first screen says what it shows and what to try, with the details one click away and a legend', async (ctx) => {
  const { page, problems } = await ready(ctx);
  const see = await page.locator('#story-see').boundingBox();
  const tryIt = await page.locator('#story-try').boundingBox();
  const canvas = await page.locator('#view').boundingBox();
  assert.ok(see && tryIt && tryIt.y + tryIt.height <= canvas.y, 'the story stands above the figures');
  assert.match(await page.textContent('#story-see'), /row .* style .* column .* action/s);
  assert.match(await page.textContent('#story-try'), /drop a walk of your own.*hold out/s);
  assert.equal(await page.evaluate(() => document.getElementById('how').open), false, 'the method is one click away');
  assert.match(await page.textContent('#how'), /N-mode SVD/);
  const legend = await page.$$eval('#legend li', (items) => items.map((li) => [li.textContent, getComputedStyle(li.querySelector('.swatch')).backgroundColor]));
  for (const name of ['recorded', 'observed', 'synthesized', 'mirrored']) assert.ok(legend.some(([t]) => t.startsWith(name)), `the legend names ${name}`);
  // The recorded swatch is the figures' colour.
  const figure = await page.evaluate(() => window.mosig.scene.figures[0].color.map((c) => Math.round(c * 255)));
  assert.equal(legend.find(([t]) => t.startsWith('recorded'))[1], `rgb(${figure.join(', ')})`);
  await page.screenshot({ path: `${SHOTS}/first-screen.png` });
  await page.click('#try-hold-out');
  assert.equal(await page.isHidden('#panel-person'), false);
  assert.equal(await page.evaluate(() => document.activeElement.id), 'held-out');
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: selecting a person opens the focus view: recorded and synthesized pairs ≥ 150 px with their errors, labels apart', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await page.selectOption('#held-out', 'old');
  await page.waitForFunction(() => document.getElementById('stage').classList.contains('focus'), null, { timeout: 20000 });
  await page.waitForTimeout(300);
  const actions = await page.evaluate(() => window.mosig.page.actions.length);
  const heights = await figureHeights(page);
  assert.equal(heights.length, 2 * actions, 'a recorded and a synthesized figure per action');
  assert.ok(Math.min(...heights) >= 150, `every figure ≥ 150 px tall (${heights.map(Math.round).join(' ')})`);
  const captions = await page.$$eval('#focus-labels span.caption', (s) => s.filter((x) => !x.hidden).map((x) => x.textContent));
  assert.equal(captions.filter((c) => /MPJPE \d+\.\d cm/.test(c)).length, actions, 'each synthesized figure has its errors');
  assert.deepEqual(await overlaps(page, '#focus-labels'), []);
  await page.screenshot({ path: `${SHOTS}/focus-view.png` });
  // Overlaid: each pair shares one place; from the side: turned a quarter.
  const xs = () => page.evaluate(() => window.mosig.view.boxes().map((b) => Math.round((b.x0 + b.x1) / 2)));
  await page.click('#focus-overlay');
  const overlaid = await xs();
  assert.ok(overlaid.every((x, i) => i % 2 === 1 || Math.abs(x - overlaid[i + 1]) < 40), 'pairs overlaid');
  await page.click('#focus-overlay');
  await page.click('#focus-side');
  assert.equal(await page.getAttribute('#focus-side', 'aria-pressed'), 'true');
  assert.ok(Math.min(...(await figureHeights(page))) >= 150);
  // The grid is one click away, framed so that every figure is ≥ 60 px tall, its labels apart.
  await page.click('#focus-toggle');
  assert.equal(await page.evaluate(() => document.getElementById('stage').classList.contains('focus')), false);
  await page.waitForTimeout(300);
  const grid = await figureHeights(page);
  assert.ok(grid.length > 90, 'the grid with the person\'s rows');
  assert.ok(Math.min(...grid) >= 60, `grid figures ≥ 60 px (smallest ${Math.min(...grid).toFixed(0)})`);
  assert.deepEqual(await overlaps(page, '#labels'), []);
  await page.keyboard.press('g');
  assert.equal(await page.evaluate(() => document.getElementById('stage').classList.contains('focus')), true, 'G goes back');
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: grid labels never overlap as the camera orbits and zooms', async (ctx) => {
  const { page, problems } = await ready(ctx);
  const canvas = await page.locator('#view').boundingBox();
  const cx = canvas.x + canvas.width / 2;
  const cy = canvas.y + canvas.height / 2;
  for (const [dx, dy, wheel] of [[0, 0, 0], [300, 0, 0], [-200, 120, 0], [0, 0, 900], [0, 0, -2500]]) {
    await page.mouse.move(cx, cy);
    await page.mouse.down();
    await page.mouse.move(cx + dx, cy + dy, { steps: 4 });
    await page.mouse.up();
    if (wheel) await page.mouse.wheel(0, wheel);
    await page.waitForTimeout(250);
    assert.deepEqual(await overlaps(page, '#labels'), [], `after a drag of ${dx}, ${dy} and a wheel of ${wheel}`);
  }
  assert.deepEqual(problems, []);
  await page.close();
});

/**
 * Figures of the view (the grid's or the focus view's) with fewer than `min` lit pixels inside
 * their box on a screenshot of the paused canvas, labels hidden: `[index]`.
 */
async function undrawnFigures(page, min = 12) {
  const boxes = await page.evaluate(() => window.mosig.view.boxes());
  const labels = (visibility) => page.evaluate((v) => ['labels', 'focus-labels'].forEach((id) => { document.getElementById(id).style.visibility = v; }), visibility);
  await labels('hidden');
  await page.waitForTimeout(100);
  const shot = decodePng(await page.locator('#view').screenshot());
  await labels('');
  // Brighter than the background and the ground grid's lines (no channel above 80).
  const lit = (x, y) => {
    const i = 4 * (y * shot.width + x);
    return Math.max(shot.rgba[i], shot.rgba[i + 1], shot.rgba[i + 2]) > 110;
  };
  const out = [];
  boxes.forEach((b, k) => {
    let n = 0;
    for (let y = Math.max(0, Math.floor(b.y0) - 2); y <= Math.min(shot.height - 1, Math.ceil(b.y1) + 2); y++) {
      for (let x = Math.max(0, Math.floor(b.x0) - 2); x <= Math.min(shot.width - 1, Math.ceil(b.x1) + 2); x++) if (lit(x, y)) n++;
    }
    if (n < min) out.push(k);
  });
  return { count: boxes.length, out };
}

test('visitor: every figure is drawn, in the grid, with extra rows and in the focus view', async (ctx) => {
  const { page, problems } = await ready(ctx);
  const pause = () => page.evaluate(() => window.mosig.view.playback.playing && document.getElementById('play').click());
  await pause();
  const grid = await undrawnFigures(page);
  assert.ok(grid.count >= 90, `the grid has its ${grid.count} figures`);
  assert.deepEqual(grid.out, [], `figures of the grid with nothing drawn in their box (of ${grid.count})`);
  // Holding out a person adds rows: more quads than the first frame drew.
  await page.selectOption('#held-out', 'old');
  await page.waitForFunction(() => document.getElementById('stage').classList.contains('focus'), null, { timeout: 20000 });
  await pause();
  const focus = await undrawnFigures(page);
  assert.deepEqual(focus.out, [], `figures of the focus view with nothing drawn (of ${focus.count})`);
  await page.click('#focus-toggle');
  await page.waitForFunction(() => !document.getElementById('stage').classList.contains('focus'));
  await pause();
  const more = await undrawnFigures(page);
  assert.ok(more.count > grid.count, `the grid has the extra rows (${more.count} figures)`);
  assert.deepEqual(more.out, [], `figures of the grid with extra rows with nothing drawn (of ${more.count})`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: plots have axes with ticks and values, titled axes, labels apart, hover values, and units', async (ctx) => {
  const { page, problems } = await ready(ctx, '#view=plots');
  await page.waitForFunction(() => document.querySelectorAll('#plot-people circle').length > 0, null, { timeout: 10000 });
  for (const id of ['plot-spectra', 'plot-people', 'plot-actions']) {
    const ticks = await page.$$eval(`#${id} .plot-tick`, (t) => t.map((x) => x.textContent));
    assert.ok(ticks.length >= 6 && ticks.every((t) => /^-?[\d.e-]+$/.test(t)), `#${id} has tick values (${ticks.join(' ')})`);
    const titles = await page.$$eval(`#${id} .plot-axis-title`, (t) => t.map((x) => x.textContent));
    assert.equal(titles.length, 2, `#${id} names both axes`);
    const hovers = await page.$$eval(`#${id} circle`, (c) => c.map((x) => x.querySelector('title')?.textContent ?? ''));
    assert.ok(hovers.every((h) => /\d\.\d/.test(h)), `every point of #${id} shows its values on hover`);
    const clash = await page.$$eval(`#${id} text`, (texts) => {
      const b = texts.map((t) => [t.textContent, t.getBoundingClientRect()]);
      const out = [];
      for (let i = 0; i < b.length; i++) for (let j = i + 1; j < b.length; j++) {
        const [p, q] = [b[i][1], b[j][1]];
        if (p.left < q.right - 1 && q.left < p.right - 1 && p.top < q.bottom - 1 && q.top < p.bottom - 1) out.push(`${b[i][0]} / ${b[j][0]}`);
      }
      return out;
    });
    assert.deepEqual(clash, [], `no text of #${id} overlaps another`);
  }
  assert.match(await page.textContent('#plot-people'), /signature/);
  assert.match(await page.textContent('#plot-actions'), /action coordinate 1/);
  const actionLabels = await page.$$eval('#plot-actions .plot-label', (t) => t.map((x) => x.textContent).sort());
  assert.deepEqual(actionLabels, [...(await page.evaluate(() => window.mosig.page.actions))].sort(), 'every action is named in its space');
  await page.locator('.plots').screenshot({ path: `${SHOTS}/plots.png` });
  await page.click('#run-loo');
  await page.waitForFunction(() => document.querySelectorAll('#loo-table tbody tr').length > 0, null, { timeout: 120000 });
  const columns = await page.$$eval('#loo-table th', (th) => th.map((x) => x.textContent));
  for (const c of columns.filter((c) => !['section', 'method', 'cases'].includes(c))) assert.match(c, /(cm|cm\/s| s|%)$/, `column "${c}" has a unit`);
  assert.deepEqual(problems, []);
  await page.close();
});

/** WCAG contrast ratio of every visible text against its (first opaque) background, lowest first. */
const contrasts = (page) => page.evaluate(() => {
  const rgb = (c) => (c.match(/[\d.]+/g) || []).map(Number);
  const lum = ([r, g, b]) => {
    const f = (v) => ((v /= 255) <= 0.03928 ? v / 12.92 : ((v + 0.055) / 1.055) ** 2.4);
    return 0.2126 * f(r) + 0.7152 * f(g) + 0.0722 * f(b);
  };
  const background = (el) => {
    for (let e = el; e; e = e.parentElement) {
      // Text over the canvas stands on the canvas's clear colour.
      if (e.id === 'labels' || e.id === 'focus-labels') return [18, 20, 25];
      const c = rgb(getComputedStyle(e).backgroundColor);
      if (c.length === 3 || (c.length === 4 && c[3] > 0.5)) return c.slice(0, 3);
    }
    return rgb(getComputedStyle(document.body).backgroundColor);
  };
  const out = [];
  const walker = document.createTreeWalker(document.body, NodeFilter.SHOW_TEXT);
  for (let n = walker.nextNode(); n; n = walker.nextNode()) {
    const el = n.parentElement;
    if (!n.textContent.trim() || !el || el.closest('[hidden], dialog:not([open]), title, option')) continue;
    const box = el.getBoundingClientRect();
    const style = getComputedStyle(el);
    if (box.width === 0 || style.visibility === 'hidden' || style.display === 'none') continue;
    const fg = el instanceof SVGElement ? rgb(style.fill) : rgb(style.color);
    const [a, b] = [lum(fg), lum(background(el))];
    out.push([((Math.max(a, b) + 0.05) / (Math.min(a, b) + 0.05)), n.textContent.trim().slice(0, 40)]);
  }
  return out.sort((x, y) => x[0] - y[0]);
});

test('visitor: keyboard: every control reachable with a visible focus, ? lists the shortcuts, labelled controls, contrast ≥ 4.5', async (ctx) => {
  const { page, problems } = await ready(ctx, '#person=old');
  await page.waitForFunction(() => document.querySelectorAll('#person-table tbody tr').length >= 6, null, { timeout: 20000 });
  // Tab through the page: every control of the first screen and the open panel gets the focus, drawn.
  const reached = new Set();
  for (let k = 0; k < 80; k++) {
    await page.keyboard.press('Tab');
    const f = await page.evaluate(() => {
      const e = document.activeElement;
      // Past the last control the focus leaves the page for the browser's own UI, then comes back.
      if (e === document.body || e === null) return null;
      const s = getComputedStyle(e);
      return { id: e.id || e.textContent.trim().slice(0, 20), outline: s.outlineStyle !== 'none' && parseFloat(s.outlineWidth) >= 2 };
    });
    if (f === null) continue;
    assert.ok(f.outline, `the focus on ${f.id} is visible`);
    reached.add(f.id);
  }
  for (const id of ['try-drop', 'try-hold-out', 'view', 'play', 'speed', 'scrub', 'loop', 'choose-files', 'choose-folder', 'drop-role', 'tab-recognize', 'held-out', 'focus-toggle', 'show-keys']) {
    assert.ok(reached.has(id), `#${id} is reachable by Tab (reached: ${[...reached].join(', ')})`);
  }
  // Every control has an accessible name.
  const unnamed = await page.$$eval('button, input:not([type=hidden]):not([hidden]), select, canvas', (els) => els.filter((e) => {
    if (e.hidden || e.closest('[hidden]')) return false;
    const label = e.getAttribute('aria-label') || e.labels?.[0]?.textContent || e.textContent || e.title;
    return !label || !label.trim();
  }).map((e) => e.id || e.outerHTML.slice(0, 60)));
  assert.deepEqual(unnamed, []);
  await page.focus('body');
  await page.keyboard.press('?');
  assert.equal(await page.evaluate(() => document.getElementById('shortcuts').open), true, '? opens the shortcuts');
  const listed = await page.textContent('#shortcut-list');
  for (const key of ['space', 'L', 'F', 'G', '?']) assert.ok(listed.includes(key), `the list names ${key}`);
  await page.keyboard.press('Escape');
  assert.equal(await page.evaluate(() => document.getElementById('shortcuts').open), false);
  const low = (await contrasts(page)).filter(([c]) => c < 4.5);
  assert.deepEqual(low.map(([c, t]) => `${c.toFixed(2)} ${t}`), [], 'text contrast ≥ 4.5:1');
  assert.deepEqual(problems, []);
  await page.close();
});

test('visitor: at 390 × 844 the panels stack, the canvas fits, one finger orbits and two pinch', async (ctx) => {
  const page = await ctx.browser.newPage({ viewport: { width: 390, height: 844 }, hasTouch: true, isMobile: true });
  const { problems } = await open(ctx, ctx.url, page);
  await waitReady(page);
  assert.ok(await page.evaluate(() => document.documentElement.scrollWidth <= 390), 'nothing wider than the screen');
  const canvas = await page.locator('#view').boundingBox();
  assert.ok(canvas.x >= 0 && canvas.x + canvas.width <= 390 && canvas.height >= 250 && canvas.height <= 844, `the canvas fits (${JSON.stringify(canvas)})`);
  const zone = await page.locator('#drop-zone').boundingBox();
  const messages = await page.locator('#messages').boundingBox();
  assert.ok(messages.y >= zone.y + zone.height - 1, 'the drop zone and the messages stack');
  await page.screenshot({ path: `${SHOTS}/small-screen.png` });
  const camera = () => page.evaluate(() => ({ yaw: window.mosig.view.camera.yaw, distance: window.mosig.view.camera.distance }));
  const touch = (moves) => page.evaluate((moves) => {
    const el = document.getElementById('view');
    const r = el.getBoundingClientRect();
    const fire = (type, id, [x, y]) => el.dispatchEvent(new PointerEvent(type, { pointerId: id, pointerType: 'touch', isPrimary: id === 1, clientX: r.left + x, clientY: r.top + y, bubbles: true }));
    for (const [type, id, at] of moves) fire(type, id, at);
  }, moves);
  const before = await camera();
  await touch([['pointerdown', 1, [100, 150]], ['pointermove', 1, [140, 150]], ['pointermove', 1, [180, 150]], ['pointerup', 1, [180, 150]]]);
  const orbited = await camera();
  assert.ok(Math.abs(orbited.yaw - before.yaw) > 0.2, 'one finger orbits');
  await touch([['pointerdown', 1, [150, 150]], ['pointerdown', 2, [200, 150]], ['pointermove', 1, [110, 150]], ['pointermove', 2, [240, 150]], ['pointerup', 1, [110, 150]], ['pointerup', 2, [240, 150]]]);
  const pinched = await camera();
  assert.ok(pinched.distance < orbited.distance * 0.6, `two fingers apart zoom in (${orbited.distance.toFixed(0)} → ${pinched.distance.toFixed(0)})`);
  assert.ok(Math.abs(pinched.yaw - orbited.yaw) < 1e-9, 'a pinch does not orbit');
  assert.deepEqual(problems, []);
  await page.close();
});

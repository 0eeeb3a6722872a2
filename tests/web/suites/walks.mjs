// Walks from other floors and cuts, and clips that are not walks: what a drop shows for each.

import assert from 'node:assert/strict';
import { drop, open, test, waitPersonTable, waitReady } from '../harness.mjs';

/** Rewrites the frames of BVH `text` with `edit(values, k)` (values of frame k as strings). */
function editFrames(text, edit, keep = (k) => true) {
  const [head, motion] = text.split('MOTION');
  const lines = motion.trim().split('\n');
  const frames = lines.slice(2).map((l) => l.trim().split(/\s+/)).filter((_, k) => keep(k));
  const rows = frames.map((v, k) => edit(v, k).join(' '));
  return `${head}MOTION\nFrames: ${rows.length}\n${lines[1].trim()}\n${rows.join('\n')}\n`;
}

test('a tilted walk and a 1.3-cycle walk are accepted with their kind; a clip that is not a walk is refused with why', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const walk = await page.evaluate(async () => (await fetch('data/dataset-1_walk_old_001.bvh')).text());
  // The Bandai files' dummy root (joint_Root: X/Y/Z position, Z/X/Y rotation) stands still at
  // zero: a 3° X rotation on it tilts the whole capture, floor included.
  const tilted = editFrames(walk, (v) => { v[4] = '3'; return v; });
  // walk_old_001's right foot lands at frame 61.1 and a cycle lasts about 35.5 frames.
  const short = editFrames(walk, (v) => v, (k) => k >= 61 && k < 61 + 47);
  // One pose held for two seconds: the feet never leave the ground.
  const first = editFrames(walk, (v) => v, (k) => k === 0).trim().split('\n').pop();
  const standing = editFrames(walk, (v, k) => first.split(/\s+/), (k) => k < 60);

  const shown = async () => page.evaluate(() => window.mosig.page.files
    .filter((f) => f && /^(tilted|short|standing)/.test(f.name))
    .map((f) => ({ name: f.name, kind: f.kind, cycles: f.cycles, tilt: f.floorTiltDegrees, refused: f.notLocomotion, why: f.cycleError })));

  await drop(page, [{ name: 'tilted walk.bvh', text: tilted }], 'person');
  await waitPersonTable(page);
  await drop(page, [{ name: 'short walk.bvh', text: short }], 'person');
  await waitPersonTable(page);
  await drop(page, [{ name: 'standing.bvh', text: standing }], 'person');
  await page.waitForFunction(() => [...document.querySelectorAll('#errors li')].some((l) => /standing\.bvh/.test(l.textContent)));

  const files = await shown();
  const by = Object.fromEntries(files.map((f) => [f.name.split(' ')[0].replace('.bvh', ''), f]));
  assert.equal(by.tilted.kind, 'walk', JSON.stringify(by.tilted));
  assert.ok(by.tilted.cycles >= 3, JSON.stringify(by.tilted));
  assert.ok(Math.abs(by.tilted.tilt - 3) < 1, `floor tilt ${by.tilted.tilt}°`);
  assert.equal(by.short.kind, 'walk', JSON.stringify(by.short));
  assert.equal(by.short.cycles, 1, JSON.stringify(by.short));
  assert.equal(by.standing.cycles, 0);
  assert.equal(by.standing.refused, true, JSON.stringify(by.standing));
  const errors = await page.$$eval('#errors li', (li) => li.map((l) => l.textContent));
  assert.ok(errors.some((e) => /standing\.bvh.*refused, not a walk or run: .*foot/.test(e)), errors.join('\n'));
  assert.deepEqual(problems, []);
  await page.close();
});

test('loose files dropped together are one new person, each labelled with its detected kind; a file\'s action can be overridden and the person split', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  // Names that say nothing: the actions come from the kinds the engine detects.
  await drop(page, [
    { name: 'a.bvh', url: 'data/dataset-1_walk_old_001.bvh' },
    { name: 'b.bvh', url: 'data/dataset-1_run_old_001.bvh' },
    { name: 'c.bvh', url: 'data/dataset-1_walk-back_old_001.bvh' },
  ], 'person');
  let rows = await waitPersonTable(page);
  const dropped = () => page.$$eval('#held-out option', (o) => o.map((x) => x.textContent).filter((t) => /\(dropped\)$/.test(t)));
  assert.deepEqual(await dropped(), ['new person 1 (dropped)'], 'three loose files are one person');
  assert.equal(await page.$eval('#held-out', (s) => s.selectedOptions[0].textContent), 'new person 1 (dropped)');
  const summary = () => page.textContent('#drop-walk-summary');
  assert.equal(await summary(), '3 files → one new person: walk, run, walk-back');
  const observed = (table) => table.filter((r) => r[1] === 'observed').map((r) => r[0]).sort();
  assert.deepEqual(observed(rows), ['run', 'walk', 'walk-back'], JSON.stringify(rows));
  const kinds = await page.$$eval('#drop-walk select', (s) => s.map((x) => [x.dataset.file, x.value]));
  assert.deepEqual(kinds, [['a.bvh', 'walk'], ['b.bvh', 'run'], ['c.bvh', 'walk-back']]);
  assert.match(await page.textContent('#drop-walk'), /b\.bvh as .*\(detected run, \d+ % sure\)/);

  // The visitor says the run is a dash: the person is synthesized again from walk, dash, walk-back.
  await page.selectOption('#drop-walk select[data-file="b.bvh"]', 'dash');
  await page.waitForFunction(() => [...document.querySelectorAll('#person-table tbody tr')]
    .some((r) => r.cells[0].textContent === 'dash' && r.cells[1].textContent === 'observed'), null, { timeout: 60000 });
  rows = await waitPersonTable(page);
  assert.deepEqual(observed(rows), ['dash', 'walk', 'walk-back'], JSON.stringify(rows));
  assert.equal(rows.find((r) => r[0] === 'run')[1], 'synthesized');
  assert.equal(await summary(), '3 files → one new person: walk, dash, walk-back');

  // Split: one new person per file, the first selected with its walk alone observed.
  await page.click('#split-drop');
  await page.waitForFunction(() => /3 new people/.test(document.getElementById('drop-walk-summary').textContent));
  assert.deepEqual(await dropped(), ['new person 1 (dropped)', 'b (dropped)', 'c (dropped)']);
  assert.equal(await summary(), '3 files → 3 new people: new person 1: walk; b: dash; c: walk-back');
  assert.equal(await page.$('#split-drop'), null, 'nothing left to split');
  rows = await waitPersonTable(page);
  assert.deepEqual(observed(rows), ['walk'], JSON.stringify(rows));
  assert.deepEqual(problems, []);
  await page.close();
});

test('a walk with a joint name used twice is accepted as a person, the name and its joints said beside the drop zone', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const walk = await page.evaluate(async () => (await fetch('data/dataset-1_walk_old_001.bvh')).text());
  assert.ok(walk.includes('JOINT Toes_R'));
  await drop(page, [{ name: 'twice_toes.bvh', text: walk.replace('JOINT Toes_R', 'JOINT Toes_L') }], 'person');
  await waitPersonTable(page);
  const items = await page.$$eval('#errors li', (li) => li.map((x) => [x.textContent, x.classList.contains('warning')]));
  assert.deepEqual(items.map(([, w]) => w), [true], items.join('\n'));
  assert.match(items[0][0], /^twice_toes\.bvh: warning: joint name 'Toes_L' is used by 2 joints \(indices \d+, \d+\)/);
  assert.deepEqual(problems, []);
  await page.close();
});

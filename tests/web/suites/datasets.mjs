// Page tests of a data set of the user's own: the Build button says why it cannot work, errors
// are seen (newest at the top, in view, gone with their state), and labels come from a labels file.

import assert from 'node:assert/strict';
import { open, waitReady, drop, test } from '../harness.mjs';

/** Drops `people × actions` of dataset-1 as the user's own files named `person-action.bvh`. */
async function dropOwn(page, people, actions) {
  const files = people.flatMap((p) => actions.map((a) => ({ name: `${p}-${a}.bvh`, url: `data/dataset-1_${a}_${p}_001.bvh` })));
  await drop(page, files, 'dataset');
  await page.waitForFunction((n) => document.querySelectorAll('#data-table tbody tr').length >= n, files.length);
}

const buildState = (page) => page.evaluate(() => ({
  disabled: document.getElementById('build-own').disabled,
  why: document.getElementById('build-own-why')?.textContent ?? '(no reason shown)',
}));

test('the Build button is disabled with its reason until the labels form a grid', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await dropOwn(page, ['happy', 'sad'], ['walk']);
  // The default pattern does not fit these names: no labels yet.
  let state = await buildState(page);
  assert.ok(state.disabled && /without a person or an action/.test(state.why), JSON.stringify(state));
  await page.fill('#pattern', '{person}-{action}');
  await page.click('#apply-pattern');
  state = await buildState(page);
  assert.ok(state.disabled && /at least 2 people × 2 actions; the labels give 2 × 1/.test(state.why), JSON.stringify(state));
  await dropOwn(page, ['happy'], ['run']);
  await page.click('#apply-pattern');
  state = await buildState(page);
  assert.ok(state.disabled && /missing: sad\/run/.test(state.why), JSON.stringify(state));
  await dropOwn(page, ['sad'], ['run']);
  await page.click('#apply-pattern');
  state = await buildState(page);
  assert.deepEqual(state, { disabled: false, why: '' });
  await page.click('#build-own');
  await page.waitForFunction(() => /your data: 2 people × 2 actions/.test(document.getElementById('status').textContent));
  assert.deepEqual(problems, []);
  await page.close();
});

test('the newest error is at the top and in view, and errors go with their state', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await dropOwn(page, ['happy', 'sad', 'old'], ['walk', 'run']);
  const good = await page.evaluate(async () => (await fetch('data/dataset-1_walk_sad_001.bvh')).text());
  await drop(page, [{ name: 'broken.bvh', text: good.replace(/OFFSET[^\n]*\n/, 'OFFSET 0 x 0\n') }], 'dataset');
  await page.waitForFunction(() => /broken\.bvh/.test(document.getElementById('errors').textContent));
  // A pattern no name fits: one error per file, above the older one.
  await page.fill('#pattern', '{person}_{action}');
  await page.click('#apply-pattern');
  await page.waitForFunction(() => document.querySelectorAll('#errors li').length === 7);
  const texts = await page.$$eval('#errors li', (li) => li.map((l) => l.textContent));
  assert.ok(/does not match/.test(texts[0]), texts.join('\n'));
  assert.ok(/broken\.bvh/.test(texts[6]), texts.join('\n'));
  const inView = await page.locator('#errors li').first().evaluate((li) => {
    const box = li.getBoundingClientRect();
    const list = li.parentElement.getBoundingClientRect();
    return box.top >= list.top - 1 && box.bottom <= list.bottom + 1 && box.top >= 0 && box.bottom <= innerHeight;
  });
  assert.ok(inView, 'the newest error is in view');
  // A pattern that fits clears the pattern's errors; the broken file's stays.
  await page.fill('#pattern', '{person}-{action}');
  await page.click('#apply-pattern');
  const left = await page.$$eval('#errors li', (li) => li.map((l) => l.textContent));
  assert.equal(left.length, 1, left.join('\n'));
  assert.ok(/broken\.bvh/.test(left[0]), left.join('\n'));
  assert.deepEqual(problems, []);
  await page.close();
});

test('labels come from a labels file and go back out as one', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await dropOwn(page, ['happy', 'sad'], ['walk', 'run']);
  const csv = 'file,person,action,take\n'
    + '"happy-walk.bvh",cheerful,stroll,1\nhappy-run,cheerful,sprint,1\n'
    + 'sad-walk.bvh,gloomy,stroll,1\nsad-run.bvh,gloomy,sprint,1\n';
  await page.setInputFiles('#import-labels', { name: 'labels.csv', mimeType: 'text/csv', buffer: Buffer.from(csv) });
  await page.waitForFunction(() => /Labels of 4 file/.test(document.getElementById('status').textContent));
  const values = await page.$$eval('#data-table tbody input', (inputs) => inputs.map((i) => i.value));
  assert.deepEqual(values.filter((v) => v !== '1').sort(), ['cheerful', 'cheerful', 'gloomy', 'gloomy', 'sprint', 'sprint', 'stroll', 'stroll']);
  assert.deepEqual(await buildState(page), { disabled: false, why: '' });
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#export-labels')]);
  const text = await (await download.createReadStream()).toArray().then((c) => Buffer.concat(c).toString());
  const lines = text.trim().split('\n');
  assert.equal(lines[0], 'file\tperson\taction\ttake');
  assert.ok(lines.includes('happy-run.bvh\tcheerful\tsprint\t1'), text);
  assert.equal(lines.length, 5, text);
  // A bad labels file names its line.
  await page.setInputFiles('#import-labels', { name: 'bad.csv', mimeType: 'text/csv', buffer: Buffer.from('file,person\nx.bvh\n') });
  await page.waitForFunction(() => /bad\.csv line 2/.test(document.getElementById('errors').textContent));
  assert.deepEqual(problems, []);
  await page.close();
});

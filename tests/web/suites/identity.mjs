// A dropped walk stays that person: its verdicts against its own recordings, the observed action
// as recorded and as reconstructed, and the identity slider with the curve it was chosen on.

import assert from 'node:assert/strict';
import { test, open, waitReady, drop, waitPersonTable } from '../harness.mjs';

/** Every text a visitor reads about the new person: the status, the table, the observed line. */
const shownText = (page) => page.evaluate(() => ['status', 'person-table', 'person-observed', 'identity-control']
  .map((id) => document.getElementById(id)?.textContent ?? '').join('\n'));

/**
 * Drops dataset-1's walk of `style` under its own name as a new person; returns the table rows
 * once synthesized at the default identity (known when the curve is measured, on a worker).
 */
async function dropStyle(page, style) {
  await drop(page, [{ name: `dataset-1_walk_${style}_001.bvh`, url: `data/dataset-1_walk_${style}_001.bvh` }], 'person');
  await page.waitForFunction((name) => document.getElementById('status').textContent.startsWith(`${name}: signature`)
    && /for a dropped file: the most identity/.test(document.getElementById('identity-default').textContent), `dataset-1_walk_${style}_001`, { timeout: 120000 });
  return waitPersonTable(page);
}

test('identity: a dropped walk of a dataset style is compared with that style\'s recordings, ✓ where the nearest is theirs, no internal names', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const rows = await dropStyle(page, 'old');
  const text = await shownText(page);
  assert.doesNotMatch(text, /undefined|dropped:|NaN/, text);
  assert.equal(rows.find((r) => r[0] === 'walk')[1], 'observed');
  for (const r of rows) {
    assert.match(r[2], /^\d+\.\d+$/, `every action is compared with a recording of the walk or of old: ${r.join(' | ')}`);
    assert.match(r[6], /^[✓✗] /, `every action has a verdict: ${r.join(' | ')}`);
  }
  // A ✓ names the dropped walk or the style whose recordings are its own; a ✗ names someone else.
  const hits = rows.filter((r) => r[6].startsWith('✓'));
  for (const r of hits) assert.match(r[6], /^✓ (old|dataset-1_walk_old_001)$/, r.join(' | '));
  for (const r of rows.filter((x) => x[6].startsWith('✗'))) assert.doesNotMatch(r[6], /old/, r.join(' | '));
  assert.ok(hits.length >= 1, `at least one action is nearest old's own recording: ${rows.map((r) => r[6]).join(', ')}`);
  assert.match(await page.textContent('#status'), /old left out of the model/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('identity: Recognition of a file without labels says no "undefined"', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await drop(page, [{ name: 'mystery.bvh', url: 'data/dataset-1_run_happy_001.bvh' }], 'recognize');
  await page.waitForFunction(() => document.getElementById('recognize-verdict').textContent.includes('mystery'), null, { timeout: 60000 });
  const verdict = await page.textContent('#recognize-verdict');
  assert.match(verdict, /^mystery\.bvh: nearest person \w+, action \w+$/, verdict);
  assert.deepEqual(problems, []);
  await page.close();
});

test('identity: the observed action is shown as recorded and as reconstructed, with its reconstruction error', async (ctx) => {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  const rows = await dropStyle(page, 'tired');
  const walk = rows.find((r) => r[0] === 'walk');
  const line = await page.textContent('#person-observed');
  const m = line.match(/walk: recorded vs reconstructed (\d+\.\d) cm MPJPE/);
  assert.ok(m, line);
  assert.ok(Math.abs(Number(m[1]) - Number(walk[2])) < 0.051, `the line's error is the table's (${m[1]} vs ${walk[2]})`);
  assert.ok(Number(m[1]) > 0 && Number(m[1]) < 15, `a reconstruction, not a copy nor a stranger: ${m[1]} cm`);
  // The grid's rows show both: the recording and the reconstruction of the observed walk.
  const shown = await page.evaluate(() => {
    const { extraRows } = window.mosig.page;
    const pick = (label) => extraRows.find((r) => r.label.endsWith(label)).motions.find((x) => x.action === 'walk');
    return { recorded: pick(': recorded'), reconstructed: pick(': synthesized') };
  });
  assert.ok(Number.isInteger(shown.recorded.file), 'the recorded walk is the dropped file');
  assert.ok(Number.isInteger(shown.reconstructed.id), 'the reconstructed walk is an engine motion');
  assert.deepEqual(problems, []);
  await page.close();
});

test('identity: the slider defaults to the identity chosen on the training data for a dropped file, 0 for a held-out style; moving it re-synthesizes', async (ctx) => {
  const { page, problems } = await open(ctx, `${ctx.url}#person=old&observed=walk`);
  await waitReady(page);
  await waitPersonTable(page);
  assert.equal(await page.inputValue('#identity'), '0', 'a held-out style starts at the error optimum');
  assert.match(await page.textContent('#identity-default'), /default 0 for a held-out style/);
  const heldOut = await waitPersonTable(page);
  await dropStyle(page, 'proud');
  // The default waits for the curve (measured once per grid on a worker), then synthesizes again.
  await page.waitForFunction(() => /for a dropped file: the most identity/.test(document.getElementById('identity-default').textContent), null, { timeout: 120000 });
  const def = Number((await page.textContent('#identity-default')).match(/^default (\d\.\d+) for a dropped file/)[1]);
  assert.equal(Number(await page.inputValue('#identity')), def, 'a dropped file starts at the chosen identity');
  assert.match(await page.textContent('#identity-value'), /\(default\)/);
  // The curve is plotted, one point per identity (hover text: "identity: (MPJPE, NN %)"), and the
  // default is its most identity within +0.5 cm of its lowest error.
  const curve = (await page.$$eval('#identity-curve circle title', (t) => t.map((x) => x.textContent)))
    .map((t) => t.match(/^([\d.]+): \(([\d.]+), ([\d.]+)\)$/).slice(1).map(Number));
  assert.deepEqual(curve.map((p) => p[0]), [0, 0.2, 0.4, 0.6, 0.8, 1]);
  const lowest = Math.min(...curve.map((p) => p[1]));
  const at = curve.find((p) => p[0] === def);
  assert.ok(at[1] <= lowest + 0.5 + 1e-3, `the default is within 0.5 cm of the lowest error: ${JSON.stringify(curve)}`);
  assert.ok(curve.every((p) => p[1] > lowest + 0.5 + 1e-3 || p[2] <= at[2]), `no point within the slack keeps more identity: ${JSON.stringify(curve)}`);
  const atDefault = await waitPersonTable(page);

  // Moving the slider to the additive end re-synthesizes: other errors, and the label follows.
  await page.$eval('#identity', (s) => { s.value = '1'; s.dispatchEvent(new Event('input')); });
  await page.waitForFunction(() => document.getElementById('identity-value').textContent === '1.00');
  const after = await waitPersonTable(page);
  const mpjpe = (rows, a) => Number(rows.find((r) => r[0] === a)[2]);
  assert.notEqual(mpjpe(after, 'run'), mpjpe(atDefault, 'run'), 'the run changed with the identity');
  assert.match(await page.textContent('#status'), /identity 1\.00/);
  assert.notDeepEqual(after, heldOut);
  assert.deepEqual(problems, []);
  await page.close();
});

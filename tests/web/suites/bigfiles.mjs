// Large dropped files: read and parsed on a worker, with a progress bar that says how far each
// stage is in percent and a cancel that leaves the page as it was. The files are made in the page
// from a real walk's frames repeated. How smoothly the figures draw meanwhile, and the memory, are
// speed figures: tests/web/bench-page.mjs reports them.

import assert from 'node:assert/strict';
import { test, open, waitReady, waitPersonTable, drop } from '../harness.mjs';

/** Opens the page and waits until it is ready; records every text the progress bar shows (and sets window.cancelWhen). */
async function ready(ctx) {
  const { page, problems } = await open(ctx, ctx.url);
  await waitReady(page);
  await page.evaluate(() => {
    window.bigTexts = [];
    const text = document.getElementById('big-file-text');
    new MutationObserver(() => window.bigTexts.push(text.textContent)).observe(text, { childList: true, characterData: true, subtree: true });
    // Clicks the bar's cancel as soon as its text matches `source` (a regular expression's).
    window.cancelWhen = (source) => {
      const observer = new MutationObserver(() => {
        if (!new RegExp(source).test(text.textContent)) return;
        observer.disconnect();
        window.cancelledAt = text.textContent;
        document.getElementById('big-file-cancel').click();
      });
      observer.observe(text, { childList: true, characterData: true, subtree: true });
    };
  });
  return { page, problems };
}

/**
 * Drops a BVH of about `mb` MB made in the page from a real walk's frames repeated, as a new
 * person; with `cancelAt` (a regular expression), clicks the progress bar's cancel as soon as its
 * text matches. Resolves to the file's size once the drop is dispatched.
 */
const dropLarge = (page, mb, cancelAt = null) => page.evaluate(async ([mb, cancelAt]) => {
  const text = await (await fetch('data/dataset-1_walk_old_001.bvh')).text();
  const at = text.indexOf('Frame Time');
  const bodyStart = text.indexOf('\n', at) + 1;
  const head = text.slice(0, text.indexOf('Frames', text.indexOf('MOTION')));
  const timeLine = text.slice(at, bodyStart);
  const frames = text.slice(bodyStart).split('\n').filter((l) => l.trim());
  const lines = [];
  let size = 0;
  for (let i = 0; size < mb * 1048576; i++) {
    const line = frames[i % frames.length];
    lines.push(line);
    size += line.length + 1;
  }
  const file = new File([head, `Frames: ${lines.length}\n`, timeLine, lines.join('\n'), '\n'], 'long_walk.bvh', { type: 'text/plain' });
  if (cancelAt) window.cancelWhen(cancelAt);
  const dt = new DataTransfer();
  dt.items.add(file);
  document.getElementById('drop-role').value = 'person';
  document.getElementById('drop-zone').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true }));
  return file.size;
}, [mb, cancelAt?.source ?? null]);

/** The percentages the progress bar showed for `stage`, in order. */
const percents = (texts, stage) => texts.map((t) => new RegExp(`: ${stage} (\\d+) %`).exec(t)).filter(Boolean).map((m) => Number(m[1]));

test('bigfiles: a large BVH shows reading and parsing in percent, rising; cancel while parsing or reading adds nothing and the page goes on', async (ctx) => {
  const { page, problems } = await ready(ctx);
  assert.ok(await dropLarge(page, 40, /parsing [1-9]\d* %/) >= 40 * 1048576);
  // Cancelled, or (without a percentage to cancel at) finished.
  await page.waitForFunction(() => document.getElementById('errors').textContent.includes('cancelled') || window.mosig.page.walks.length > 0, null, { timeout: 300000 });
  const texts = await page.evaluate(() => window.bigTexts);
  const reading = percents(texts, 'reading');
  const parsing = percents(texts, 'parsing');
  assert.ok(new Set(reading).size >= 3, `several reading percentages: ${reading}`);
  assert.deepEqual([...reading].sort((a, b) => a - b), reading, 'reading only rises');
  assert.equal(reading[reading.length - 1], 100, 'the whole file is read before it is parsed');
  assert.ok(parsing.some((p) => p > 0), `a parsing percentage: ${parsing}`);
  assert.deepEqual([...parsing].sort((a, b) => a - b), parsing, 'parsing only rises');
  assert.match(await page.evaluate(() => window.cancelledAt), /^long_walk\.bvh \(40 MB\): parsing [1-9]\d* %/);
  assert.equal(await page.isHidden('#big-file'), true, 'the progress bar goes when cancelled');
  assert.equal(await page.evaluate(() => window.mosig.page.walks.length), 0, 'a cancelled file adds nothing');
  assert.match(await page.textContent('#errors'), /long_walk\.bvh: reading cancelled; not added/);
  // Cancelled while still reading: the same.
  await page.evaluate(() => document.getElementById('errors').replaceChildren());
  await dropLarge(page, 40, /reading [1-9]\d* %/);
  await page.waitForFunction(() => document.getElementById('errors').textContent.includes('cancelled') || window.mosig.page.walks.length > 0, null, { timeout: 300000 });
  assert.match(await page.evaluate(() => window.cancelledAt), /^long_walk\.bvh \(40 MB\): reading [1-9]\d* %/);
  assert.equal(await page.isHidden('#big-file'), true);
  assert.equal(await page.evaluate(() => window.mosig.page.walks.length), 0, 'a file cancelled while read adds nothing');
  // The page goes on: a small walk dropped next is a new person.
  await drop(page, [{ name: 'short walk.bvh', url: 'data/dataset-1_walk_old_001.bvh' }], 'person');
  await waitPersonTable(page);
  assert.deepEqual(await page.evaluate(() => window.mosig.page.walks.map((w) => w.name)), ['short walk']);
  assert.deepEqual(problems, []);
  await page.close();
});

test('bigfiles: a large BVH left to finish is added as a person from its excerpt, the stages shown on the way', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await dropLarge(page, 24);
  await page.waitForFunction(() => window.mosig.page.walks.length === 1, null, { timeout: 300000 });
  assert.match(await page.textContent('#status'), /long_walk\.bvh: 24 MB, \d+ frames and [1-9]\d* cycles found on a worker; the page keeps \d+ frames from the middle/);
  assert.equal(await page.isHidden('#big-file'), true, 'the progress bar goes when done');
  const texts = await page.evaluate(() => window.bigTexts);
  assert.ok(percents(texts, 'reading').includes(100), texts.join('\n'));
  assert.ok(texts.some((t) => /: finding cycles…/.test(t)), texts.join('\n'));
  await waitPersonTable(page);
  assert.deepEqual(problems, []);
  await page.close();
});

test('bigfiles: the identity curve measured in the background pauses while a large BVH is read and goes on once it is done', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await page.selectOption('#held-out', 'old');
  await page.waitForFunction(() => window.mosig.backgroundJobs().running === 1, null, { timeout: 20000 });
  await page.evaluate(() => {
    window.jobsWhileRead = [];
    const text = document.getElementById('big-file-text');
    new MutationObserver(() => window.jobsWhileRead.push(window.mosig.backgroundJobs())).observe(text, { childList: true, characterData: true, subtree: true });
  });
  await dropLarge(page, 24);
  await page.waitForFunction(() => window.mosig.page.walks.length === 1, null, { timeout: 300000 });
  const whileRead = await page.evaluate(() => window.jobsWhileRead);
  assert.ok(whileRead.length > 0);
  assert.deepEqual(whileRead.filter((j) => j.running !== 0 || j.paused !== 1), [], 'the curve paused while the file was read');
  await page.waitForFunction(() => window.mosig.timings.identityCurveMs !== undefined && window.mosig.backgroundJobs().running === 0, null, { timeout: 120000 });
  await page.waitForFunction(() => /default \d\.\d\d for a dropped file/.test(document.getElementById('panel-person').textContent), null, { timeout: 20000 });
  assert.equal(await page.isVisible('#identity-curve'), true, 'the curve is drawn');
  assert.deepEqual(problems, []);
  await page.close();
});

/**
 * Drops the first `count` files of the page's data as a folder of one's own (`own/…`); with
 * `cancelAt`, clicks cancel as soon as the bar's text matches it.
 */
const dropFolder = (page, count, cancelAt = null) => page.evaluate(async ([count, cancelAt]) => {
  const manifest = await (await fetch('data/manifest.json')).json();
  const dt = new DataTransfer();
  for (const f of manifest.files.slice(0, count)) dt.items.add(new File([await (await fetch(`data/${f.file}`)).blob()], `own/${f.file}`));
  if (cancelAt) window.cancelWhen(cancelAt);
  document.getElementById('drop-role').value = 'dataset';
  window.filesBefore = window.mosig.page.files.filter(Boolean).length;
  document.getElementById('drop-zone').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true }));
}, [count, cancelAt?.source ?? null]);

test('bigfiles: a folder of many files is counted in the bar as it is read; cancel while reading adds nothing', async (ctx) => {
  const { page, problems } = await ready(ctx);
  await dropFolder(page, 40);
  await page.waitForFunction(() => window.mosig.page.files.filter(Boolean).length === window.filesBefore + 40, null, { timeout: 120000 });
  const counts = (await page.evaluate(() => window.bigTexts)).map((t) => /^reading (\d+) of 40 files/.exec(t)).filter(Boolean).map((m) => Number(m[1]));
  assert.ok(new Set(counts).size >= 3, `several counts: ${counts}`);
  assert.deepEqual([...counts].sort((a, b) => a - b), counts, 'the count only rises');
  assert.equal(counts[counts.length - 1], 40);
  await page.waitForFunction(() => document.getElementById('big-file').hidden);
  assert.match(await page.textContent('#status'), /40 files of your own added/);
  // Cancelled while read: nothing of that drop is added, and it is said.
  await dropFolder(page, 40, /^reading [1-9]\d* of 40 files/);
  await page.waitForFunction(() => document.getElementById('errors').textContent.includes('cancelled'), null, { timeout: 120000 });
  assert.match(await page.textContent('#errors'), /40 files: reading cancelled; nothing added/);
  assert.equal(await page.evaluate(() => window.mosig.page.files.filter(Boolean).length - window.filesBefore), 0);
  assert.equal(await page.isHidden('#big-file'), true);
  assert.deepEqual(problems, []);
  await page.close();
});

// Page benchmarks in headless Chromium: open → first figures walking, full default-data load +
// model build, the leave-one-out table, frame time with the full grid, the focus view, a 100 MB
// drop and a folder drop (with the frame gaps meanwhile), wasm size.
// Usage: node tests/web/bench-page.mjs [--quick] (--quick: no leave-one-out tables). Prints
// figures; never asserts on time.
// Headless Chromium renders with SwiftShader (CPU), so frame times are an upper bound of a GPU's.

import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { serve, WWW } from './server.mjs';
import { launch } from './browser.mjs';

const wasm = fs.readFileSync(path.join(WWW, 'pkg/motion_signatures_bg.wasm'));
const viewerWasm = fs.readFileSync(path.join(WWW, 'pkg-viewer/motion_signatures_bg.wasm'));
const server = await serve();
const { browser, close } = await launch();
const quick = process.argv.includes('--quick');

/** Resident memory (MB) of this process's descendants: the browser's processes. */
function browserMemoryMb() {
  const children = (pid) => {
    try {
      return fs.readdirSync(`/proc/${pid}/task`).flatMap((t) => fs.readFileSync(`/proc/${pid}/task/${t}/children`, 'utf8').split(' ').filter(Boolean));
    } catch {
      return [];
    }
  };
  let total = 0;
  const todo = children(process.pid);
  while (todo.length) {
    const pid = todo.pop();
    try {
      const rss = /VmRSS:\s+(\d+)/.exec(fs.readFileSync(`/proc/${pid}/status`, 'utf8'));
      if (rss) total += Number(rss[1]) / 1024;
    } catch {
      continue;
    }
    todo.push(...children(pid));
  }
  return total;
}

/** Milliseconds of frames watched before the big drop, for the longest gap without one. */
const QUIET_MS = 3000;

/**
 * Drops a 100 MB BVH (a real walk's frames repeated, made in the page) as a new person, with the
 * grid (every figure) on screen, as a visitor meets the page; returns
 * the time to accepted, the longest gap between drawn frames while it was parsed (and, for
 * comparison, in the QUIET_MS just before the drop), the peak memory of the browser's processes
 * above their level before the drop, and the file's size. Null on a page without the large-file
 * worker.
 */
async function bigDrop(page) {
  if (!(await page.$('#big-file'))) return null;
  // The file is made first (its text is the test's, not the page's), then the memory measured.
  await page.evaluate(async () => {
    const text = await (await fetch('data/dataset-1_walk_old_001.bvh')).text();
    const at = text.indexOf('Frame Time');
    const bodyStart = text.indexOf('\n', at) + 1;
    const head = text.slice(0, text.indexOf('Frames', text.indexOf('MOTION')));
    const frames = text.slice(bodyStart).split('\n').filter((l) => l.trim());
    const lines = [];
    for (let i = 0, size = 0; size < 100 * 1048576; i++) {
      lines.push(frames[i % frames.length]);
      size += frames[i % frames.length].length + 1;
    }
    window.bigFile = new File([head, `Frames: ${lines.length}\n`, text.slice(at, bodyStart), lines.join('\n'), '\n'], 'long_walk.bvh');
  });
  await page.evaluate(async () => {
    const stage = document.getElementById('stage');
    const frame = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
    if (stage.classList.contains('focus')) document.getElementById('focus-toggle').click();
    while (stage.classList.contains('focus')) await frame();
  });
  await new Promise((r) => setTimeout(r, 1000));
  // Gaps between the frames the page drew (it draws fewer while a large file is read).
  const quietGap = await page.evaluate(async (ms) => {
    const t0 = performance.now();
    await new Promise((resolve) => setTimeout(resolve, ms));
    const s = window.mosig.drawStamps.filter((t) => t >= t0);
    return Math.max(...s.slice(1).map((t, i) => t - s[i]));
  }, QUIET_MS);
  const before = browserMemoryMb();
  let peak = before;
  const sampler = setInterval(() => { peak = Math.max(peak, browserMemoryMb()); }, 100);
  const t0 = await page.evaluate(() => {
    // When the worker is done (the progress bar goes): the end of the parse; then when the New
    // person table is filled (the synthesized row's task done, before its frame is drawn).
    const bar = document.getElementById('big-file');
    new MutationObserver((_, observer) => {
      if (window.bigDone === undefined) return;
      window.bigRow = performance.now();
      observer.disconnect();
    }).observe(document.getElementById('person-table'), { childList: true, subtree: true });
    new MutationObserver((_, observer) => {
      if (bar.hidden && window.bigShown) {
        window.bigDone = performance.now();
        observer.disconnect();
      }
      if (!bar.hidden) window.bigShown = true;
    }).observe(bar, { attributes: true });
    const dt = new DataTransfer();
    dt.items.add(window.bigFile);
    document.getElementById('drop-role').value = 'person';
    const start = performance.now();
    document.getElementById('drop-zone').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true }));
    return start;
  });
  await page.waitForFunction(() => window.mosig.page.walks.length > 0 && window.bigRow !== undefined, null, { timeout: 600000, polling: 100 });
  clearInterval(sampler);
  return page.evaluate(([t0, before, peak]) => {
    const now = performance.now();
    const s = window.mosig.drawStamps.filter((t) => t >= t0 && t <= window.bigDone);
    const gap = Math.max(...s.slice(1).map((t, i) => t - s[i]));
    const bigSize = window.bigFile.size / 1048576;
    window.bigFile = null;
    return { bigAccepted: now - t0, bigParsed: window.bigDone - t0, bigRow: window.bigRow - window.bigDone, bigGap: gap, bigMemory: peak - before, bigSize };
  }, [t0, before, peak]).then((r) => ({ ...r, quietGap }));
}
/**
 * Drops the page's own data files (105 files, 22 MB) as a folder of one's own; returns the time
 * until they are read, until they are added, and the longest gap between drawn frames meanwhile.
 */
async function folderDrop(page) {
  return page.evaluate(async () => {
    const manifest = await (await fetch('data/manifest.json')).json();
    const dt = new DataTransfer();
    for (const f of manifest.files) dt.items.add(new File([await (await fetch(`data/${f.file}`)).blob()], `own/${f.file}`));
    document.getElementById('drop-role').value = 'dataset';
    const count = () => window.mosig.page.files.filter(Boolean).length;
    const before = count();
    const t0 = performance.now();
    document.getElementById('drop-zone').dispatchEvent(new DragEvent('drop', { dataTransfer: dt, bubbles: true }));
    let read = null;
    while (count() < before + manifest.files.length) {
      await new Promise((r) => setTimeout(r, 10));
      if (read === null && count() > before) read = performance.now() - t0;
    }
    const t1 = performance.now();
    const s = window.mosig.drawStamps.filter((t) => t >= t0 && t <= t1);
    return { folderFiles: manifest.files.length, folderRead: read, folderAdded: t1 - t0, folderGap: Math.max(...s.slice(1).map((t, i) => t - s[i])) };
  });
}

const runs = [];
let where = '';
try {
  for (let run = 0; run < 3; run++) {
    const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
    const t0 = Date.now();
    await page.goto(server.url);
    await page.waitForFunction(() => document.body.dataset.state === 'ready', null, { timeout: 120000 });
    const wall = Date.now() - t0;
    const timings = await page.evaluate(() => ({ ...window.mosig.timings }));
    // Frame cost with every figure on screen: JS packing + draw submission, and the rAF interval.
    const frames = await page.evaluate(async () => {
      const { frameTimes, scene } = window.mosig;
      frameTimes.length = 0;
      const stamps = [];
      await new Promise((resolve) => {
        const tick = (now) => { stamps.push(now); if (stamps.length < 121) requestAnimationFrame(tick); else resolve(); };
        requestAnimationFrame(tick);
      });
      const intervals = stamps.slice(1).map((s, i) => s - stamps[i]).sort((a, b) => a - b);
      const cpu = [...frameTimes].sort((a, b) => a - b);
      return { figures: scene.figures.length, cpu: cpu[cpu.length >> 1], interval: intervals[intervals.length >> 1] };
    });
    // The page's default (on this machine's thread count), then on two workers.
    const table = (all, workers) => page.evaluate(async ([all, workers]) => {
      document.getElementById('loo-all').checked = all;
      await window.mosig.runLeaveOneOut(workers === null ? {} : { workers });
      return window.mosig.timings.leaveOneOutMs;
    }, [all, workers]);
    const loos = {};
    if (!quick) {
      loos.loo = await table(false, null);
      where = await page.evaluate(() => window.mosig.timings.leaveOneOutWhere);
      loos.looAgain = await table(false, null);
      loos.looAll = await table(true, null);
      loos.looWorkers = await table(false, 2);
      loos.looWorkersAll = await table(true, 2);
    }
    // The focus view: a person selected → their pairs drawn (synthesis included), then the G key's
    // switch to the grid and back, each until the next frame is drawn.
    const focus = await page.evaluate(async () => {
      if (!window.mosig.view) return null;
      const frame = () => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
      const stage = document.getElementById('stage');
      const select = document.getElementById('held-out');
      const t0 = performance.now();
      select.value = 'old';
      select.dispatchEvent(new Event('change'));
      while (!stage.classList.contains('focus')) await frame();
      const open = performance.now() - t0;
      const key = async () => {
        const t = performance.now();
        document.getElementById('focus-toggle').click();
        await frame();
        return performance.now() - t;
      };
      return { focusOpen: open, toGrid: await key(), toFocus: await key() };
    });
    const big = run === 0 ? await bigDrop(page) : null;
    const folder = run === 1 ? await folderDrop(page) : null;
    runs.push({ wall, ...timings, ...frames, ...loos, ...(focus || {}), ...(big || {}), ...(folder || {}) });
    await page.close();
  }
} finally {
  await close();
  await server.close();
}
const median = (key) => runs.map((r) => r[key]).sort((a, b) => a - b)[runs.length >> 1];
const ms = (v) => (v === undefined ? 'n/a' : `${v.toFixed(0)} ms`);
console.log(`page benchmarks, headless Chromium (SwiftShader), median of ${runs.length} loads`);
console.log(`open → first figures walking          ${ms(median('firstFiguresMs'))}   (target ≤ 1500 ms)`);
console.log(`full default-data load (fetch+parse+cycles) ${ms(median('loadMs'))}`);
console.log(`model build                           ${ms(median('modelMs'))}`);
console.log(`open → everything ready               ${ms(median('readyMs'))}`);
if (!quick) console.log(`leave-one-out table, first after load ${ms(median('loo'))}   (target ≤ 1000 ms; summary: baselines, plain, best, best + mirror, noise floors; ran ${where})`);
if (!quick) {
  console.log(`  again on the same page              ${ms(median('looAgain'))}`);
  console.log(`  with every variant (as mosig eval)  ${ms(median('looAll'))}`);
  console.log(`  on 2 web workers: summary ${ms(median('looWorkers'))}, every variant ${ms(median('looWorkersAll'))}`);
}
console.log(`frame with ${runs[0].figures} figures: JS pack+draw ${median('cpu').toFixed(2)} ms, rAF interval ${median('interval').toFixed(1)} ms`);
console.log(`focus view: person selected → drawn ${ms(median('focusOpen'))} (synthesis included); switch to the grid ${ms(median('toGrid'))}, back ${ms(median('toFocus'))}`);
const big = runs[0];
if (big.bigAccepted !== undefined) {
  console.log(`100 MB BVH dropped: parsed on the worker after ${ms(big.bigParsed)}, synthesized row ${ms(big.bigRow)} after the parse (target ≤ 200 ms; its excerpt added, the model, the synthesis, the table), accepted (seen by a 100 ms poll) after ${ms(big.bigAccepted)}`);
  console.log(`  longest gap between drawn frames while parsing, the grid on screen, ${ms(big.bigGap)} (target ≤ 100 ms; in the ${QUIET_MS / 1000} s before the drop: ${ms(big.quietGap)})`);
  console.log(`  peak memory +${big.bigMemory.toFixed(0)} MB over the page's own (browser processes' RSS), ${(big.bigMemory / big.bigSize).toFixed(2)}× the file (target ≤ 3×)`);
}
const folder = runs[1];
if (folder?.folderFiles) {
  console.log(`a folder of ${folder.folderFiles} files (22 MB) dropped as one's own data: read after ${ms(folder.folderRead)}, added after ${ms(folder.folderAdded)}; longest gap between drawn frames ${ms(folder.folderGap)}`);
}
const size = (w) => `${(w.length / 1024).toFixed(1)} KB raw, ${(zlib.gzipSync(w, { level: 9 }).length / 1024).toFixed(1)} KB gzipped`;
console.log(`wasm size: engine (the page)          ${size(wasm)} (target ≤ 150 KB)`);
console.log(`  viewer (<motion-figure>, embed.html) ${size(viewerWasm)}`);

// Page benchmarks in headless Chromium: open → first figures walking, full default-data load +
// model build, the leave-one-out table, frame time with the full grid, wasm size.
// Usage: node tests/web/bench-page.mjs. Prints figures; never asserts on time.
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
    const loo = await table(false, null);
    where = await page.evaluate(() => window.mosig.timings.leaveOneOutWhere);
    const looAgain = await table(false, null);
    const looAll = await table(true, null);
    const looWorkers = await table(false, 2);
    const looWorkersAll = await table(true, 2);
    runs.push({ wall, ...timings, ...frames, loo, looAgain, looAll, looWorkers, looWorkersAll });
    await page.close();
  }
} finally {
  await close();
  await server.close();
}
const median = (key) => runs.map((r) => r[key]).sort((a, b) => a - b)[runs.length >> 1];
const ms = (v) => `${v.toFixed(0)} ms`;
console.log(`page benchmarks, headless Chromium (SwiftShader), median of ${runs.length} loads`);
console.log(`open → first figures walking          ${ms(median('firstFiguresMs'))}   (target ≤ 1500 ms)`);
console.log(`full default-data load (fetch+parse+cycles) ${ms(median('loadMs'))}`);
console.log(`model build                           ${ms(median('modelMs'))}`);
console.log(`open → everything ready               ${ms(median('readyMs'))}`);
console.log(`leave-one-out table, first after load ${ms(median('loo'))}   (target ≤ 1000 ms; summary: baselines, plain, best, best + mirror, noise floors; ran ${where})`);
console.log(`  again on the same page              ${ms(median('looAgain'))}`);
console.log(`  with every variant (as mosig eval)  ${ms(median('looAll'))}`);
console.log(`  on 2 web workers: summary ${ms(median('looWorkers'))}, every variant ${ms(median('looWorkersAll'))}`);
console.log(`frame with ${runs[0].figures} figures: JS pack+draw ${median('cpu').toFixed(2)} ms, rAF interval ${median('interval').toFixed(1)} ms`);
const size = (w) => `${(w.length / 1024).toFixed(1)} KB raw, ${(zlib.gzipSync(w, { level: 9 }).length / 1024).toFixed(1)} KB gzipped`;
console.log(`wasm size: engine (the page)          ${size(wasm)} (target ≤ 150 KB)`);
console.log(`  viewer (<motion-figure>, embed.html) ${size(viewerWasm)}`);

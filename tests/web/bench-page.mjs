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
const server = await serve();
const { browser, close } = await launch();
const runs = [];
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
    const loo = await page.evaluate(() => { window.mosig.runLeaveOneOut(); return window.mosig.timings.leaveOneOutMs; });
    const looAll = await page.evaluate(() => {
      document.getElementById('loo-all').checked = true;
      window.mosig.runLeaveOneOut();
      return window.mosig.timings.leaveOneOutMs;
    });
    runs.push({ wall, ...timings, ...frames, loo, looAll });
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
console.log(`leave-one-out table in the page       ${ms(median('loo'))}   (target ≤ 1000 ms; summary: baselines, plain, best, noise floors)`);
console.log(`  with every variant (as mosig eval)  ${ms(median('looAll'))}`);
console.log(`frame with ${runs[0].figures} figures: JS pack+draw ${median('cpu').toFixed(2)} ms, rAF interval ${median('interval').toFixed(1)} ms`);
console.log(`wasm size                             ${(wasm.length / 1024).toFixed(1)} KB raw, ${(zlib.gzipSync(wasm, { level: 9 }).length / 1024).toFixed(1)} KB gzipped (target ≤ 150 KB)`);

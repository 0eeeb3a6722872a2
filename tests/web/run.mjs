// Page tests in real headless Chromium (playwright-core + /usr/bin/chromium) against www/.
// Usage: node tests/web/run.mjs [name-filter]. Every suite in tests/web/suites/ is run, in name
// order. Screenshots go to tests/web/screenshots/.

import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { serve } from './server.mjs';
import { launch } from './browser.mjs';
import { tests, SHOTS } from './harness.mjs';

const SUITES = path.join(path.dirname(fileURLToPath(import.meta.url)), 'suites');
for (const file of fs.readdirSync(SUITES).filter((f) => f.endsWith('.mjs')).sort()) {
  await import(pathToFileURL(path.join(SUITES, file)).href);
}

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

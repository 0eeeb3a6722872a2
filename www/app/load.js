// Loading the engine and the default data: the manifest, then every file fetched a few at a time,
// added to the workspace in manifest order and drawn in its cell as it arrives.

import { load, Workspace, canonicalSkeleton } from '../motion-signatures.js';
import { rebuildLabels, showFile } from './grid.js';
import { page } from './state.js';
import { progress, guarded } from './status.js';
import { primaryTakes } from './takes.js';
import { timings, sinceStart } from './timings.js';

/** Requests in flight while the default data loads. */
const IN_FLIGHT = 8;

/** Fetches the manifest's files, handing each to `onFile(entry, bytes, i)` in manifest order. */
async function fetchAll(manifest, onFile) {
  const urls = manifest.files.map((f) => `data/${encodeURIComponent(f.file)}`);
  const pending = urls.map(() => null);
  let next = 0;
  const start = () => {
    const i = next++;
    if (i < urls.length) pending[i] = fetch(urls[i]).then((r) => (r.ok ? r.arrayBuffer() : Promise.reject(new Error(`${urls[i]}: HTTP ${r.status}`))));
  };
  for (let k = 0; k < IN_FLIGHT; k++) start();
  for (let i = 0; i < urls.length; i++) {
    const tWait = performance.now();
    const buffer = await pending[i];
    timings.fetchWaitMs = (timings.fetchWaitMs || 0) + performance.now() - tWait;
    start();
    await onFile(manifest.files[i], new Uint8Array(buffer), i);
  }
}

/**
 * Loads the engine, then the default data into `page` (see state.js), showing progress; `view`
 * (view.js) is framed on the manifest's grid first. Resolves to the number of cycles found.
 */
export async function loadDefaultData(view) {
  await load();
  page.ws = new Workspace();
  page.skeleton = canonicalSkeleton();
  page.manifest = await (await fetch('data/manifest.json')).json();
  page.people = page.manifest.people;
  page.actions = page.manifest.actions;
  view.frameAll();
  rebuildLabels();
  view.playback.setDuration(2, 1 / 30);

  const primary = primaryTakes(page.manifest.files);
  let cycles = 0;
  const total = page.manifest.files.length;
  page.loading = true;
  await fetchAll(page.manifest, async (entry, bytes, i) => {
    const tAdd = performance.now();
    const info = guarded(entry.file, () => page.ws.addFile(entry.file, bytes));
    timings.engineMs = (timings.engineMs || 0) + performance.now() - tAdd;
    if (info) {
      info.labels = { person: entry.person, action: entry.action, take: entry.take };
      page.ws.setLabels(info.index, info.labels);
      info.grid = 'default';
      info.primary = primary.has(entry);
      info.walk = null;
      page.files[info.index] = info;
      cycles += info.cycles;
      if (info.cycles === 0) console.warn(`${entry.file}: ${info.cycleError}`);
      showFile(info);
    }
    progress('files', `${i + 1}/${total}`, (0.9 * (i + 1)) / total);
    progress('cycles', String(cycles));
    // Awaiting the next file lets the browser paint progress and the figures so far; when it
    // has already arrived, yield now and then anyway.
    if (i % 12 === 11) await new Promise((r) => setTimeout(r, 0));
  });
  page.loading = false;
  timings.loadMs = sinceStart('mosig-loaded');
  return cycles;
}

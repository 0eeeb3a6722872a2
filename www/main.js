// The page: the default data → cycles → model, a grid of walking figures, and the panels.
//
// All computing happens in the wasm engine (motion-signatures.js); the modules of app/ and panels/
// only move typed arrays to the renderer and text into the DOM (always as textContent). The page's
// state is one object, app/state.js.

import { $, nextTask } from './app/dom.js';
import { wireDrops } from './app/drops.js';
import { showGrid } from './app/grid.js';
import { exposeInternals } from './app/inspect.js';
import { loadDefaultData } from './app/load.js';
import { prepareTable } from './app/loo.js';
import { rebuild, refreshChoices, selectTab, wirePanels } from './app/panels.js';
import { page } from './app/state.js';
import { errors, progress, status } from './app/status.js';
import { followHash } from './app/hash.js';
import { wireStory } from './app/story.js';
import { wireShortcuts } from './app/keys.js';
import { prepareLarge, wireLarge } from './app/bigfiles.js';
import { setPrepare } from './drop.js';
import { checkOptions } from './panels/method.js';
import { markStart, sinceStart, timings } from './app/timings.js';
import { startView } from './app/view.js';

async function main() {
  markStart();
  const view = startView();
  const cycles = await loadDefaultData(view);

  progress('model', 'building…');
  await nextTask();
  checkOptions();
  const t0 = performance.now();
  rebuild();
  timings.modelMs = performance.now() - t0;
  progress('model', page.model ? `${page.model.people.length} × ${page.model.actions.length}, ${timings.modelMs.toFixed(0)} ms` : 'failed', 1);
  timings.readyMs = sinceStart('mosig-ready');
  $('loading').classList.add('done');

  refreshChoices();
  const ctx = wirePanels(view.frameAll);
  wireDrops(ctx);
  followHash(ctx, view.playback);
  wireStory(ctx);
  wireShortcuts();
  setPrepare(prepareLarge);
  wireLarge();
  showGrid();
  if (page.view !== 'grid') selectTab(page.view);
  const clips = `${page.files.filter(Boolean).length} clips, ${cycles} cycles`;
  status(page.model ? `${clips}; model built in ${timings.modelMs.toFixed(0)} ms. Data: Bandai Namco Research Motion Dataset (CC BY-NC 4.0).`
    : `${clips}; no model (see the errors beside the drop zone)`);
  exposeInternals(view);
  document.body.dataset.state = 'ready';
  // The table's workers start, and get the grid, while the page is idle (rAF keeps the page from
  // idling for long, hence the timeout).
  if (window.requestIdleCallback) requestIdleCallback(prepareTable, { timeout: 1000 });
  else setTimeout(prepareTable, 500);
}

main().catch((e) => {
  document.body.dataset.state = 'failed';
  errors.add(e, 'page');
  console.error(e);
});

// `window.mosig`: the page's internals that the page tests (tests/web/run.mjs) and benchmarks
// (tests/web/bench-page.mjs) read, in one place. Not an API for pages that embed figures (that is
// motion-signatures.js).

import { runLeaveOneOut } from '../panels/evaluation.js';
import { backgroundJobs } from './background.js';
import { scene } from './grid.js';
import { page } from './state.js';
import { timings } from './timings.js';
import { drawStamps, frameTimes } from './view.js';

/**
 * Sets `window.mosig` to `{ page, scene, frameTimes, drawStamps, timings, runLeaveOneOut, view,
 * backgroundJobs }`: the page state (app/state.js), the Scene of every figure drawn, the latest
 * frames' JS times and when they were drawn (ms), the page's speed figures (app/timings.js), the
 * leave-one-out table's runner (`{ workers }`: how many web workers, 0 for the page's thread),
 * the 3-D view (view.js: camera, playback, renderer) and the numbers of background jobs running
 * and paused (background.js).
 */
export function exposeInternals(view) {
  window.mosig = { page, scene, frameTimes, drawStamps, timings, runLeaveOneOut, view, backgroundJobs };
}

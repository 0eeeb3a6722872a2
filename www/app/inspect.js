// `window.mosig`: the page's internals that the page tests (tests/web/run.mjs) and benchmarks
// (tests/web/bench-page.mjs) read, in one place. Not an API for pages that embed figures (that is
// motion-signatures.js).

import { runLeaveOneOut } from '../panels/evaluation.js';
import { scene } from './grid.js';
import { page } from './state.js';
import { timings } from './timings.js';
import { frameTimes } from './view.js';

/**
 * Sets `window.mosig` to `{ page, scene, frameTimes, timings, runLeaveOneOut, view }`: the page state
 * (app/state.js), the Scene of every figure drawn, the latest frames' JS times (ms), the page's
 * speed figures (app/timings.js) and the leave-one-out table's runner (`{ workers }`: how many
 * web workers, 0 for the page's thread) and the 3-D view (view.js: camera, playback, renderer).
 */
export function exposeInternals(view) {
  window.mosig = { page, scene, frameTimes, timings, runLeaveOneOut, view };
}

// The page's own speed figures (ms), read by tests/web/bench-page.mjs through window.mosig.timings.
// Measured where the work happens; never asserted on.

/**
 * - `firstFiguresMs`: open → the first figure drawn;
 * - `fetchWaitMs`, `engineMs`: of the default data's load, waiting for files and adding them;
 * - `loadMs`: open → every default file added; `modelMs`: the first model build;
 * - `readyMs`: open → the page ready; `lastBuildMs`: the latest model build;
 * - `newPersonMs`: the latest New person synthesis (model build included);
 * - `leaveOneOutMs`, `leaveOneOutWhere`, `leaveOneOutParts`: the latest leave-one-out table, where
 *   it ran, and per worker part `{ read, part }`.
 */
export const timings = {};

const START = 'mosig-start';

/** Marks the page's start, the origin of `sinceStart`. */
export function markStart() {
  performance.mark(START);
}

/** Returns the ms from the page's start to now, also marked as `name` in the performance timeline. */
export function sinceStart(name) {
  performance.mark(name);
  return performance.measure(name, START, name).duration;
}

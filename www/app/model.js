// The signature model of the current grid: which files form it, building it (the last build is
// reused while nothing changed), and the engine motions the panels keep.

import { page } from './state.js';
import { timings } from './timings.js';

/** The model options the engine takes, from the page's choices. */
function modelOptions() {
  return {
    method: page.method,
    personRank: page.ranks.person,
    actionRank: page.ranks.action,
    ridge: page.ridge,
  };
}

/**
 * Indices of the files forming the current grid's model (every take with `takes`), leaving out a
 * `person`'s row or an `action`'s column when given.
 */
export function modelFiles({ person = null, action = null, takes = false } = {}) {
  return page.files
    .filter((f) => f && f.grid === page.grid && f.labels && f.cycles > 0 && (takes || f.primary))
    .filter((f) => (person === null || f.labels.person !== person) && (action === null || f.labels.action !== action))
    .map((f) => f.index);
}

/** The last model built: its options and files, and its info. */
let built = null;

/** Builds the model of the current grid (see `modelFiles`); reuses the last one when nothing changed. */
export function buildModel(exclude = {}) {
  const files = modelFiles(exclude);
  const key = JSON.stringify([modelOptions(), files]);
  if (built && built.key === key) return built.info;
  const t0 = performance.now();
  const info = page.ws.build(modelOptions(), Uint32Array.from(files));
  timings.lastBuildMs = performance.now() - t0;
  built = { key, info };
  return info;
}

/** Returns the primary recording of `person` doing `action` in the current grid, if any. */
export function fileOf(person, action) {
  return page.files.find((f) => f && f.primary && f.grid === page.grid && f.labels && f.labels.person === person && f.labels.action === action && f.cycles > 0);
}

/** Returns the recordings of a selection (see state.js): a dataset person's primary takes, or a dropped walk's files. */
export function recordingsOf(selected) {
  if (selected.kind === 'dropped') return page.walks[selected.walk].files.map((i) => page.files[i]);
  return page.files.filter((f) => f && f.grid === page.grid && f.primary && f.labels && f.cycles > 0 && f.labels.person === selected.name);
}

/** Engine motion ids each view holds ('person', 'action', 'blend'), freed when it shows others. */
const owned = new Map();

/** Frees the engine's copies of the motions view `slot` showed before, and keeps `ids` instead. */
export function replaceMotions(slot, ids) {
  const old = owned.get(slot);
  if (old) page.ws.forget(Uint32Array.from(old));
  owned.set(slot, ids);
}

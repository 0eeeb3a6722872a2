// The page's state: one object, every field below. The wasm workspace holds the numbers; this holds
// what the page shows and the user chose. The shareable choices go to the URL hash (../state.js keeps
// its format, so links to a dataset person keep working); dropped files are not kept across reloads,
// so neither is a dropped walk's selection.

import { readState, writeState, list } from '../state.js';

/**
 * The person whose other actions the New person panel synthesizes:
 * `{ kind: 'dataset', name }` a person of the grid (held out of the model), or
 * `{ kind: 'dropped', walk }` a dropped walk (`walk` indexes `page.walks`).
 * @typedef {{ kind: 'dataset', name: string } | { kind: 'dropped', walk: number }} Selection
 */

/**
 * A workspace file: the engine's file info (`index`, `name`, `cycles`, `cycleError`...) and
 * - `labels`: `{ person, action, take }` (any may be missing), as the engine holds them;
 * - `grid`: `'default'` (the default data), `'own'` (a data set of the user's own) or `'extra'`
 *   (dropped for a panel; never in a model);
 * - `primary`: drawn in its cell and part of its grid's model: the lowest take of its person ×
 *   action (a dropped walk's: of its action); every file of a data set of the user's own;
 * - `walk`: the dropped walk it belongs to (index in `page.walks`), else null.
 * - `recordedAs`: a dropped walk's file: the `person` its name gave before the walk's name replaced it.
 * @typedef {object} PageFile
 */

/**
 * A walk dropped as a new person: `{ id, name, files }` (`files`: workspace indices, all with
 * cycles; `id`: its index in `page.walks`).
 * @typedef {object} Walk
 */

/**
 * An extra row of the grid, in front of the people: `{ label, color, motions }`, each motion
 * `{ action, id }` (an engine motion) or `{ action, file }` (a file's cycle), optionally `color`;
 * the grid keeps the loop it drew as `loop`.
 * @typedef {object} ExtraRow
 */

export const page = {
  /** The wasm Workspace (after the engine loaded), its canonical skeleton and the data manifest. */
  ws: null,
  skeleton: null,
  manifest: null,
  /** @type {PageFile[]} per workspace index. */
  files: [],
  /** @type {Walk[]} dropped walks, in drop order. */
  walks: [],
  /** Which files the grid and the model are of: `'default'` or `'own'`. */
  grid: 'default',
  /** The current model's info (people, actions, description, spectra, coordinates); the grid's rows and columns. */
  model: null,
  people: [],
  actions: [],
  /** @type {ExtraRow[]} synthesized or blended rows shown in front of the people. */
  extraRows: [],
  /** Header of a new action's column right of the grid, or null. */
  extraColumn: null,
  /** @type {Selection | null} the New person panel's person. */
  selected: null,
  /**
   * The last drop of new people, shown under the status line (app/dropwalks.js): `{ files, split }`
   * (its files' workspace indices in drop order; whether they were split one person per file), or null.
   */
  drop: null,
  /** Observed actions of the new person. */
  observed: [],
  /** Model options: the engine's method name, ranks (null: the method's) and relative ridge. */
  method: 'best',
  ranks: { person: null, action: null },
  ridge: null,
  /** The mirror prior: an observed walk-left gives the walk-right (never with the plain method). */
  mirror: true,
  /** The style blend `{ a, b, t }` (t null: the slider's), or null. */
  blend: null,
  /** The open tab (a panel's name) or `'grid'`. */
  view: 'grid',
  /** The focus view (focus.js): shown instead of the grid, its pairs overlaid, seen from the side. */
  focus: { on: false, overlaid: false, side: false },
  /** Playback speed. */
  speed: 1,
  /**
   * While the default data streams in / workers compute the table / a large dropped file is read
   * on a worker: the figures draw slower (view.js), so that the work keeps the CPU.
   */
  loading: false,
  computing: false,
  reading: false,
};

/** Returns a rank from text: its number, or null (the method's) for none or 0. */
export const rankOf = (text) => Number(text) || null;

/** Sets the page's choices from a URL hash (defaults for what it leaves out). */
export function readUrl(hash = location.hash) {
  const s = readState(hash);
  page.selected = s.person ? { kind: 'dataset', name: s.person } : null;
  page.observed = list(s.observed);
  page.method = s.method;
  const [person = '', action = ''] = s.ranks.split(',');
  page.ranks = { person: rankOf(person), action: rankOf(action) };
  page.ridge = s.ridge === '' ? null : Number(s.ridge);
  page.mirror = s.mirror === 'on';
  const [a, b, t] = list(s.blend);
  page.blend = a || b ? { a, b, t: t === undefined ? null : Number(t) } : null;
  page.view = s.view;
  page.speed = Number(s.speed) || 1;
}

/** Writes the page's shareable choices into the URL hash. */
export function saveUrl() {
  const { selected, ranks, ridge, blend } = page;
  writeState({
    person: selected?.kind === 'dataset' ? selected.name : '',
    observed: page.observed.join(','),
    method: page.method,
    ranks: ranks.person || ranks.action ? `${ranks.person ?? ''},${ranks.action ?? ''}` : '',
    ridge: ridge === null ? '' : String(ridge),
    mirror: page.mirror ? 'on' : 'off',
    blend: blend ? [blend.a, blend.b, blend.t ?? ''].join(',') : '',
    view: page.view,
    speed: String(page.speed),
  });
}

/** Returns the display name of a selection (a person's or a dropped walk's). */
export function selectionName(selected) {
  return selected.kind === 'dataset' ? selected.name : page.walks[selected.walk].name;
}

readUrl();

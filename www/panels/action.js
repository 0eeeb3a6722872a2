// New action panel (basis C): an action observed from known people → that action for everyone,
// either a held-out action of the model (compared with its recordings) or a dropped clip (a new
// column right of the grid).

import { $, fillSelect } from '../app/dom.js';
import { COLORS, rebuildLabels, setCell, showFile } from '../app/grid.js';
import { buildModel, fileOf, replaceMotions } from '../app/model.js';
import { addDownload, fileSafe, fillResults } from '../app/results.js';
import { page } from '../app/state.js';
import { guarded, status } from '../app/status.js';

/** The grid column this panel drew in (its figures replace the recordings there), or null. */
let drawn = null;

/** Gives the column back to the recordings (a new column right of the grid goes). */
function clearColumn() {
  if (drawn === null) return;
  const action = page.actions[drawn];
  page.people.forEach((p, r) => {
    const f = action ? fileOf(p, action) : null;
    if (f) showFile(f);
    else setCell(r, drawn, null);
  });
  drawn = null;
  page.extraColumn = null;
  rebuildLabels();
}

/** Shown: synthesizes the chosen held-out action. */
export const show = () => run();

/** Hidden: the grid shows the recordings again and the panel's status goes. */
export function hide() {
  clearColumn();
  status('');
}

/** Wires the held-out action and observed person selects. */
export function init() {
  $('held-out-action').addEventListener('change', () => guarded('new action', run));
  $('action-person').addEventListener('change', () => guarded('new action', run));
}

/** Refills the selects: the last action held out, observed from the first person. */
export function refresh() {
  fillSelect($('held-out-action'), page.actions, page.actions[page.actions.length - 1]);
  fillSelect($('action-person'), page.people, page.people[0]);
}

/** Holds out the chosen action and synthesizes it for everyone from the chosen person's recording. */
export function run() {
  const action = $('held-out-action').value;
  const person = $('action-person').value;
  const observed = action && person ? fileOf(person, action) : null;
  if (!observed) return;
  showNewAction({ label: action, column: page.actions.indexOf(action), files: [observed], exclude: { action }, compareAction: action });
}

/**
 * New action through basis C: observed files of known people → the action for everyone, drawn in
 * `column` (a held-out action's own, or a new one right of the grid), compared with the real
 * recordings of `compareAction` when there are any. `exclude` is left out of the model.
 */
export function showNewAction({ label, column, files, exclude = {}, compareAction = null }) {
  buildModel(exclude);
  clearColumn();
  drawn = column;
  const result = page.ws.newAction(Uint32Array.from(files.map((f) => f.index)));
  replaceMotions('action', result.motions.map((m) => m.id));
  const observedPeople = files.map((f) => f.labels.person);
  const rows = [];
  result.motions.forEach((m) => {
    const real = compareAction ? fileOf(m.person, compareAction) : null;
    const metrics = real ? page.ws.compare(m.id, real.index) : null;
    const observed = observedPeople.includes(m.person);
    rows.push([m.person, observed ? 'observed' : 'synthesized', metrics ? metrics.mpjpe : NaN, metrics ? metrics.duration : NaN, '']);
    const r = page.people.indexOf(m.person);
    if (r >= 0) setCell(r, column, page.ws.motion(m.id), observed ? COLORS.observed : COLORS.synth);
  });
  const table = $('action-table');
  fillResults(table, ['person', '', 'MPJPE cm', 'duration err s', 'download'], rows);
  result.motions.forEach((m, i) => addDownload(table.tBodies[0].rows[i].cells[4], m.id, `new-action_${fileSafe(label)}_${m.person}.bvh`));
  page.extraColumn = column >= page.actions.length ? label : null;
  rebuildLabels();
  status(`${label}: synthesized for ${result.motions.length} people from ${observedPeople.join(', ')} (basis C)`);
}

// Style blend panel: the signature (1 − t)·a + t·b of two known people → their blended person's
// actions as the front row of the grid (t outside [0, 1] extrapolates).

import { $, fillSelect } from '../app/dom.js';
import { COLORS, showExtraRows } from '../app/grid.js';
import { buildModel, replaceMotions } from '../app/model.js';
import { page, saveUrl } from '../app/state.js';
import { guarded } from '../app/status.js';

/** Wires the two people and the slider. */
export function init() {
  for (const id of ['blend-a', 'blend-b', 'blend-t']) $(id).addEventListener('input', () => guarded('blend', run));
}

/** Refills the people (the blend's, else the first two) and sets the slider to the blend's t. */
export function refresh() {
  const { blend } = page;
  fillSelect($('blend-a'), page.people, blend?.a || page.people[0]);
  fillSelect($('blend-b'), page.people, blend?.b || page.people[1]);
  if (blend && blend.t !== null) $('blend-t').value = blend.t;
}

/** Shown: the blend of the chosen people. */
export const show = () => run();

/** Synthesizes the chosen blend and shows it. */
export function run() {
  const a = $('blend-a').value;
  const b = $('blend-b').value;
  const t = Number($('blend-t').value);
  $('blend-t-value').textContent = t.toFixed(2);
  if (!a || !b) return;
  buildModel();
  const result = page.ws.blend(a, b, t);
  page.extraRows = [{ label: `${a} → ${b} @ ${t.toFixed(2)}`, color: COLORS.blend, motions: result.motions.map((m) => ({ action: m.action, id: m.id })) }];
  showExtraRows();
  // The figures hold their own positions; the engine's copies are not needed for a blend.
  replaceMotions('blend', result.motions.map((m) => m.id));
  page.blend = { a, b, t };
  saveUrl();
}

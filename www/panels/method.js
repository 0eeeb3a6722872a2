// Method panel: the model's method, ranks and ridge, and the mirror prior; each change rebuilds
// the model (`ctx.rebuild`). Choices the engine cannot take (an unknown method from the address, a
// rank beyond the grid) are said so and replaced, never passed on to be clamped silently.

import { $, fillSelect } from '../app/dom.js';
import { page, rankOf, saveUrl } from '../app/state.js';
import { errors } from '../app/status.js';
import { DEFAULTS } from '../state.js';

/** Largest rank of each mode: the grid's people and actions. */
const rankLimits = () => ({ person: page.people.length, action: page.actions.length });

/**
 * Makes the page's model options ones the engine takes: an unknown method becomes the default,
 * a rank beyond its mode's size that size, and a rank that is no whole number ≥ 1 the method's.
 * Each replacement is listed beside the drop zone. Returns whether anything was replaced.
 */
export function checkOptions() {
  let changed = false;
  const names = page.ws.methods().map((m) => m.name);
  if (!names.includes(page.method)) {
    errors.add({ file: 'method', problem: `no method "${page.method}" (there are ${names.join(', ')}); using ${DEFAULTS.method}` });
    page.method = DEFAULTS.method;
    changed = true;
  }
  const limits = rankLimits();
  for (const mode of ['person', 'action']) {
    const r = page.ranks[mode];
    if (r === null) continue;
    if (!Number.isInteger(r) || r < 1) {
      errors.add({ file: `${mode} rank`, problem: `${r} is not a whole number ≥ 1; using the method's` });
      page.ranks = { ...page.ranks, [mode]: null };
      changed = true;
    } else if (r > limits[mode]) {
      errors.add({ file: `${mode} rank`, problem: `${r} is more than the ${limits[mode]} ${mode === 'person' ? 'people' : 'actions'} of the grid; using ${limits[mode]}` });
      page.ranks = { ...page.ranks, [mode]: limits[mode] };
      changed = true;
    }
  }
  if (changed) saveUrl();
  return changed;
}

/** Fills and wires the options; `ctx.rebuild()` rebuilds the model and what it shows. */
export function init(ctx) {
  fillSelect($('method'), page.ws.methods().map((m) => m.name), page.method);
  $('method').addEventListener('change', () => {
    page.method = $('method').value;
    ctx.rebuild();
    refresh();
  });
  const onOptions = () => {
    page.ranks = { person: rankOf($('rank-person').value), action: rankOf($('rank-action').value) };
    page.ridge = $('ridge').value === '' ? null : Number($('ridge').value);
    checkOptions();
    refresh();
    ctx.rebuild();
  };
  for (const id of ['rank-person', 'rank-action', 'ridge']) $(id).addEventListener('change', onOptions);
  $('mirror').addEventListener('change', () => {
    page.mirror = $('mirror').checked;
    ctx.rebuild();
  });
  refresh();
}

/** Shows the page's options in the controls (after the address or the grid changed). */
export function refresh() {
  $('method').value = page.method;
  $('rank-person').value = page.ranks.person ?? '';
  $('rank-action').value = page.ranks.action ?? '';
  const limits = rankLimits();
  $('rank-person').max = String(limits.person);
  $('rank-action').max = String(limits.action);
  $('ridge').value = page.ridge ?? '';
  $('mirror').checked = page.mirror;
  $('mirror').disabled = page.method === 'plain';
}

/** Describes the method of the model just built. */
export function showModel(model) {
  $('method-description').textContent = model.description;
}

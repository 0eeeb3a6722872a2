// Method panel: the model's method, ranks and ridge, and the mirror prior; each change rebuilds
// the model (`ctx.rebuild`).

import { $, fillSelect } from '../app/dom.js';
import { page, rankOf } from '../app/state.js';

/** Fills and wires the options; `ctx.rebuild()` rebuilds the model and what it shows. */
export function init(ctx) {
  const method = $('method');
  fillSelect(method, page.ws.methods().map((m) => m.name), page.method);
  const mirror = $('mirror');
  const showMirror = () => {
    mirror.checked = page.mirror;
    mirror.disabled = page.method === 'plain';
  };
  method.addEventListener('change', () => {
    page.method = method.value;
    ctx.rebuild();
    showMirror();
  });
  $('rank-person').value = page.ranks.person ?? '';
  $('rank-action').value = page.ranks.action ?? '';
  $('ridge').value = page.ridge ?? '';
  const onOptions = () => {
    page.ranks = { person: rankOf($('rank-person').value), action: rankOf($('rank-action').value) };
    page.ridge = $('ridge').value === '' ? null : Number($('ridge').value);
    ctx.rebuild();
  };
  for (const id of ['rank-person', 'rank-action', 'ridge']) $(id).addEventListener('change', onOptions);
  showMirror();
  mirror.addEventListener('change', () => {
    page.mirror = mirror.checked;
    ctx.rebuild();
  });
}

/** Describes the method of the model just built. */
export function showModel(model) {
  $('method-description').textContent = model.description;
}

// The tabs and their panels (panels/*.js). Each panel module has some of:
//   init(ctx)   wires its controls once the page is ready (ctx: below);
//   refresh()   refills its choices after the grid's people or actions changed;
//   show()      runs when its tab opens;
//   run()       computes and shows its result from its controls;
//   hide()      runs when another tab opens (takes back what it drew).
// The panels never import one another; what they do to the whole page goes through `ctx`.

import * as person from '../panels/person.js';
import * as recognize from '../panels/recognize.js';
import * as action from '../panels/action.js';
import * as blend from '../panels/blend.js';
import * as method from '../panels/method.js';
import * as evaluation from '../panels/evaluation.js';
import * as data from '../panels/data.js';
import { buildModel } from './model.js';
import { page, saveUrl } from './state.js';
import { guarded } from './status.js';

/** The panels by tab name (the `data-tab` of their buttons, `panel-<name>` their section). */
export const panels = { person, recognize, action, blend, method, plots: evaluation, data };

/** Opens tab `name` (its panel shown, the others hidden) and remembers it in the URL. */
export function selectTab(name) {
  const previous = page.view;
  if (previous !== name && panels[previous]?.hide) guarded(previous, panels[previous].hide);
  for (const b of document.querySelectorAll('#tabs button')) b.setAttribute('aria-selected', String(b.dataset.tab === name));
  for (const p of document.querySelectorAll('.panel')) p.hidden = p.id !== `panel-${name}`;
  page.view = name;
  saveUrl();
  const shown = panels[name]?.show;
  if (shown) guarded(name, shown);
}

/** Refills every panel's choices from the current grid. */
export function refreshChoices() {
  for (const p of Object.values(panels)) p.refresh?.();
}

/**
 * Rebuilds the model of the current grid with the page's options and reruns what shows it: the
 * plots when open, the new person when one is selected, else the blend when open.
 */
export function rebuild() {
  page.model = guarded('model', () => buildModel());
  if (!page.model) return;
  page.people = page.model.people;
  page.actions = page.model.actions;
  method.showModel(page.model);
  saveUrl();
  if (page.view === 'plots') evaluation.show();
  if (page.selected) guarded('new person', person.run);
  else if (page.view === 'blend') guarded('blend', blend.run);
}

/**
 * Wires the tabs and every panel; `frameAll` frames the grid (view.js). Returns the `ctx` the
 * panels got: `{ panels, selectTab, refreshChoices, rebuild, frameAll }`.
 */
export function wirePanels(frameAll) {
  const ctx = { panels, selectTab, refreshChoices, rebuild, frameAll };
  for (const b of document.querySelectorAll('#tabs button')) b.addEventListener('click', () => selectTab(b.dataset.tab));
  for (const p of Object.values(panels)) p.init?.(ctx);
  return ctx;
}

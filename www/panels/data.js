// Your data panel: files dropped as a data set of the user's own, labelled through a pattern on
// their names or by hand, and a model of their own; back to the default data.

import { $ } from '../app/dom.js';
import { showGrid } from '../app/grid.js';
import { buildModel } from '../app/model.js';
import { fillTable } from '../plots.js';
import { page } from '../app/state.js';
import { errors, guarded, status } from '../app/status.js';

const ownFiles = () => page.files.filter((f) => f && f.grid === 'own');

/**
 * Wires the pattern and the two grid buttons; `ctx.rebuild()` rebuilds the model,
 * `ctx.refreshChoices()` refills every panel's choices and `ctx.frameAll()` frames the grid.
 */
export function init(ctx) {
  $('apply-pattern').addEventListener('click', () => guarded('pattern', () => {
    const own = ownFiles();
    const misses = page.ws.applyPattern($('pattern').value, Uint32Array.from(own.map((f) => f.index)));
    own.forEach((f, k) => {
      f.labels = page.ws.fileInfo(f.index).labels;
      if (misses[k]) errors.add({ file: f.name, problem: misses[k] });
    });
    refresh();
  }));
  $('build-own').addEventListener('click', () => guarded('your data', () => {
    const previous = page.grid;
    page.grid = 'own';
    const model = guarded('your data', () => buildModel());
    if (!model) {
      page.grid = previous;
      return;
    }
    page.model = model;
    page.people = model.people;
    page.actions = model.actions;
    page.extraRows = [];
    page.selected = null;
    ctx.refreshChoices();
    showGrid();
    ctx.frameAll();
    status(`Model of your data: ${model.people.length} people × ${model.actions.length} actions`);
  }));
  $('back-default').addEventListener('click', () => {
    page.grid = 'default';
    ctx.rebuild();
    ctx.refreshChoices();
    showGrid();
    ctx.frameAll();
  });
}

/** Lists the user's own files with their labels as editable fields. */
export function refresh() {
  const own = ownFiles();
  const fields = ['person', 'action', 'take'];
  const table = $('data-table');
  fillTable(table, ['file', ...fields, 'cycles'], own.map((f) => [f.name, '', '', '', f.cycles]));
  own.forEach((f, i) => fields.forEach((field, k) => {
    const input = document.createElement('input');
    input.value = f.labels?.[field] ?? '';
    input.setAttribute('aria-label', `${field} of ${f.name}`);
    input.addEventListener('change', () => guarded(f.name, () => {
      f.labels = { ...(f.labels || {}), [field]: input.value };
      page.ws.setLabels(f.index, f.labels);
    }));
    table.tBodies[0].rows[i].cells[k + 1].replaceChildren(input);
  }));
}

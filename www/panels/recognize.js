// Recognition panel: a recorded or dropped clip → the nearest known person and the best-fitting
// action, with the distances to every person and the residuals of every action.

import { $ } from '../app/dom.js';
import { buildModel } from '../app/model.js';
import { fillResults } from '../app/results.js';
import { page } from '../app/state.js';
import { guarded } from '../app/status.js';

/** Wires the clip select. */
export function init() {
  $('recognize-file').addEventListener('change', () => guarded('recognition', run));
}

/** Refills the clips (every file with cycles), file index `selected` chosen. */
export function refresh(selected = null) {
  const select = $('recognize-file');
  select.replaceChildren();
  for (const f of page.files) if (f && f.cycles > 0) select.append(new Option(f.name, String(f.index), false, f.index === selected));
}

/** Shown: recognizes the chosen clip (the first one until another is picked). */
export const show = () => run();

/** Recognizes the chosen clip and shows the verdict and the table. */
export function run() {
  const index = Number($('recognize-file').value);
  if (!Number.isInteger(index) || !page.files[index]) return;
  buildModel();
  const r = page.ws.recognize(index);
  const f = page.files[index];
  const labelled = [f.labels?.person, f.labels?.action].filter(Boolean).join(' ');
  $('recognize-verdict').textContent = `${f.name}: nearest person ${r.person}, action ${r.action}`
    + (labelled ? ` (labelled ${labelled})` : '');
  // Two rankings, each in its own order: people by signature distance, actions by fit residual.
  const ranked = (names, values) => names.map((n, i) => [n, values[i]]).sort((a, b) => a[1] - b[1]);
  fillResults($('recognize-table'), ['nearest person', 'signature distance'], ranked(r.people, r.distances));
  fillResults($('recognize-actions'), ['best-fitting action', 'fit residual'], ranked(r.actions, r.residuals));
}

// Plots & evaluation panel: the model's mode spectra and its people and action spaces, and the
// leave-one-out table computed on demand (app/loo.js).

import { spectrumPlot, scatterPlot, fillTable } from '../plots.js';
import { $, nextTask } from '../app/dom.js';
import { computeTable, defaultWorkers } from '../app/loo.js';
import { page } from '../app/state.js';
import { errors } from '../app/status.js';
import { timings } from '../app/timings.js';

/** Wires the table's button. */
export function init() {
  $('run-loo').addEventListener('click', () => runLeaveOneOut());
}

/** Shown (or the model rebuilt while shown): plots the model. */
export function show() {
  const m = page.model;
  if (!m) return;
  spectrumPlot($('plot-spectra'), m.spectra);
  // A person's row of the people factor P is their signature; an action's row of A its coordinates.
  scatterPlot($('plot-people'), m.people.map((p, i) => ({ x: m.personCoords[i][0], y: m.personCoords[i][1] ?? 0, label: p })),
    'People space: each person\'s signature', { xTitle: 'signature coordinate 1 (P, column 1)', yTitle: 'coordinate 2 (P, column 2)' });
  scatterPlot($('plot-actions'), m.actions.map((a, i) => ({ x: m.actionCoords[i][0], y: m.actionCoords[i][1] ?? 0, label: a })),
    'Action space: each action\'s coordinates', { xTitle: 'action coordinate 1 (A, column 1)', yTitle: 'coordinate 2 (A, column 2)' });
}

/** The table's columns with their units (the engine's root velocity error is in cm/s). */
const withUnit = (column) => (column === 'root vel. err' ? 'root vel. err cm/s' : column);

/** Counts runs, so that only the latest shows its table. */
let runs = 0;

/**
 * Computes the leave-one-out table (every variant when "every variant" is ticked) on `workers`
 * web workers (0: on the page; by default see `defaultWorkers`) and shows it.
 */
export async function runLeaveOneOut({ workers = defaultWorkers() } = {}) {
  const run = ++runs;
  const all = $('loo-all').checked;
  const button = $('run-loo');
  button.disabled = true;
  $('loo-time').textContent = 'computing…';
  // Let the button and the text show before a table on the page holds the thread.
  await nextTask();
  const t0 = performance.now();
  try {
    const { table, where } = await computeTable(all, workers);
    if (run !== runs) return;
    const ms = performance.now() - t0;
    timings.leaveOneOutMs = ms;
    timings.leaveOneOutWhere = where;
    fillTable($('loo-table'), table.columns.map(withUnit), table.rows);
    $('loo-time').textContent = `${table.cases} cases in ${ms.toFixed(0)} ms ${where}`;
  } catch (e) {
    if (run === runs) {
      $('loo-time').textContent = '';
      errors.add(e, 'leave-one-out');
    }
  } finally {
    if (run === runs) {
      button.disabled = false;
      page.computing = false;
    }
  }
}

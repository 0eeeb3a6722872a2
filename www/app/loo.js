// The leave-one-out table of the current grid: on a pool of web workers (loo-pool.js), each
// computing a part merged by `mergeLeaveOneOut`, or on the page when there are no workers.

import { mergeLeaveOneOut, wasmModule } from '../motion-signatures.js';
import { TablePool, WorkerFailure } from '../loo-pool.js';
import { modelFiles } from './model.js';
import { page } from './state.js';
import { timings } from './timings.js';

let pool = null;

/**
 * Returns how many workers share the leave-one-out table: `?workers=N` in the page's address, else
 * one less than the hardware threads (at most 4), and none (the page computes) below 4 threads,
 * where the page's own thread and the drawing leave too little for workers to gain.
 */
export function defaultWorkers() {
  const asked = new URLSearchParams(location.search).get('workers');
  if (asked !== null && /^\d+$/.test(asked)) return Math.min(16, Number(asked));
  const threads = navigator.hardwareConcurrency || 1;
  return threads >= 4 ? Math.min(4, threads - 1) : 0;
}

/** Returns `size` leave-one-out workers (started at the first call), or null for none. */
function tablePool(size) {
  if (pool && pool.size === size) return pool;
  pool?.close();
  pool = null;
  if (size > 0 && typeof Worker === 'function' && wasmModule()) {
    try {
      pool = new TablePool(size, wasmModule());
    } catch (e) {
      console.warn(`no leave-one-out workers (${e.message}); the table runs on the page`);
    }
  }
  return pool;
}

/** Returns the files of the leave-one-out table (every take), the key of their grid, and its snapshot. */
function tableGrid() {
  const files = modelFiles({ takes: true });
  const grid = JSON.stringify(files.map((i) => [i, page.files[i].labels]));
  return { files, grid, snapshot: () => page.ws.leaveOneOutSnapshot(Uint32Array.from(files)) };
}

/** Builds the table's grid ahead (and hands it to the workers), so that a table need not wait. */
export function prepareTable() {
  const { files, grid, snapshot } = tableGrid();
  try {
    const workers = tablePool(defaultWorkers());
    if (workers) workers.prepare(grid, snapshot);
    else page.ws.prepareLeaveOneOut(Uint32Array.from(files));
  } catch (e) {
    // Not a full grid (yet): the table says why when asked for.
    console.info(`leave-one-out grid not prepared: ${e.message}`);
  }
}

/**
 * Computes the table of the current grid (every variant with `all`) on `workers` web workers (0:
 * on the page); resolves to `{ table, where }` (the engine's table; where it ran, as text). Sets
 * `page.computing` while workers compute; its caller clears it.
 */
export async function computeTable(all, workers) {
  const { files, grid, snapshot } = tableGrid();
  let table = null;
  let where = 'on the page';
  const running = tablePool(workers);
  if (running) {
    try {
      page.computing = true;
      const parts = await running.parts(grid, snapshot, all);
      table = mergeLeaveOneOut(parts, all);
      where = `on ${running.size} worker${running.size > 1 ? 's' : ''}`;
      timings.leaveOneOutParts = running.timings;
    } catch (e) {
      if (!(e instanceof WorkerFailure)) throw e;
      // Workers that cannot start (e.g. no module workers): the page computes the table.
      console.warn(`${e.message}; the table runs on the page`);
      tablePool(0);
    }
  }
  table ??= page.ws.leaveOneOut(Uint32Array.from(files), all);
  return { table, where };
}

// A web worker computing parts of the leave-one-out table: it instantiates the page's wasm module,
// reads the grid's snapshot bytes into an `Evaluation` and answers each job with its part's bytes
// (all computing in wasm). Messages: `{ module }` first, `{ grid, snapshot }` to hold a grid, and
// jobs `{ id, grid, all, index, count }`.
import init, { Evaluation } from './pkg/motion_signatures.js';

let ready = null;
let evaluation = null;
let grid = null;
let gridError = null;

self.onmessage = async ({ data: message }) => {
  if (message.module) {
    ready = init({ module_or_path: message.module });
    return;
  }
  try {
    if (!ready) throw new Error('this worker was given no wasm module');
    await ready;
    const t0 = performance.now();
    if (message.snapshot) {
      evaluation?.free();
      evaluation = null;
      grid = message.grid;
      gridError = null;
      try {
        evaluation = new Evaluation(message.snapshot);
      } catch (e) {
        gridError = e;
      }
    }
    if (message.id === undefined) return;
    if (grid !== message.grid) throw new Error('this worker holds another grid than the job\'s');
    if (gridError) throw gridError;
    const t1 = performance.now();
    const part = evaluation.part(message.all, message.index, message.count);
    const ms = { read: t1 - t0, part: performance.now() - t1 };
    self.postMessage({ id: message.id, part, ms }, [part.buffer]);
  } catch (e) {
    if (message.id !== undefined) self.postMessage({ id: message.id, error: e?.message ?? String(e) });
  }
};

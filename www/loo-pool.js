// Runs the leave-one-out table on web workers, one part per worker, so that the figures keep
// walking and the held-out rows share the cores; the page merges the parts (`mergeLeaveOneOut`),
// which gives the bits of a table computed in one piece.

/** A worker that could not start or crashed (the page then computes the table itself). */
export class WorkerFailure extends Error {}

export class TablePool {
  /**
   * Starts `size` workers on the compiled wasm `module` (see `wasmModule()`); `workerUrl` is the
   * module worker script (loo-worker.js).
   */
  constructor(size, module, workerUrl = new URL('./loo-worker.js', import.meta.url)) {
    this.workers = Array.from({ length: size }, () => new Worker(workerUrl, { type: 'module' }));
    for (const w of this.workers) w.postMessage({ module });
    this.pending = new Map();
    this.nextId = 0;
    this.grids = new Map();
    this.timings = [];
    for (const w of this.workers) {
      w.onmessage = ({ data }) => this.settle(data);
      w.onerror = (e) => {
        e.preventDefault();
        this.failAll(new WorkerFailure(`a leave-one-out worker failed: ${e.message || 'it could not start'}`));
      };
    }
  }

  get size() {
    return this.workers.length;
  }

  settle({ id, part, ms, error }) {
    const job = this.pending.get(id);
    if (!job) return;
    this.pending.delete(id);
    if (error) job.reject(new Error(error));
    else {
      this.timings.push(ms);
      job.resolve(part);
    }
  }

  failAll(error) {
    for (const job of this.pending.values()) job.reject(error);
    this.pending.clear();
    this.grids.clear();
  }

  /**
   * Hands grid `grid` to every worker that does not hold it yet: `snapshot()` gives its bytes
   * (`Workspace.leaveOneOutSnapshot`), called only when a worker needs them.
   */
  prepare(grid, snapshot) {
    const needs = this.workers.filter((w) => this.grids.get(w) !== grid);
    if (!needs.length) return;
    const bytes = snapshot();
    for (const w of needs) {
      // Transferred, not copied: the last worker gets the original buffer, the others copies.
      const copy = w === needs[needs.length - 1] ? bytes : bytes.slice();
      w.postMessage({ grid, snapshot: copy }, [copy.buffer]);
      this.grids.set(w, grid);
    }
  }

  /**
   * Computes the table's parts on grid `grid` (see `prepare`), every variant with `all`; resolves
   * to the parts' bytes for `mergeLeaveOneOut`.
   */
  parts(grid, snapshot, all) {
    this.prepare(grid, snapshot);
    const count = this.workers.length;
    /** Per part of the last table: `{ read, part }` ms (reading the snapshot, computing). */
    this.timings = [];
    return Promise.all(this.workers.map((w, index) => {
      const id = this.nextId++;
      return new Promise((resolve, reject) => {
        this.pending.set(id, { resolve, reject });
        w.postMessage({ id, grid, all, index, count });
      });
    }));
  }

  /** Stops every worker. */
  close() {
    this.failAll(new Error('the leave-one-out workers were stopped'));
    for (const w of this.workers) w.terminate();
  }
}

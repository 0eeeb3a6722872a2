// Large dropped files: read, parsed and searched for cycles on a module worker (parse-worker.js)
// with a progress bar (the stage and how much of it is done) and a cancel, so that the figures
// keep walking; the main thread never reads such a file, it posts the File itself. The page's
// workspace then gets an excerpt of the file (a minute from its middle), which it parses in a blink.
// Many small files (a folder) are read a few at a time, with the same bar counting them.

import { readFile } from '../drop.js';
import { holdBackground } from './background.js';
import { wasmModule } from '../motion-signatures.js';
import { $ } from './dom.js';
import { page } from './state.js';
import { dropProgress as showProgress, errors, status } from './status.js';

/** Files from this size on go through the worker (bytes). */
export const LARGE = 8 * 1024 * 1024;
/** Seconds of motion a large file keeps for the page. */
const EXCERPT_SECONDS = 60;
/** Small files read at once: each read waits on the browser, one after another is slow. */
const READ_AT_ONCE = 8;
/** From this many small files on, their reading shows in the progress bar. */
const COUNTED = 8;

/** The worker of the file being read, while there is one (its cancel terminates it). */
let running = null;

/**
 * Reads and parses one large file (`{ name, file }`) on a worker; resolves to `{ excerpt, info,
 * kept }` or rejects (error, or 'cancelled').
 */
function parseOnWorker({ name, file }, k, count) {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL('../parse-worker.js', import.meta.url), { type: 'module' });
    const t0 = performance.now();
    const mb = (file.size / 1048576).toFixed(0);
    const label = `${name} (${mb} MB${count > 1 ? `, ${k + 1} of ${count}` : ''})`;
    let stage = 'starting';
    let fraction = null;
    const show = () => {
      const done = fraction === null ? '' : ` ${Math.floor(100 * fraction)} %`;
      showProgress(`${label}: ${stage}${done}… ${((performance.now() - t0) / 1000).toFixed(0)} s`, fraction);
    };
    show();
    const tick = setInterval(show, 250);
    const finish = () => {
      clearInterval(tick);
      worker.terminate();
      running = null;
    };
    running = { cancel: () => { finish(); reject(new Error('cancelled')); } };
    worker.onmessage = ({ data }) => {
      if (data.stage) {
        ({ stage, fraction } = data);
        show();
      } else if (data.error) {
        finish();
        reject(data.error);
      } else {
        finish();
        resolve(data);
      }
    };
    worker.onerror = (e) => {
      e.preventDefault();
      finish();
      reject(new Error(`the parsing worker failed: ${e.message || 'it could not start'}`));
    };
    worker.postMessage({ module: wasmModule(), name, file, seconds: EXCERPT_SECONDS });
  });
}

/**
 * Reads the small files `[{ name, file }]`, READ_AT_ONCE at a time, counting them in the bar when
 * there are many, until `cancelled()`; resolves to a Map from each file read to `{ name, bytes }`.
 * A file that cannot be read is listed in `problems`.
 */
async function readSmall(files, cancelled, problems) {
  const read = new Map();
  let next = 0;
  const count = files.length >= COUNTED;
  const show = () => showProgress(`reading ${read.size} of ${files.length} files…`, read.size / files.length);
  if (count) show();
  const reader = async () => {
    while (next < files.length && !cancelled()) {
      const f = files[next++];
      try {
        read.set(f, await readFile(f));
      } catch (e) {
        problems.push({ file: f.name, problem: `could not be read (${e?.message ?? e}); skipped` });
      }
      if (count) show();
    }
  };
  await Promise.all(Array.from({ length: Math.min(READ_AT_ONCE, files.length) }, reader));
  return read;
}

/**
 * Prepares collected files `[{ name, file }]` for the page, read as `[{ name, bytes }]`: small
 * ones are read here, large ones go through the worker and come back as excerpts (a file that
 * fails, or whose reading is cancelled, is left out). Resolves to `{ files, after }`; `after()`
 * lists what happened, once the drop itself has been handled.
 */
export async function prepareLarge(files) {
  const worker = Boolean(wasmModule());
  const large = worker ? files.filter((f) => f.file.size >= LARGE) : [];
  const notes = [];
  const problems = [];
  const out = [];
  let k = 0;
  const small = files.filter((f) => !large.includes(f));
  let cancelled = false;
  running = { cancel: () => { cancelled = true; } };
  const read = await readSmall(small, () => cancelled, problems);
  running = null;
  if (small.length >= COUNTED) showProgress(null);
  if (cancelled) {
    return { files: [], after: () => errors.add({ file: `${small.length} files`, problem: 'reading cancelled; nothing added' }, 'drop') };
  }
  // The file's worker gets the CPU meanwhile: background work paused, fewer frames drawn.
  page.reading = large.length > 0;
  if (large.length) showProgress(`${large[0].name}: starting…`);
  let resume = () => {};
  try {
    // Cancel works while the background pauses, too: then no large file is read.
    if (large.length) {
      running = { cancel: () => { cancelled = true; } };
      resume = await holdBackground();
      running = null;
    }
    for (const f of files) {
      if (!large.includes(f)) {
        if (read.has(f)) out.push(read.get(f));
        continue;
      }
      try {
        if (cancelled) throw new Error('cancelled');
        const { excerpt, info, kept } = await parseOnWorker(f, k++, large.length);
        out.push({ name: f.name, bytes: excerpt });
        notes.push(`${f.name}: ${(f.file.size / 1048576).toFixed(0)} MB, ${info.frames} frames and ${info.cyclesFound} cycles found on a worker; the page keeps ${kept} frames from the middle`);
      } catch (e) {
        problems.push(e.message === 'cancelled' ? { file: f.name, problem: 'reading cancelled; not added' } : e);
      }
    }
  } finally {
    page.reading = false;
    resume();
  }
  if (large.length) showProgress(null);
  return {
    files: out,
    after: () => {
      for (const p of problems) errors.add(p, 'drop');
      if (notes.length) status(notes.join('; '));
    },
  };
}

/** Wires the progress bar's cancel button. */
export function wireLarge() {
  $('big-file-cancel').addEventListener('click', () => running?.cancel());
}

// Large dropped files: parsed and searched for cycles on a module worker (parse-worker.js) with
// a progress bar and a cancel, so that the figures keep walking; the page's workspace then gets
// an excerpt of the file (a minute from its middle), which it parses in a blink.

import { wasmModule } from '../motion-signatures.js';
import { $ } from './dom.js';
import { errors, status } from './status.js';

/** Files from this size on go through the worker (bytes). */
export const LARGE = 8 * 1024 * 1024;
/** Seconds of motion a large file keeps for the page. */
const EXCERPT_SECONDS = 60;

/** The worker of the file being read, while there is one (its cancel terminates it). */
let running = null;

/** Shows the progress bar: `text`, `fraction` (null: under way, no measure). */
function showProgress(text, fraction = null) {
  $('big-file').hidden = false;
  $('big-file-text').textContent = text;
  const bar = $('big-file-progress');
  if (fraction === null) bar.removeAttribute('value');
  else bar.value = fraction;
}

/** Parses one large file on a worker; resolves to `{ excerpt, info, kept }` or rejects (error, or 'cancelled'). */
function parseOnWorker({ name, bytes }, k, count) {
  return new Promise((resolve, reject) => {
    const worker = new Worker(new URL('../parse-worker.js', import.meta.url), { type: 'module' });
    const t0 = performance.now();
    const mb = (bytes.length / 1048576).toFixed(0);
    const label = `${name} (${mb} MB${count > 1 ? `, ${k + 1} of ${count}` : ''})`;
    let stage = 'starting';
    const tick = setInterval(() => showProgress(`${label}: ${stage}… ${((performance.now() - t0) / 1000).toFixed(0)} s`, (k + 0.5) / count), 250);
    const done = () => {
      clearInterval(tick);
      worker.terminate();
      running = null;
    };
    running = { cancel: () => { done(); reject(new Error('cancelled')); } };
    worker.onmessage = ({ data }) => {
      if (data.stage) stage = data.stage;
      else if (data.error) {
        done();
        reject(data.error);
      } else {
        done();
        resolve(data);
      }
    };
    worker.onerror = (e) => {
      e.preventDefault();
      done();
      reject(new Error(`the parsing worker failed: ${e.message || 'it could not start'}`));
    };
    worker.postMessage({ module: wasmModule(), name, bytes, seconds: EXCERPT_SECONDS }, [bytes.buffer]);
  });
}

/**
 * Prepares dropped files `[{ name, bytes }]` for the page: large ones go through the worker and
 * come back as excerpts (a file that fails, or whose reading is cancelled, is left out). Resolves
 * to `{ files, after }`; `after()` lists what happened, once the drop itself has been handled.
 */
export async function prepareLarge(files) {
  const large = files.filter((f) => f.bytes.length >= LARGE);
  if (large.length === 0 || !wasmModule()) return { files, after: () => {} };
  const notes = [];
  const problems = [];
  const out = [];
  let k = 0;
  for (const f of files) {
    if (f.bytes.length < LARGE) {
      out.push(f);
      continue;
    }
    const size = f.bytes.length;
    try {
      const { excerpt, info, kept } = await parseOnWorker(f, k++, large.length);
      out.push({ name: f.name, bytes: excerpt });
      notes.push(`${f.name}: ${(size / 1048576).toFixed(0)} MB, ${info.frames} frames and ${info.cycles} cycles found on a worker; the page keeps ${kept} frames from the middle`);
    } catch (e) {
      problems.push(e.message === 'cancelled' ? { file: f.name, problem: 'reading cancelled; not added' } : e);
    }
  }
  $('big-file').hidden = true;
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

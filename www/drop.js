// Collecting dropped or picked files (folders included) and listing errors next to the drop zone.

/** Reads every file of a FileSystemEntry tree; resolves to [{ name, file }] (name = relative path). */
async function readEntry(entry, prefix, out) {
  if (entry.isFile) {
    const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
    out.push({ name: prefix + entry.name, file });
  } else if (entry.isDirectory) {
    const reader = entry.createReader();
    // readEntries returns the directory in batches until an empty one.
    for (;;) {
      const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
      if (batch.length === 0) break;
      for (const child of batch) await readEntry(child, `${prefix}${entry.name}/`, out);
    }
  }
}

/**
 * Returns the files of a DataTransfer (drop event) or FileList (input), folders walked, unread:
 * resolves to [{ name, file: File }], sorted by name.
 */
export async function collectFiles(source) {
  const found = [];
  const items = source && source.items ? [...source.items] : [];
  const entries = items.map((i) => (i.kind === 'file' && i.webkitGetAsEntry ? i.webkitGetAsEntry() : null));
  if (entries.length > 0 && entries.every(Boolean)) {
    for (const entry of entries) await readEntry(entry, '', found);
  } else {
    const files = source.files || source;
    for (const file of files) found.push({ name: file.webkitRelativePath || file.name, file });
  }
  found.sort((a, b) => (a.name < b.name ? -1 : a.name > b.name ? 1 : 0));
  return found;
}

/** Reads one collected file: `{ name, bytes: Uint8Array }`. */
export async function readFile({ name, file }) {
  return { name, bytes: new Uint8Array(await file.arrayBuffer()) };
}

/**
 * What collected files (`[{ name, file }]`) go through before `onFiles`, which gets them read
 * (`[{ name, bytes }]`): `prepare(files)` resolves to `{ files, after }` (`after()` runs once
 * `onFiles` returned). By default each file is read as it is; see `setPrepare`.
 */
let prepare = async (files) => {
  const read = [];
  for (const f of files) read.push(await readFile(f));
  return { files: read, after: () => {} };
};

/** Sets the step dropped files go through before the page gets them (e.g. large files on a worker). */
export function setPrepare(fn) {
  prepare = fn;
}

/** Hands `files` to `onFiles` (which may return a promise) through the prepare step. */
async function deliver(files, onFiles) {
  const { files: ready, after } = await prepare(files);
  await onFiles(ready);
  after();
}

/** The drops being handled, one after another: a drop made meanwhile waits its turn. */
let queue = Promise.resolve();

/** Queues the delivery of collected files (a promise of them). */
function enqueue(collected, onFiles) {
  queue = queue.then(async () => deliver(await collected, onFiles)).catch((e) => console.error(e));
  return queue;
}

/** Wires a drop zone element (and optional file inputs) to `onFiles(files)`. */
export function wireDropZone(zone, inputs, onFiles) {
  const stop = (e) => { e.preventDefault(); e.stopPropagation(); };
  zone.addEventListener('dragenter', (e) => { stop(e); zone.classList.add('over'); });
  zone.addEventListener('dragover', (e) => { stop(e); zone.classList.add('over'); });
  zone.addEventListener('dragleave', (e) => { stop(e); zone.classList.remove('over'); });
  zone.addEventListener('drop', async (e) => {
    stop(e);
    zone.classList.remove('over');
    // Collected now: the DataTransfer is readable only while the event is handled.
    await enqueue(collectFiles(e.dataTransfer), onFiles);
  });
  for (const input of inputs) {
    input.addEventListener('change', async () => {
      const files = collectFiles(input.files);
      input.value = '';
      await enqueue(files, onFiles);
    });
  }
  // A drop that misses the zone must not navigate away from the page (and lose the state).
  window.addEventListener('dragover', (e) => e.preventDefault());
  window.addEventListener('drop', (e) => e.preventDefault());
}

/** A list of readable errors (file, line, problem) beside the drop zone; text only, never HTML. */
export class ErrorList {
  constructor(element) {
    this.element = element;
  }

  clear() {
    this.element.replaceChildren();
  }

  /** Adds one error: `error` may carry file / line / column / joint / problem (the engine's). */
  add(error, fallbackFile = '') {
    const item = document.createElement('li');
    const file = document.createElement('strong');
    file.textContent = error.file || fallbackFile || 'input';
    item.append(file);
    if (error.line) {
      const where = document.createElement('span');
      where.className = 'where';
      where.textContent = ` line ${error.line}${error.column ? `, column ${error.column}` : ''}`;
      item.append(where);
    }
    const problem = document.createElement('span');
    problem.className = 'problem';
    problem.textContent = `: ${error.problem || error.message || String(error)}`;
    item.append(problem);
    this.element.append(item);
    return item;
  }
}

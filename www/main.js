// The page: default data → cycles → model, a grid of walking figures, and the panels.
//
// All computing happens in the wasm engine (motion-signatures.js); this module only moves
// typed arrays to the renderer and text into the DOM (always as textContent).

import { load, Workspace, canonicalSkeleton, inPlace, mergeLeaveOneOut, wasmModule } from './motion-signatures.js';
import { TablePool, WorkerFailure } from './loo-pool.js';
import { StickRenderer } from './render.js';
import { OrbitCamera } from './camera.js';
import { Figure, Scene } from './figures.js';
import { Playback } from './playback.js';
import { wireDropZone, ErrorList } from './drop.js';
import { readState, writeState, list } from './state.js';
import { spectrumPlot, scatterPlot, fillTable } from './plots.js';

const $ = (id) => document.getElementById(id);
const SPACING = 190; // between columns (actions), cm
const ROW = 150; // between rows (people), cm
const COLORS = {
  real: [0.9, 0.75, 0.35],
  observed: [0.45, 0.85, 0.5],
  synth: [1.0, 0.45, 0.4],
  blend: [0.75, 0.6, 1.0],
  own: [0.45, 0.7, 1.0],
};

/** Everything the page knows; the wasm workspace holds the numbers. */
const app = {
  ws: null,
  manifest: null,
  files: [],          // per workspace file: its info (labels, cycles, role)
  model: null,        // info of the current model (people, actions, spectra, coordinates)
  people: [],
  actions: [],
  grid: 'default',    // 'default' | 'own'
  extraRows: [],      // [{ label, color, motions: [{ column, id, label }] }]
  state: readState(),
  timings: {},
  bones: null,
};

// ---------------------------------------------------------------- figures and labels

/** Returns a Figure looping an engine motion in place (treadmill: travel per loop removed). */
function loopFigure(loop, color, offset, label) {
  return new Figure({ positions: inPlace(loop), parents: app.skeleton.parents, frameTime: loop.frameTime, color, offset, label });
}

const scene = new Scene();
const cells = new Map(); // "row:col" → figure, for the grid
const labelNodes = [];

function cellOffset(row, col) {
  return [col * SPACING, 0, row * ROW];
}

function setFigure(row, col, figure) {
  const key = `${row}:${col}`;
  const old = cells.get(key);
  if (old) scene.figures.splice(scene.figures.indexOf(old), 1);
  if (figure) {
    cells.set(key, figure);
    scene.figures.push(figure);
  } else cells.delete(key);
}

function clearRows(keep) {
  for (const key of [...cells.keys()]) if (!keep(Number(key.split(':')[0]))) setFigure(...key.split(':').map(Number), null);
}

/** Grid row of extra row `k` (synthesized, blended...): in front of the people, nearest the camera. */
const extraRow = (k) => app.people.length + 0.6 + k;

/** Rebuilds the row/column header labels (DOM spans, text only) for the current grid. */
function rebuildLabels() {
  const host = $('labels');
  host.replaceChildren();
  labelNodes.length = 0;
  const add = (text, pos, cls = '') => {
    const span = document.createElement('span');
    span.textContent = text;
    if (cls) span.className = cls;
    host.append(span);
    labelNodes.push({ span, pos });
  };
  // Column headers on the floor in front of the nearest row, where perspective spreads the columns
  // widest (at the back the names of neighbouring columns overlap).
  const front = (extraRow(app.extraRows.length) - 0.1) * ROW;
  app.actions.forEach((a, c) => add(a, [c * SPACING, 0, front]));
  if (app.extraColumn) add(app.extraColumn, [app.actions.length * SPACING, 0, front], 'synth');
  app.people.forEach((p, r) => add(p, [-SPACING * 0.85, 10, r * ROW]));
  app.extraRows.forEach((row, k) => add(row.label, [-SPACING * 0.85, 10, extraRow(k) * ROW], 'synth'));
}

function placeLabels(viewProjection, width, height) {
  for (const { span, pos } of labelNodes) {
    const [x, y, z] = pos;
    const m = viewProjection;
    const w = m[3] * x + m[7] * y + m[11] * z + m[15];
    if (w <= 0) {
      span.hidden = true;
      continue;
    }
    span.hidden = false;
    const sx = ((m[0] * x + m[4] * y + m[8] * z + m[12]) / w + 1) / 2;
    const sy = (1 - (m[1] * x + m[5] * y + m[9] * z + m[13]) / w) / 2;
    span.style.left = `${(sx * width).toFixed(1)}px`;
    span.style.top = `${(sy * height).toFixed(1)}px`;
  }
}

/** Points the camera at the whole grid, room for two extra rows in front included. */
function frameAll(camera) {
  const rows = app.people.length + 2;
  const cols = Math.max(1, app.actions.length);
  const z0 = 0;
  const z1 = (rows - 1) * ROW;
  camera.target = [((cols - 1) * SPACING) / 2, 40, z0 + 0.6 * (z1 - z0)];
  camera.distance = Math.max(500, 1.3 * Math.max(cols * SPACING, rows * ROW));
  camera.yaw = 0.1;
  camera.pitch = 0.6;
  app.renderer.setGrid([-SPACING, z0 - ROW, cols * SPACING, z1 + ROW], 50);
}

// ---------------------------------------------------------------- progress and messages

function progress(step, text, fraction) {
  $(`step-${step}`).querySelector('span').textContent = text;
  if (fraction !== undefined) $('progress').value = fraction;
}

function status(text) {
  $('status').textContent = text;
}

const errors = new ErrorList($('errors'));

/** Runs an action; any thrown error is listed next to the drop zone and nothing else changes. */
function guarded(label, fn) {
  try {
    return fn();
  } catch (e) {
    errors.add(e, label);
    return undefined;
  }
}

// ---------------------------------------------------------------- the model

function options() {
  const s = app.state;
  const ranks = list(s.ranks).map(Number);
  return {
    method: s.method,
    personRank: ranks[0] || null,
    actionRank: ranks[1] || null,
    ridge: s.ridge === '' ? null : Number(s.ridge),
  };
}

/** Indices of the files forming the current grid's model, optionally leaving some out. */
function modelFiles({ person = null, action = null, takes = false } = {}) {
  return app.files
    .filter((f) => f && f.grid === app.grid && f.labels && f.cycles > 0 && (takes || f.primary !== false))
    .filter((f) => (person === null || f.labels.person !== person) && (action === null || f.labels.action !== action))
    .map((f) => f.index);
}

/** Builds the model of the current grid (some rows or columns left out); reuses the last one when nothing changed. */
function buildModel(exclude = {}) {
  const files = modelFiles(exclude);
  const key = JSON.stringify([options(), files]);
  if (app.built && app.built.key === key) return app.built.info;
  const t0 = performance.now();
  const info = app.ws.build(options(), Uint32Array.from(files));
  app.timings.lastBuildMs = performance.now() - t0;
  app.built = { key, info };
  return info;
}

function fileOf(person, action) {
  return app.files.find((f) => f && f.primary !== false && f.grid === app.grid && f.labels && f.labels.person === person && f.labels.action === action && f.cycles > 0);
}

// ---------------------------------------------------------------- the grid

function showGrid() {
  clearRows(() => false);
  app.extraColumn = null;
  for (const f of app.files) {
    if (f.grid !== app.grid || !f.labels || f.cycles === 0) continue;
    const r = app.people.indexOf(f.labels.person);
    const c = app.actions.indexOf(f.labels.action);
    if (r < 0 || c < 0 || (cells.has(`${r}:${c}`) && f.primary === false)) continue;
    setFigure(r, c, loopFigure(app.ws.cycle(f.index), app.grid === 'own' ? COLORS.own : COLORS.real, cellOffset(r, c), f.name));
  }
  showExtraRows();
}

function showExtraRows() {
  clearRows((r) => r < app.people.length);
  app.extraRows.forEach((row, k) => {
    for (const m of row.motions) {
      const c = m.column ?? app.actions.indexOf(m.action);
      if (c < 0) continue;
      // Kept with the row, so redrawing never needs the engine's (possibly freed) copy.
      m.loop = m.loop || (m.file !== undefined ? app.ws.cycle(m.file) : app.ws.motion(m.id));
      const { loop } = m;
      setFigure(extraRow(k), c, loopFigure(loop, m.color || row.color, cellOffset(extraRow(k), c), m.label || ''));
    }
  });
  rebuildLabels();
}

// ---------------------------------------------------------------- panels

function fillSelect(select, values, selected, blank = null) {
  select.replaceChildren();
  if (blank !== null) select.append(new Option(blank, ''));
  for (const v of values) select.append(new Option(v, v, false, v === selected));
}

function verdictCell(ok, text) {
  return { text: `${ok ? '✓' : '✗'} ${text}`, cls: ok ? 'good' : 'bad' };
}

function fillResults(table, columns, rows) {
  fillTable(table, columns, rows.map((r) => r.map((v) => (v && typeof v === 'object' && 'text' in v ? v.text : v))));
  rows.forEach((r, i) => r.forEach((v, j) => {
    if (v && typeof v === 'object' && v.cls) table.tBodies[0].rows[i].cells[j].classList.add(v.cls);
  }));
}

function addDownload(cell, id, name) {
  const button = document.createElement('button');
  button.type = 'button';
  button.textContent = 'BVH';
  button.title = `Download ${name}`;
  button.addEventListener('click', () => guarded(name, () => {
    const text = app.ws.exportBvh(id);
    const url = URL.createObjectURL(new Blob([text], { type: 'text/plain' }));
    const a = document.createElement('a');
    a.href = url;
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }));
  cell.replaceChildren(button);
}

/** Frees the engine's copies of the synthesized motions a view showed before (`kind`: its slot). */
function replaceMotions(kind, ids) {
  app.owned = app.owned || {};
  if (app.owned[kind]) app.ws.forget(Uint32Array.from(app.owned[kind]));
  app.owned[kind] = ids;
}

/** Nearest real motion of a synthesized one: among all real motions and among one action's. */
function nearestVerdicts(id, person, action, candidates) {
  const all = app.ws.nearest(id, Uint32Array.from(candidates));
  const sameAction = candidates.filter((i) => app.files[i].labels.action === action);
  const inAction = app.ws.nearest(id, Uint32Array.from(sameAction));
  const fa = app.files[all.file].labels;
  const fb = app.files[inAction.file].labels;
  return [
    verdictCell(fa.person === person && fa.action === action, `${fa.person} ${fa.action}`),
    verdictCell(fb.person === person, fb.person),
  ];
}

/** Returns whether synthesis uses the mirror prior: the option, never with the paper's plain method. */
function mirrorPrior() {
  return app.state.mirror === 'on' && app.state.method !== 'plain';
}

/** New person: held-out style (or dropped files) → synthesized actions next to the real ones. */
function runNewPerson() {
  const person = app.state.person;
  const table = $('person-table');
  if (!person) {
    app.extraRows = [];
    showExtraRows();
    table.replaceChildren();
    return;
  }
  const dropped = person.startsWith('dropped:');
  const t0 = performance.now();
  const model = dropped ? buildModel() : buildModel({ person });
  const mine = app.files.filter((f) => f && f.labels && f.cycles > 0 && f.primary !== false
    && (dropped ? f.droppedAs === person : f.grid === app.grid && f.labels.person === person));
  const wanted = list(app.state.observed);
  const observed = mine.filter((f) => wanted.includes(f.labels.action));
  const usable = observed.length ? observed : mine.slice(0, 1);
  if (usable.length === 0) {
    status(`${person}: no recording to observe (dropped files are not kept across reloads)`);
    return;
  }
  const result = app.ws.synthesizePerson(Uint32Array.from(usable.map((f) => f.index)), mirrorPrior());
  replaceMotions('person', result.motions.map((m) => m.id));
  app.timings.newPersonMs = performance.now() - t0;
  const candidates = [...modelFiles({ person }), ...mine.map((f) => f.index)];
  const rows = [];
  const synthRow = { label: `${dropped ? person.slice(8) : person}: synthesized`, color: COLORS.synth, motions: [] };
  const realRow = { label: `${dropped ? person.slice(8) : person}: recorded`, color: COLORS.real, motions: [] };
  result.motions.forEach((m) => {
    const real = mine.find((f) => f.labels.action === m.action && f.labels.take !== '002');
    const isObserved = usable.some((f) => f.labels.action === m.action);
    synthRow.motions.push({ action: m.action, id: m.id, color: isObserved ? COLORS.observed : COLORS.synth });
    if (real) realRow.motions.push({ action: m.action, file: real.index });
    const label = dropped ? person.slice(8) : person;
    const metrics = real ? app.ws.compare(m.id, real.index) : null;
    const verdicts = real || !dropped ? nearestVerdicts(m.id, label, m.action, candidates) : ['', ''];
    const how = isObserved ? 'observed' : m.mirrored ? 'mirrored' : 'synthesized';
    rows.push([m.action, how, metrics ? metrics.mpjpe : NaN,
      metrics ? metrics.rootVelocity : NaN, metrics ? metrics.duration : NaN, ...verdicts, '']);
  });
  fillResults(table, ['action', '', 'MPJPE cm', 'root vel. err cm/s', 'duration err s', 'nearest of all real', 'nearest in action', 'download'], rows);
  result.motions.forEach((m, i) => addDownload(table.tBodies[0].rows[i].cells[7], m.id, `synthesized_${m.action}_${person.replace(/[^\w-]+/g, '_')}.bvh`));
  app.extraRows = [synthRow, realRow];
  showExtraRows();
  status(`${person}: signature from ${usable.map((f) => f.labels.action).join(' + ')} (${model.people.length} training people), ${app.timings.newPersonMs.toFixed(0)} ms`);
}

function runRecognize() {
  const index = Number($('recognize-file').value);
  if (!Number.isInteger(index) || !app.files[index]) return;
  buildModel();
  const r = app.ws.recognize(index);
  const f = app.files[index];
  $('recognize-verdict').textContent = `${f.name}: nearest person ${r.person}, action ${r.action}`
    + (f.labels ? ` (labelled ${f.labels.person} ${f.labels.action})` : '');
  const order = r.distances.map((d, i) => [i, d]).sort((a, b) => a[1] - b[1]);
  fillResults($('recognize-table'), ['person', 'signature distance', 'action', 'fit residual'],
    order.map(([i, d], k) => [r.people[i], d, r.actions[k] ?? '', r.residuals[k] ?? NaN]));
}

/**
 * New action through basis C: observed files of known people → the action for everyone, drawn in
 * `column` (a held-out action's own, or a new one right of the grid), compared with the real
 * recordings of `compareAction` when there are any.
 */
function showNewAction({ label, column, files, exclude = {}, compareAction = null }) {
  buildModel(exclude);
  const result = app.ws.newAction(Uint32Array.from(files.map((f) => f.index)));
  replaceMotions('action', result.motions.map((m) => m.id));
  const observedPeople = files.map((f) => f.labels.person);
  const rows = [];
  result.motions.forEach((m) => {
    const real = compareAction ? fileOf(m.person, compareAction) : null;
    const metrics = real ? app.ws.compare(m.id, real.index) : null;
    const observed = observedPeople.includes(m.person);
    rows.push([m.person, observed ? 'observed' : 'synthesized', metrics ? metrics.mpjpe : NaN, metrics ? metrics.duration : NaN, '']);
    const r = app.people.indexOf(m.person);
    if (r >= 0) setFigure(r, column, loopFigure(app.ws.motion(m.id), observed ? COLORS.observed : COLORS.synth, cellOffset(r, column), ''));
  });
  const table = $('action-table');
  fillResults(table, ['person', '', 'MPJPE cm', 'duration err s', 'download'], rows);
  result.motions.forEach((m, i) => addDownload(table.tBodies[0].rows[i].cells[4], m.id, `new-action_${label.replace(/[^\w-]+/g, '_')}_${m.person}.bvh`));
  app.extraColumn = column >= app.actions.length ? label : null;
  rebuildLabels();
  status(`${label}: synthesized for ${result.motions.length} people from ${observedPeople.join(', ')} (basis C)`);
}

function runNewAction() {
  const action = $('held-out-action').value;
  const person = $('action-person').value;
  const observed = action && person ? fileOf(person, action) : null;
  if (!observed) return;
  showNewAction({ label: action, column: app.actions.indexOf(action), files: [observed], exclude: { action }, compareAction: action });
}

function runBlend() {
  const a = $('blend-a').value;
  const b = $('blend-b').value;
  const t = Number($('blend-t').value);
  $('blend-t-value').textContent = t.toFixed(2);
  if (!a || !b) return;
  buildModel();
  const result = app.ws.blend(a, b, t);
  app.extraRows = [{ label: `${a} → ${b} @ ${t.toFixed(2)}`, color: COLORS.blend, motions: result.motions.map((m) => ({ action: m.action, id: m.id })) }];
  showExtraRows();
  // The figures hold their own positions; the engine's copies are not needed for a blend.
  replaceMotions('blend', result.motions.map((m) => m.id));
  app.state.blend = `${a},${b},${t}`;
  writeState(app.state);
}

function runPlots() {
  const m = app.model;
  if (!m) return;
  spectrumPlot($('plot-spectra'), m.spectra);
  scatterPlot($('plot-people'), m.people.map((p, i) => ({ x: m.personCoords[i][0], y: m.personCoords[i][1] ?? 0, label: p })), 'People space (P, first two coordinates)');
  scatterPlot($('plot-actions'), m.actions.map((a, i) => ({ x: m.actionCoords[i][0], y: m.actionCoords[i][1] ?? 0, label: a })), 'Action space (A, first two coordinates)');
}

let pool = null;
let looRuns = 0;

/**
 * Returns how many workers share the leave-one-out table: `?workers=N` in the page's address, else
 * one less than the hardware threads (at most 4), and none (the page computes) below 4 threads,
 * where the page's own thread and the drawing leave too little for workers to gain.
 */
function defaultWorkers() {
  const asked = new URLSearchParams(location.search).get('workers');
  if (asked !== null && /^\d+$/.test(asked)) return Math.min(16, Number(asked));
  const threads = navigator.hardwareConcurrency || 1;
  return threads >= 4 ? Math.min(4, threads - 1) : 0;
}

/** Returns `size` leave-one-out workers (started at the first call), or null for none. */
function tablePool(size = defaultWorkers()) {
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

/** Returns the files of the leave-one-out table, the key of their grid, and its snapshot. */
function tableGrid() {
  const files = modelFiles({ takes: true });
  const grid = JSON.stringify(files.map((i) => [i, app.files[i].labels]));
  return { files, grid, snapshot: () => app.ws.leaveOneOutSnapshot(Uint32Array.from(files)) };
}

/** Builds the table's grid ahead (and hands it to the workers), so that a table need not wait. */
function prepareTable() {
  const { files, grid, snapshot } = tableGrid();
  try {
    const workers = tablePool();
    if (workers) workers.prepare(grid, snapshot);
    else app.ws.prepareLeaveOneOut(Uint32Array.from(files));
  } catch (e) {
    // Not a full grid (yet): the table says why when asked for.
    console.info(`leave-one-out grid not prepared: ${e.message}`);
  }
}

/**
 * Computes the leave-one-out table on `workers` web workers (0: on the page; by default see
 * `defaultWorkers`) and shows it.
 */
async function runLeaveOneOut({ workers: size = defaultWorkers() } = {}) {
  const run = ++looRuns;
  const { files, grid, snapshot } = tableGrid();
  const all = $('loo-all').checked;
  const button = $('run-loo');
  button.disabled = true;
  $('loo-time').textContent = 'computing…';
  // Let the button and the text show before a table on the page holds the thread.
  await new Promise((r) => setTimeout(r, 0));
  const t0 = performance.now();
  try {
    let table = null;
    let where = 'on the page';
    const workers = tablePool(size);
    if (workers) {
      try {
        app.computing = true;
        const parts = await workers.parts(grid, snapshot, all);
        table = mergeLeaveOneOut(parts, all);
        where = `on ${workers.size} worker${workers.size > 1 ? 's' : ''}`;
        app.timings.leaveOneOutParts = workers.timings;
      } catch (e) {
        if (!(e instanceof WorkerFailure)) throw e;
        // Workers that cannot start (e.g. no module workers): the page computes the table.
        console.warn(`${e.message}; the table runs on the page`);
        tablePool(0);
      }
    }
    table ??= app.ws.leaveOneOut(Uint32Array.from(files), all);
    if (run !== looRuns) return;
    const ms = performance.now() - t0;
    app.timings.leaveOneOutMs = ms;
    app.timings.leaveOneOutWhere = where;
    fillTable($('loo-table'), table.columns, table.rows);
    $('loo-time').textContent = `${table.cases} cases in ${ms.toFixed(0)} ms ${where}`;
  } catch (e) {
    if (run === looRuns) {
      $('loo-time').textContent = '';
      errors.add(e, 'leave-one-out');
    }
  } finally {
    if (run === looRuns) {
      button.disabled = false;
      app.computing = false;
    }
  }
}

// ---------------------------------------------------------------- files

function addFiles(files, role) {
  const added = [];
  for (const { name, bytes } of files) {
    if (!/\.bvh$/i.test(name)) {
      errors.add({ file: name, problem: 'not a .bvh file; skipped' });
      continue;
    }
    const info = guarded(name, () => app.ws.addFile(name, bytes));
    if (!info) continue;
    info.grid = role === 'dataset' ? 'own' : 'extra';
    // Labels from the name when it follows the pattern (the default data's, unless changed).
    app.ws.applyPattern($('pattern').value, Uint32Array.of(info.index));
    info.labels = app.ws.fileInfo(info.index).labels;
    info.droppedAs = role === 'person' ? `dropped:${files.length > 1 ? name.split('/')[0].replace(/\.bvh$/i, '') : name.replace(/\.bvh$/i, '')}` : null;
    app.files[info.index] = info;
    added.push(info);
  }
  return added;
}

function onDrop(files) {
  errors.clear();
  const role = $('drop-role').value;
  const added = addFiles(files, role);
  if (added.length === 0) {
    status(files.length ? 'Nothing was added; the earlier state is unchanged.' : '');
    return;
  }
  const noCycle = added.filter((f) => f.cycles === 0);
  for (const f of noCycle) errors.add({ file: f.name, problem: f.cycleError || 'no complete motion cycle found' });
  const good = added.filter((f) => f.cycles > 0);
  if (good.length === 0) return;
  if (role === 'person') {
    // Dropped files get actions from their names when the pattern fits, else by recognition.
    for (const f of good) {
      if (!f.labels || !app.actions.includes(f.labels.action)) {
        buildModel();
        const r = app.ws.recognize(f.index);
        f.labels = { ...(f.labels || {}), action: r.action, person: f.droppedAs };
        app.ws.setLabels(f.index, f.labels);
      } else {
        f.labels = { ...f.labels, person: f.droppedAs };
        app.ws.setLabels(f.index, f.labels);
      }
    }
    const who = good[0].droppedAs;
    refreshPersonChoices(who);
    app.state.person = who;
    app.state.observed = [...new Set(good.map((f) => f.labels.action))].join(',');
    refreshObserved();
    selectTab('person');
    guarded(who, runNewPerson);
  } else if (role === 'recognize') {
    refreshRecognizeChoices(good[good.length - 1].index);
    selectTab('recognize');
    guarded(good[0].name, runRecognize);
  } else if (role === 'action') {
    // The performer comes from the name when it follows the pattern, else by recognition.
    buildModel();
    for (const f of good) {
      if (!f.labels || !app.people.includes(f.labels.person)) {
        f.labels = { ...(f.labels || {}), person: app.ws.recognize(f.index).person };
      }
      f.labels = { ...f.labels, action: `new:${good[0].name}` };
      app.ws.setLabels(f.index, f.labels);
    }
    selectTab('action');
    showNewAction({ label: good[0].name.replace(/\.bvh$/i, ''), column: app.actions.length, files: good });
  } else {
    refreshDataTable();
    selectTab('data');
    status(`${good.length} files of your own added; check their labels, then "Build model from these files"`);
  }
}

function refreshDataTable() {
  const own = app.files.filter((f) => f && f.grid === 'own');
  const fields = ['person', 'action', 'take'];
  const table = $('data-table');
  fillTable(table, ['file', ...fields, 'cycles'], own.map((f) => [f.name, '', '', '', f.cycles]));
  own.forEach((f, i) => fields.forEach((field, k) => {
    const input = document.createElement('input');
    input.value = f.labels?.[field] ?? '';
    input.setAttribute('aria-label', `${field} of ${f.name}`);
    input.addEventListener('change', () => guarded(f.name, () => {
      f.labels = { ...(f.labels || {}), [field]: input.value };
      app.ws.setLabels(f.index, f.labels);
    }));
    table.tBodies[0].rows[i].cells[k + 1].replaceChildren(input);
  }));
}

// ---------------------------------------------------------------- choices and state

function refreshPersonChoices(selected = app.state.person) {
  const dropped = [...new Set(app.files.filter((f) => f && f.droppedAs).map((f) => f.droppedAs))];
  const select = $('held-out');
  fillSelect(select, app.people, selected, '(none)');
  for (const d of dropped) select.append(new Option(`${d.slice(8)} (dropped)`, d, false, d === selected));
}

function refreshObserved() {
  const box = $('observed');
  const legend = box.querySelector('legend');
  box.replaceChildren(legend);
  const wanted = list(app.state.observed);
  for (const a of app.actions) {
    const label = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.value = a;
    input.checked = wanted.includes(a);
    input.addEventListener('change', () => {
      app.state.observed = [...box.querySelectorAll('input:checked')].map((i) => i.value).join(',');
      writeState(app.state);
      guarded('new person', runNewPerson);
    });
    label.append(input, document.createTextNode(` ${a}`));
    box.append(label);
  }
}

function refreshRecognizeChoices(selected) {
  const select = $('recognize-file');
  select.replaceChildren();
  for (const f of app.files) if (f && f.cycles > 0) select.append(new Option(f.name, String(f.index), false, f.index === selected));
}

function refreshChoices() {
  refreshPersonChoices();
  refreshObserved();
  refreshRecognizeChoices();
  fillSelect($('held-out-action'), app.actions, app.actions[app.actions.length - 1]);
  fillSelect($('action-person'), app.people, app.people[0]);
  const [a, b, t] = list(app.state.blend);
  fillSelect($('blend-a'), app.people, a || app.people[0]);
  fillSelect($('blend-b'), app.people, b || app.people[1]);
  if (t !== undefined) $('blend-t').value = t;
}

function selectTab(name) {
  for (const b of document.querySelectorAll('#tabs button')) b.setAttribute('aria-selected', String(b.dataset.tab === name));
  for (const p of document.querySelectorAll('.panel')) p.hidden = p.id !== `panel-${name}`;
  app.state.view = name;
  writeState(app.state);
  if (name === 'plots') runPlots();
  if (name === 'blend') guarded('blend', runBlend);
}

function rebuild() {
  app.model = guarded('model', () => buildModel());
  if (!app.model) return;
  app.people = app.model.people;
  app.actions = app.model.actions;
  $('method-description').textContent = app.model.description;
  writeState(app.state);
  if (app.state.view === 'plots') runPlots();
  if (app.state.person) guarded('new person', runNewPerson);
  else if (app.state.view === 'blend') guarded('blend', runBlend);
}

function wireUi(camera) {
  for (const b of document.querySelectorAll('#tabs button')) b.addEventListener('click', () => selectTab(b.dataset.tab));
  $('held-out').addEventListener('change', () => {
    app.state.person = $('held-out').value;
    writeState(app.state);
    guarded('new person', runNewPerson);
  });
  $('recognize-file').addEventListener('change', () => guarded('recognition', runRecognize));
  $('held-out-action').addEventListener('change', () => guarded('new action', runNewAction));
  $('action-person').addEventListener('change', () => guarded('new action', runNewAction));
  for (const id of ['blend-a', 'blend-b', 'blend-t']) $(id).addEventListener('input', () => guarded('blend', runBlend));
  const methods = app.ws.methods();
  fillSelect($('method'), methods.map((m) => m.name), app.state.method);
  $('method').addEventListener('change', () => { app.state.method = $('method').value; rebuild(); });
  const ranks = list(app.state.ranks);
  $('rank-person').value = ranks[0] || '';
  $('rank-action').value = ranks[1] || '';
  $('ridge').value = app.state.ridge;
  const onRanks = () => {
    app.state.ranks = [$('rank-person').value, $('rank-action').value].some(Boolean) ? `${$('rank-person').value},${$('rank-action').value}` : '';
    app.state.ridge = $('ridge').value;
    rebuild();
  };
  for (const id of ['rank-person', 'rank-action', 'ridge']) $(id).addEventListener('change', onRanks);
  const mirror = $('mirror');
  const showMirror = () => {
    mirror.checked = app.state.mirror === 'on';
    mirror.disabled = app.state.method === 'plain';
  };
  showMirror();
  mirror.addEventListener('change', () => { app.state.mirror = mirror.checked ? 'on' : 'off'; rebuild(); });
  $('method').addEventListener('change', showMirror);
  $('run-loo').addEventListener('click', () => runLeaveOneOut());
  $('apply-pattern').addEventListener('click', () => guarded('pattern', () => {
    const own = app.files.filter((f) => f && f.grid === 'own');
    const misses = app.ws.applyPattern($('pattern').value, Uint32Array.from(own.map((f) => f.index)));
    own.forEach((f, k) => {
      f.labels = app.ws.fileInfo(f.index).labels;
      if (misses[k]) errors.add({ file: f.name, problem: misses[k] });
    });
    refreshDataTable();
  }));
  $('build-own').addEventListener('click', () => guarded('your data', () => {
    const previous = app.grid;
    app.grid = 'own';
    const model = guarded('your data', () => buildModel());
    if (!model) {
      app.grid = previous;
      return;
    }
    app.model = model;
    app.people = model.people;
    app.actions = model.actions;
    app.extraRows = [];
    app.state.person = '';
    refreshChoices();
    showGrid();
    frameAll(camera);
    status(`Model of your data: ${model.people.length} people × ${model.actions.length} actions`);
  }));
  $('back-default').addEventListener('click', () => {
    app.grid = 'default';
    rebuild();
    refreshChoices();
    showGrid();
    frameAll(camera);
  });
  $('reset-view').addEventListener('click', () => frameAll(camera));
  window.addEventListener('keydown', (e) => {
    if ((e.key === 'f' || e.key === 'F') && !(e.target instanceof HTMLInputElement)) frameAll(camera);
  });
  wireDropZone($('drop-zone'), [$('pick-files'), $('pick-folder')], (files) => guarded('drop', () => onDrop(files)));
}

// ---------------------------------------------------------------- start

async function fetchAll(manifest, onFile) {
  // A few requests in flight; files are handed over in manifest order.
  const urls = manifest.files.map((f) => `data/${encodeURIComponent(f.file)}`);
  const pending = urls.map(() => null);
  let next = 0;
  const start = () => {
    const i = next++;
    if (i < urls.length) pending[i] = fetch(urls[i]).then((r) => (r.ok ? r.arrayBuffer() : Promise.reject(new Error(`${urls[i]}: HTTP ${r.status}`))));
  };
  for (let k = 0; k < 8; k++) start();
  for (let i = 0; i < urls.length; i++) {
    const tWait = performance.now();
    const buffer = await pending[i];
    app.timings.fetchWaitMs = (app.timings.fetchWaitMs || 0) + performance.now() - tWait;
    start();
    await onFile(manifest.files[i], new Uint8Array(buffer), i);
  }
}

async function main() {
  performance.mark('mosig-start');
  const canvas = $('view');
  app.renderer = new StickRenderer(canvas);
  const camera = new OrbitCamera();
  camera.attach(canvas);
  const playback = new Playback();
  playback.bind({
    play: $('play'), stepBack: $('step-back'), stepForward: $('step-forward'),
    speed: $('speed'), speedValue: $('speed-value'), scrub: $('scrub'), loop: $('loop'),
  });
  playback.setSpeed(Number(app.state.speed) || 1);

  const frameTimes = [];
  let firstFigure = false;
  let lastDraw = -Infinity;
  const frame = (now) => {
    requestAnimationFrame(frame);
    // While files stream in or workers compute the table, draw at ~10 fps so they keep the CPU.
    if ((app.loading || app.computing) && now - lastDraw < 100) return;
    lastDraw = now;
    const t = playback.tick(now);
    const t0 = performance.now();
    const packed = scene.pack(t);
    app.renderer.draw(camera, ...packed);
    const { width, height } = canvas.getBoundingClientRect();
    placeLabels(camera.viewProjection(canvas.width / canvas.height), width, height);
    frameTimes.push(performance.now() - t0);
    if (frameTimes.length > 240) frameTimes.shift();
    if (!firstFigure && packed[1] > 0) {
      firstFigure = true;
      performance.mark('mosig-first-figures');
      app.timings.firstFiguresMs = performance.measure('first', 'mosig-start', 'mosig-first-figures').duration;
      document.body.dataset.figures = 'walking';
    }
  };
  requestAnimationFrame(frame);

  await load();
  app.ws = new Workspace();
  app.skeleton = canonicalSkeleton();
  app.manifest = await (await fetch('data/manifest.json')).json();
  app.people = app.manifest.people;
  app.actions = app.manifest.actions;
  frameAll(camera);
  rebuildLabels();
  playback.setDuration(2, 1 / 30);

  let cycles = 0;
  const total = app.manifest.files.length;
  app.loading = true;
  await fetchAll(app.manifest, async (entry, bytes, i) => {
    const tAdd = performance.now();
    const info = guarded(entry.file, () => app.ws.addFile(entry.file, bytes));
    app.timings.engineMs = (app.timings.engineMs || 0) + performance.now() - tAdd;
    if (info) {
      info.labels = { person: entry.person, action: entry.action, take: entry.take };
      app.ws.setLabels(info.index, info.labels);
      info.grid = 'default';
      info.primary = entry.take === '001';
      app.files[info.index] = info;
      cycles += info.cycles;
      if (info.cycles > 0 && info.primary) {
        const r = app.people.indexOf(info.labels.person);
        const c = app.actions.indexOf(info.labels.action);
        if (r >= 0 && c >= 0) setFigure(r, c, loopFigure(app.ws.cycle(info.index), COLORS.real, cellOffset(r, c), entry.file));
      } else if (info.cycles === 0) console.warn(`${entry.file}: ${info.cycleError}`);
    }
    progress('files', `${i + 1}/${total}`, (0.9 * (i + 1)) / total);
    progress('cycles', String(cycles));
    // Awaiting the next file lets the browser paint progress and the figures so far; when it
    // has already arrived, yield now and then anyway.
    if (i % 12 === 11) await new Promise((r) => setTimeout(r, 0));
  });
  app.loading = false;
  app.timings.loadMs = performance.now() - performance.getEntriesByName('mosig-start')[0].startTime;

  progress('model', 'building…');
  await new Promise((r) => setTimeout(r, 0));
  const t0 = performance.now();
  rebuild();
  app.timings.modelMs = performance.now() - t0;
  progress('model', app.model ? `${app.model.people.length} × ${app.model.actions.length}, ${app.timings.modelMs.toFixed(0)} ms` : 'failed', 1);
  performance.mark('mosig-ready');
  app.timings.readyMs = performance.measure('ready', 'mosig-start', 'mosig-ready').duration;
  $('loading').classList.add('done');
  refreshChoices();
  wireUi(camera);
  showGrid();
  if (app.state.view !== 'grid') selectTab(app.state.view);
  status(`${app.files.filter(Boolean).length} clips, ${cycles} cycles; model built in ${app.timings.modelMs.toFixed(0)} ms. Data: Bandai Namco Research Motion Dataset (CC BY-NC 4.0).`);
  window.mosig = { app, scene, frameTimes, timings: app.timings, runLeaveOneOut };
  document.body.dataset.state = 'ready';
  // The table's workers start, and get the grid, while the page is idle (rAF keeps the page from
  // idling for long, hence the timeout).
  if (window.requestIdleCallback) requestIdleCallback(prepareTable, { timeout: 1000 });
  else setTimeout(prepareTable, 500);
}

main().catch((e) => {
  document.body.dataset.state = 'failed';
  errors.add(e, 'page');
  console.error(e);
});

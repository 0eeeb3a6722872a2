// Your data panel: files dropped as a data set of the user's own, labelled through a pattern on
// their names, by hand or from a labels file (CSV or TSV: file, person, action, take), and a model
// of their own; back to the default data.

import { $ } from '../app/dom.js';
import { showGrid } from '../app/grid.js';
import { buildModel } from '../app/model.js';
import { fillTable } from '../plots.js';
import { page } from '../app/state.js';
import { errors, guarded, status } from '../app/status.js';

const ownFiles = () => page.files.filter((f) => f && f.grid === 'own');

/** The labels the table edits and a labels file holds, after its `file` column. */
const FIELDS = ['person', 'action', 'take'];

/** Returns why the user's files cannot form a model yet ('' when they can). */
function buildProblem(own) {
  const usable = own.filter((f) => f.cycles > 0);
  if (usable.length === 0) return 'no files of your own yet: drop a folder as "a drop is a data set of my own"';
  const unlabelled = usable.filter((f) => !f.labels?.person || !f.labels?.action);
  if (unlabelled.length) {
    return `${unlabelled.length} file(s) without a person or an action: ${unlabelled.slice(0, 3).map((f) => f.name).join(', ')}`;
  }
  const people = [...new Set(usable.map((f) => f.labels.person))];
  const actions = [...new Set(usable.map((f) => f.labels.action))];
  if (people.length < 2 || actions.length < 2) {
    return `a model needs at least 2 people × 2 actions; the labels give ${people.length} × ${actions.length}`;
  }
  const missing = people.flatMap((p) => actions
    .filter((a) => !usable.some((f) => f.labels.person === p && f.labels.action === a))
    .map((a) => `${p}/${a}`));
  if (missing.length) {
    return `every person needs every action; missing: ${missing.slice(0, 6).join(', ')}${missing.length > 6 ? ', …' : ''}`;
  }
  return '';
}

/** Returns the note beside the Build button, added on first use. */
function buildNote() {
  let note = document.getElementById('build-own-why');
  if (!note) {
    note = document.createElement('span');
    note.id = 'build-own-why';
    note.className = 'why';
    note.setAttribute('role', 'note');
    $('build-own').after(note);
  }
  return note;
}

/** Enables the Build button when the files can form a model, else disables it with the reason. */
function updateBuild() {
  const why = buildProblem(ownFiles());
  $('build-own').disabled = why !== '';
  buildNote().textContent = why;
}

/** Splits a CSV line (values may be "quoted", "" a quote) or a TSV line into trimmed values. */
function splitLine(line, tab) {
  if (tab) return line.split('\t').map((v) => v.trim());
  const out = [];
  let value = '';
  let quoted = false;
  for (let i = 0; i < line.length; i++) {
    const c = line[i];
    if (quoted && c === '"' && line[i + 1] === '"') { value += '"'; i++; }
    else if (c === '"' && (quoted || value.trim() === '')) { quoted = !quoted; if (quoted) value = ''; }
    else if (c === ',' && !quoted) { out.push(value.trim()); value = ''; }
    else value += c;
  }
  out.push(value.trim());
  return out;
}

/**
 * Reads a labels file: a header naming a `file` column and label columns, then one line per file
 * (`#` lines and empty lines skipped). Returns `Map(file name → labels)`; throws naming the line.
 */
export function parseLabelsFile(text) {
  const lines = text.replace(/^\uFEFF/, '').split(/\r?\n/)
    .map((l, i) => [i + 1, l]).filter(([, l]) => l.trim() !== '' && !l.trim().startsWith('#'));
  if (lines.length === 0) throw { line: 1, problem: 'no header line (e.g. file,person,action,take)' };
  const [at, header] = lines[0];
  const tab = header.includes('\t');
  const names = splitLine(header, tab);
  const fileCol = names.findIndex((n) => n.toLowerCase() === 'file');
  if (fileCol < 0) throw { line: at, problem: `the header names no 'file' column (found: ${names.join(', ')})` };
  const out = new Map();
  for (const [n, line] of lines.slice(1)) {
    const values = splitLine(line, tab);
    if (values.length !== names.length) throw { line: n, problem: `${values.length} values for ${names.length} columns (${names.join(', ')})` };
    const file = values[fileCol].split(/[\\/]/).pop();
    if (out.has(file)) throw { line: n, problem: `file '${file}' is listed twice` };
    const labels = {};
    names.forEach((name, k) => { if (k !== fileCol && values[k] !== '') labels[name] = values[k]; });
    out.set(file, labels);
  }
  return out;
}

/** Returns the user's files and labels as a TSV labels file. */
export function labelsFile(own) {
  const clean = (v) => String(v ?? '').replace(/[\t\r\n]/g, ' ');
  const rows = own.map((f) => [f.name.split(/[\\/]/).pop(), ...FIELDS.map((k) => f.labels?.[k])].map(clean).join('\t'));
  return `${['file', ...FIELDS].join('\t')}\n${rows.map((r) => `${r}\n`).join('')}`;
}

/** Applies a labels file's text to the user's files (by name, with or without `.bvh`). */
function importLabels(text, fileName) {
  errors.clear('labels file');
  const table = guarded(fileName, () => parseLabelsFile(text), 'labels file');
  if (!table) return;
  const stem = (n) => n.replace(/\.[^.]*$/, '');
  const byStem = new Map([...table].map(([k, v]) => [stem(k), v]));
  let applied = 0;
  for (const f of ownFiles()) {
    const base = f.name.split(/[\\/]/).pop();
    const labels = table.get(base) ?? byStem.get(stem(base));
    if (!labels) {
      errors.add({ file: f.name, problem: `not listed in ${fileName}` }, '', 'labels file');
      continue;
    }
    f.labels = { ...(f.labels || {}), ...labels };
    guarded(f.name, () => page.ws.setLabels(f.index, f.labels), 'labels file');
    applied++;
  }
  status(`Labels of ${applied} file(s) read from ${fileName}.`);
  refresh();
}

/** Adds the labels-file controls beside the panel's buttons. */
function addControls() {
  const exportButton = document.createElement('button');
  exportButton.id = 'export-labels';
  exportButton.type = 'button';
  exportButton.textContent = 'Export labels file';
  const importLabel = document.createElement('label');
  importLabel.textContent = 'Import labels file ';
  const input = document.createElement('input');
  input.id = 'import-labels';
  input.type = 'file';
  input.accept = '.csv,.tsv,.txt';
  importLabel.append(input);
  $('back-default').after(exportButton, importLabel);
  exportButton.addEventListener('click', () => {
    const url = URL.createObjectURL(new Blob([labelsFile(ownFiles())], { type: 'text/tab-separated-values' }));
    const a = document.createElement('a');
    a.href = url;
    a.download = 'labels.tsv';
    a.click();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  });
  input.addEventListener('change', async () => {
    const file = input.files?.[0];
    if (file) importLabels(await file.text(), file.name);
    input.value = '';
  });
}

/**
 * Wires the pattern and the two grid buttons; `ctx.rebuild()` rebuilds the model,
 * `ctx.refreshChoices()` refills every panel's choices and `ctx.frameAll()` frames the grid.
 */
export function init(ctx) {
  addControls();
  $('apply-pattern').addEventListener('click', () => guarded('pattern', () => {
    errors.clear('pattern');
    const own = ownFiles();
    const misses = page.ws.applyPattern($('pattern').value, Uint32Array.from(own.map((f) => f.index)));
    own.forEach((f, k) => {
      f.labels = page.ws.fileInfo(f.index).labels;
      if (misses[k]) errors.add({ file: f.name, problem: misses[k] }, '', 'pattern');
    });
    refresh();
  }));
  $('build-own').addEventListener('click', () => {
    errors.clear('your data');
    const previous = page.grid;
    page.grid = 'own';
    let model;
    try {
      model = buildModel();
    } catch (e) {
      page.grid = previous;
      errors.add(e, 'your data', 'your data');
      status(`Model of your data not built: ${e.problem || e.message || String(e)}`);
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
  });
  $('back-default').addEventListener('click', () => {
    errors.clear('your data');
    page.grid = 'default';
    ctx.rebuild();
    ctx.refreshChoices();
    showGrid();
    ctx.frameAll();
  });
  updateBuild();
}

/** Lists the user's own files with their labels as editable fields. */
export function refresh() {
  const own = ownFiles();
  const table = $('data-table');
  fillTable(table, ['file', ...FIELDS, 'cycles'], own.map((f) => [f.name, '', '', '', f.cycles]));
  own.forEach((f, i) => FIELDS.forEach((field, k) => {
    const input = document.createElement('input');
    input.value = f.labels?.[field] ?? '';
    input.setAttribute('aria-label', `${field} of ${f.name}`);
    input.addEventListener('change', () => guarded(f.name, () => {
      f.labels = { ...(f.labels || {}), [field]: input.value };
      page.ws.setLabels(f.index, f.labels);
      updateBuild();
    }));
    table.tBodies[0].rows[i].cells[k + 1].replaceChildren(input);
  }));
  updateBuild();
}

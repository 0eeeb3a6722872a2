// New person panel: a held-out person (the model rebuilt without them) or a dropped walk, the
// observed action(s) → every action synthesized, drawn next to the recorded ones and compared.
// An identity slider sets how much of the person's own deviation the synthesis keeps, next to the
// error/identity curve measured on the model's people.

import { runInBackground } from '../app/background.js';
import { $ } from '../app/dom.js';
import { COLORS, showExtraRows } from '../app/grid.js';
import { buildModel, modelFiles, recordingsOf, replaceMotions } from '../app/model.js';
import { addDownload, fileSafe, fillResults, verdictCell } from '../app/results.js';
import { page, saveUrl, selectionName } from '../app/state.js';
import { guarded, status } from '../app/status.js';
import { timings } from '../app/timings.js';
import { scatterPlot } from '../plots.js';

/** The selection of each option of the held-out select, in order (null: none). */
let choices = [];

/** The identity the slider set for the current selection, or null for the selection's default. */
let identity = null;

/** Makes an element with attributes and children. */
function make(tag, attrs = {}, ...children) {
  const node = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, v);
  node.append(...children);
  return node;
}

/** Adds the identity control, its curve and the observed action's line above the results table (once). */
function addControls() {
  if ($('identity-control')) return;
  const slider = make('input', { id: 'identity', type: 'range', min: '0', max: '1', step: '0.05', value: '0' });
  const control = make('div', { id: 'identity-control', class: 'identity-control', hidden: '' },
    make('label', { title: '0 keeps the synthesis closest on average to real recordings; 1 keeps all of the person\'s own deviation from the mean (the additive offset)' },
      'How much of you: lowest error ', slider, ' additive '),
    make('output', { id: 'identity-value', for: 'identity' }),
    make('p', { id: 'identity-default', class: 'hint' }),
    document.createElementNS('http://www.w3.org/2000/svg', 'svg'));
  control.querySelector('svg').id = 'identity-curve';
  control.querySelector('svg').classList.add('plot', 'identity-curve');
  slider.addEventListener('input', () => {
    identity = Number(slider.value);
    guarded('new person', run);
  });
  const table = $('person-table');
  table.before(control, make('p', { id: 'person-observed' }));
}

/** Wires the held-out select and the identity slider. */
export function init() {
  addControls();
  const select = $('held-out');
  select.addEventListener('change', () => {
    page.selected = choices[select.selectedIndex] ?? null;
    identity = null;
    saveUrl();
    guarded('new person', run);
  });
}

/** Refills the held-out people (the grid's, then the dropped walks) and the observed actions. */
export function refresh() {
  refreshPeople();
  refreshObserved();
}

function refreshPeople() {
  const select = $('held-out');
  const { selected } = page;
  choices = [null, ...page.people.map((name) => ({ kind: 'dataset', name })), ...page.walks.map((w) => ({ kind: 'dropped', walk: w.id }))];
  select.replaceChildren(...choices.map((c) => {
    const text = c === null ? '(none)' : c.kind === 'dataset' ? c.name : `${selectionName(c)} (dropped)`;
    return new Option(text, c === null ? '' : text, false, same(c, selected));
  }));
}

const same = (a, b) => (a === null || b === null ? a === b
  : a.kind === b.kind && (a.kind === 'dataset' ? a.name === b.name : a.walk === b.walk));

function refreshObserved() {
  const box = $('observed');
  const legend = box.querySelector('legend');
  box.replaceChildren(legend);
  for (const a of page.actions) {
    const label = document.createElement('label');
    const input = document.createElement('input');
    input.type = 'checkbox';
    input.value = a;
    input.checked = page.observed.includes(a);
    input.addEventListener('change', () => {
      page.observed = [...box.querySelectorAll('input:checked')].map((i) => i.value);
      saveUrl();
      guarded('new person', run);
    });
    label.append(input, document.createTextNode(` ${a}`));
    box.append(label);
  }
}

/** Returns whether synthesis uses the mirror prior: the option, never with the paper's plain method. */
const mirrorPrior = () => page.mirror && page.method !== 'plain';

/** The selection `identity` was set for. */
let identityOf = null;

/**
 * The style of the grid a dropped walk's files were recorded as (their names' `person` label,
 * when all agree and the grid has that person), else null: its recordings are the walk's own too.
 */
function styleOf(selected) {
  if (selected.kind !== 'dropped') return null;
  const styles = new Set(page.walks[selected.walk].files.map((i) => page.files[i].recordedAs ?? null));
  const [style] = styles;
  return styles.size === 1 && style && page.people.includes(style) ? style : null;
}

/**
 * The person's own recordings: a dataset person's, or a dropped walk's files and, when they are of
 * a style of the grid, that style's recordings of the actions the walk has not.
 */
function ownRecordings(selected, style) {
  const mine = recordingsOf(selected);
  if (!style) return mine;
  const have = new Set(mine.map((f) => f.labels.action));
  return [...mine, ...recordingsOf({ kind: 'dataset', name: style }).filter((f) => !have.has(f.labels.action))];
}

/** A recording's name for a verdict: its person (a dropped walk's name) and action. */
const nameOf = (f) => (f.walk !== null && f.walk !== undefined ? page.walks[f.walk].name : f.labels.person);

/**
 * Nearest real motion of synthesized motion `id` among `candidates` (file indices) and among those
 * of its `action`: right when it is one of the person's own recordings `mine` (and that action).
 */
function nearestVerdicts(id, action, mine, candidates) {
  const own = new Set(mine.map((f) => f.index));
  const all = page.files[page.ws.nearest(id, Uint32Array.from(candidates)).file];
  const sameAction = candidates.filter((i) => page.files[i].labels.action === action);
  const inAction = page.files[page.ws.nearest(id, Uint32Array.from(sameAction)).file];
  return [
    verdictCell(own.has(all.index) && all.labels.action === action, `${nameOf(all)} ${all.labels.action}`),
    verdictCell(own.has(inAction.index), nameOf(inAction)),
  ];
}

/** The curve of each grid (by its files and labels): `{ choice }` once measured, `{ error }` if it failed, else pending. */
const curves = new Map();

/**
 * Returns the identity curve of the current grid's people (see Evaluation.identityStep), or null
 * while a worker measures it; `then` runs once it is known.
 */
function gridCurve(then) {
  const files = modelFiles({ takes: true });
  const key = JSON.stringify(files.map((i) => [i, page.files[i].labels]));
  const known = curves.get(key);
  if (known) return known.choice ?? null;
  const entry = {};
  curves.set(key, entry);
  // Measured in the background: paused while a large file is read.
  runInBackground((finished) => {
    const t0 = performance.now();
    const worker = new Worker(new URL('../identity-worker.js', import.meta.url), { type: 'module' });
    /** Resolves the pending pause, once the worker has paused (or finished). */
    let pausing = null;
    const done = () => {
      finished();
      worker.terminate();
      pausing?.();
      pausing = null;
    };
    worker.onmessage = ({ data }) => {
      if (data.paused) {
        pausing?.();
        pausing = null;
        return;
      }
      done();
      Object.assign(entry, data);
      timings.identityCurveMs = performance.now() - t0;
      if (data.error) status(`identity curve: ${data.error}`);
      else then();
    };
    // The snapshot after the synthesized row is shown: the drop's row does not wait for it.
    setTimeout(() => {
      try {
        const snapshot = page.ws.leaveOneOutSnapshot(Uint32Array.from(files));
        worker.postMessage({ snapshot }, [snapshot.buffer]);
      } catch (e) {
        done();
        entry.error = e?.message ?? String(e);
        status(`identity curve: ${entry.error}`);
      }
    }, 0);
    return {
      pause: () => new Promise((resolve) => {
        pausing = resolve;
        worker.postMessage({ pause: true });
      }),
      resume: () => worker.postMessage({ resume: true }),
    };
  });
  return null;
}

/**
 * The identity control for a selection: its default (a dropped file's: the one chosen on the
 * grid's people, 0 until a worker has measured it; a held-out style's: 0, the error optimum) and
 * the curve, null while pending.
 */
function identityDefault(dropped) {
  const choice = gridCurve(() => {
    // Whoever is selected by then is shown again, with the curve (and a dropped file's default).
    if (page.selected) guarded('new person', run);
  });
  if (!dropped) return { value: 0, why: 'default 0 for a held-out style: the lowest error', choice };
  if (!choice) return { value: 0, why: "measuring the error/identity curve on the model's people for a dropped file's default…", choice, pending: true };
  return {
    value: choice.chosen,
    why: `default ${choice.chosen.toFixed(2)} for a dropped file: the most identity within +${choice.slackCm} cm of the lowest error, measured on the model's people`,
    choice,
  };
}

/** Shows the slider at `value`, its default and the curve (the current setting highlighted). */
function showIdentity(value, def) {
  $('identity-control').hidden = false;
  $('identity').value = String(value);
  $('identity-value').textContent = `${value.toFixed(2)}${value === def.value && !def.pending ? ' (default)' : ''}`;
  $('identity-default').textContent = def.why;
  $('identity-curve').style.display = def.choice ? '' : 'none';
  if (!def.choice) return;
  const points = def.choice.curve.map((p) => ({
    x: p.mpjpe_cm, y: p.nn_pct, label: p.identity.toFixed(1),
    highlight: Math.abs(p.identity - value) < 1e-9,
  }));
  scatterPlot($('identity-curve'), points, 'Identity: error against who you stay',
    { xTitle: 'MPJPE of the other actions, cm', yTitle: 'nearest is own recording, %' });
}

function clear() {
  addControls();
  page.extraRows = [];
  showExtraRows();
  $('person-table').replaceChildren();
  $('person-observed').textContent = '';
  $('identity-control').hidden = true;
}

/** Synthesizes the selected person's actions and shows them (nothing selected: clears the rows). */
export function run() {
  const { selected } = page;
  const table = $('person-table');
  if (!selected) {
    clear();
    return;
  }
  addControls();
  if (!same(identityOf, selected)) {
    identity = null;
    identityOf = selected;
  }
  const name = selectionName(selected);
  const dropped = selected.kind === 'dropped';
  // A dropped walk of a grid style is new to the model as a held-out style is: the model leaves that style out.
  const style = styleOf(selected);
  const leftOut = dropped ? style : name;
  const t0 = performance.now();
  const model = leftOut === null ? buildModel() : buildModel({ person: leftOut });
  const mine = ownRecordings(selected, style);
  const observed = recordingsOf(selected).filter((f) => page.observed.includes(f.labels.action));
  if (observed.length === 0) {
    clear();
    status(`${name}: no observed action; tick one that ${name} has recorded`);
    return;
  }
  const def = identityDefault(dropped);
  const value = identity ?? def.value;
  const result = page.ws.synthesizePerson(Uint32Array.from(observed.map((f) => f.index)), mirrorPrior(), value);
  replaceMotions('person', result.motions.map((m) => m.id));
  timings.newPersonMs = performance.now() - t0;
  const candidates = [...modelFiles(leftOut === null ? {} : { person: leftOut }), ...mine.map((f) => f.index)];
  const rows = [];
  const synthRow = { label: `${name}: synthesized`, color: COLORS.synth, motions: [] };
  const realRow = { label: `${name}: recorded`, color: COLORS.real, motions: [] };
  const reconstructions = [];
  result.motions.forEach((m) => {
    const seen = observed.find((f) => f.labels.action === m.action);
    const real = seen ?? mine.find((f) => f.labels.action === m.action && f.primary);
    synthRow.motions.push({ action: m.action, id: m.id, color: seen ? COLORS.observed : m.mirrored ? COLORS.mirrored : COLORS.synth });
    if (real) realRow.motions.push({ action: m.action, file: real.index });
    const metrics = real ? page.ws.compare(m.id, real.index) : null;
    if (seen) reconstructions.push(`${m.action}: recorded vs reconstructed ${metrics.mpjpe.toFixed(1)} cm MPJPE`);
    const verdicts = real ? nearestVerdicts(m.id, m.action, mine, candidates) : ['no recording', 'no recording'];
    const how = seen ? 'observed' : m.mirrored ? 'mirrored' : 'synthesized';
    rows.push([m.action, how, metrics ? metrics.mpjpe : NaN,
      metrics ? metrics.rootVelocity : NaN, metrics ? metrics.duration : NaN, ...verdicts, '']);
  });
  fillResults(table, ['action', '', 'MPJPE cm', 'root vel. err cm/s', 'duration err s', 'nearest of all real', 'nearest in action', 'download'], rows);
  result.motions.forEach((m, i) => addDownload(table.tBodies[0].rows[i].cells[7], m.id, `synthesized_${m.action}_${fileSafe(name)}.bvh`));
  page.extraRows = [synthRow, realRow];
  showExtraRows();
  showIdentity(value, def);
  $('person-observed').textContent = `Observed, shown as recorded and as the model reconstructs it: ${reconstructions.join('; ')}.`;
  const own = style ? `, compared with the ${style} recordings as their own (${style} left out of the model)` : '';
  status(`${name}: signature from ${observed.map((f) => f.labels.action).join(' + ')} (${model.people.length} training people), identity ${value.toFixed(2)}${own}, ${timings.newPersonMs.toFixed(0)} ms`);
}

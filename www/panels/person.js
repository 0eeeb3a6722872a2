// New person panel: a held-out person (the model rebuilt without them) or a dropped walk, the
// observed action(s) → every action synthesized, drawn next to the recorded ones and compared.

import { $ } from '../app/dom.js';
import { COLORS, showExtraRows } from '../app/grid.js';
import { buildModel, modelFiles, recordingsOf, replaceMotions } from '../app/model.js';
import { addDownload, fileSafe, fillResults, verdictCell } from '../app/results.js';
import { page, saveUrl, selectionName } from '../app/state.js';
import { guarded, status } from '../app/status.js';
import { timings } from '../app/timings.js';

/** The selection of each option of the held-out select, in order (null: none). */
let choices = [];

/** Wires the held-out select. */
export function init() {
  const select = $('held-out');
  select.addEventListener('change', () => {
    page.selected = choices[select.selectedIndex] ?? null;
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
    verdictCell(own.has(all.index) && all.labels.action === action, `${all.labels.person} ${all.labels.action}`),
    verdictCell(own.has(inAction.index), inAction.labels.person),
  ];
}

/** Synthesizes the selected person's actions and shows them (nothing selected: clears the rows). */
export function run() {
  const { selected } = page;
  const table = $('person-table');
  if (!selected) {
    page.extraRows = [];
    showExtraRows();
    table.replaceChildren();
    return;
  }
  const name = selectionName(selected);
  const dropped = selected.kind === 'dropped';
  const t0 = performance.now();
  const model = dropped ? buildModel() : buildModel({ person: name });
  const mine = recordingsOf(selected);
  const observed = mine.filter((f) => page.observed.includes(f.labels.action));
  const usable = observed;
  if (usable.length === 0) {
    page.extraRows = [];
    showExtraRows();
    table.replaceChildren();
    status(`${name}: no observed action; tick one that ${name} has recorded`);
    return;
  }
  const result = page.ws.synthesizePerson(Uint32Array.from(usable.map((f) => f.index)), mirrorPrior());
  replaceMotions('person', result.motions.map((m) => m.id));
  timings.newPersonMs = performance.now() - t0;
  const candidates = [...modelFiles(dropped ? {} : { person: name }), ...mine.map((f) => f.index)];
  const rows = [];
  const synthRow = { label: `${name}: synthesized`, color: COLORS.synth, motions: [] };
  const realRow = { label: `${name}: recorded`, color: COLORS.real, motions: [] };
  result.motions.forEach((m) => {
    const real = mine.find((f) => f.labels.action === m.action && f.primary);
    const isObserved = usable.some((f) => f.labels.action === m.action);
    synthRow.motions.push({ action: m.action, id: m.id, color: isObserved ? COLORS.observed : m.mirrored ? COLORS.mirrored : COLORS.synth });
    if (real) realRow.motions.push({ action: m.action, file: real.index });
    const metrics = real ? page.ws.compare(m.id, real.index) : null;
    const verdicts = real || !dropped ? nearestVerdicts(m.id, m.action, mine, candidates) : ['', ''];
    const how = isObserved ? 'observed' : m.mirrored ? 'mirrored' : 'synthesized';
    rows.push([m.action, how, metrics ? metrics.mpjpe : NaN,
      metrics ? metrics.rootVelocity : NaN, metrics ? metrics.duration : NaN, ...verdicts, '']);
  });
  fillResults(table, ['action', '', 'MPJPE cm', 'root vel. err cm/s', 'duration err s', 'nearest of all real', 'nearest in action', 'download'], rows);
  result.motions.forEach((m, i) => addDownload(table.tBodies[0].rows[i].cells[7], m.id, `synthesized_${m.action}_${fileSafe(name)}.bvh`));
  page.extraRows = [synthRow, realRow];
  showExtraRows();
  status(`${name}: signature from ${usable.map((f) => f.labels.action).join(' + ')} (${model.people.length} training people), ${timings.newPersonMs.toFixed(0)} ms`);
}

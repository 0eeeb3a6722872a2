// Files dropped as new people: loose files dropped together are one new person (files in folders:
// one per top folder); the drop says so under the status line, lists each file's action (the kind
// the engine saw, or the name's) with a select to override it, and offers to split the person into
// one per file. Either change re-synthesizes.

import { $ } from './dom.js';
import { buildModel } from './model.js';
import { page } from './state.js';
import { guarded } from './status.js';
import { primaryTakes } from './takes.js';

const withoutBvh = (name) => name.replace(/\.bvh$/i, '');
const baseName = (name) => withoutBvh(name.split('/').pop());

/**
 * The action of a dropped file: a name that says the action wins (the visitor's word), then the
 * kind the engine saw in the motion, then recognition.
 */
function actionOf(f) {
  if (f.labels && page.actions.includes(f.labels.action)) return f.labels.action;
  if (f.kind && page.actions.includes(f.kind)) return f.kind;
  buildModel();
  return page.ws.recognize(f.index).action;
}

/** A walk's name not yet taken: `new person N`. */
function freshName() {
  const taken = new Set(page.walks.map((w) => w.name));
  let n = 1;
  while (taken.has(`new person ${n}`)) n++;
  return `new person ${n}`;
}

/** Adds a walk named `name` to the page and returns it. */
function newWalk(name) {
  const walk = { id: page.walks.length, name, files: [] };
  page.walks.push(walk);
  return walk;
}

/** Puts file `f` in `walk` under `action`; the engine's labels follow. */
function assign(f, walk, action) {
  f.labels = { ...(f.labels || {}), action, person: walk.name };
  page.ws.setLabels(f.index, f.labels);
  f.walk = walk.id;
  if (!walk.files.includes(f.index)) walk.files.push(f.index);
}

/** Marks each action's lowest take of `walk` as the walk's recording of it. */
function choosePrimaries(walk) {
  const own = walk.files.map((i) => page.files[i]);
  const primary = primaryTakes(own, (f) => f.labels);
  for (const f of own) f.primary = primary.has(f);
}

/**
 * Makes the walks of `files` (accepted page files) dropped as new people: the loose files together
 * are one (named after the file when alone, else `new person N`), files in folders one per top
 * folder. Returns the walks, in drop order; a recognition that fails leaves no walk behind.
 */
export function addWalks(files) {
  const actions = files.map(actionOf);
  const loose = files.filter((f) => !f.name.includes('/'));
  const looseName = loose.length === 1 ? withoutBvh(loose[0].name) : freshName();
  const walks = new Map();
  files.forEach((f, k) => {
    const name = f.name.includes('/') ? f.name.split('/')[0] : looseName;
    if (!walks.has(name)) walks.set(name, newWalk(name));
    f.recordedAs = f.labels?.person ?? null;
    assign(f, walks.get(name), actions[k]);
  });
  for (const walk of walks.values()) choosePrimaries(walk);
  page.drop = { files: files.map((f) => f.index), split: false };
  return [...walks.values()];
}

/** The observed actions of the selected walk: every action it has a recording of. */
function observeWalk(walk) {
  page.selected = { kind: 'dropped', walk: walk.id };
  page.observed = [...new Set(walk.files.map((i) => page.files[i].labels.action))];
}

/** Splits the last drop's walks into one new person per file (each keeps its action). */
function split() {
  const files = page.drop.files.map((i) => page.files[i]);
  const seen = new Set();
  for (const f of files) {
    const walk = page.walks[f.walk];
    if (!seen.has(walk.id)) {
      // Each walk keeps its first file; the others leave it.
      seen.add(walk.id);
      walk.files = [f.index];
      continue;
    }
    assign(f, newWalk(baseName(f.name)), f.labels.action);
  }
  for (const f of files) choosePrimaries(page.walks[f.walk]);
  page.drop.split = true;
  observeWalk(page.walks[files[0].walk]);
}

/** Sets the action of dropped file `f` (the visitor's override of its kind). */
function setAction(f, action) {
  const walk = page.walks[f.walk];
  assign(f, walk, action);
  choosePrimaries(walk);
  observeWalk(walk);
}

/** The element under the status line that shows the last drop of new people (made once). */
function box() {
  let el = $('drop-walk');
  if (!el) {
    el = document.createElement('div');
    el.id = 'drop-walk';
    el.setAttribute('role', 'status');
    $('status').after(el);
  }
  return el;
}

/** What the engine saw in file `f`: its kind and how sure. */
const detected = (f) => (f.kind ? `detected ${f.kind}, ${Math.round(100 * f.kindConfidence)} % sure` : 'kind not detected');

/**
 * Shows the last drop of new people (page.drop): how many people its files made, each file's
 * action with a select to override it, and the split button. `rerun()` re-synthesizes after a
 * change (the panels' refresh and the New person run). Hidden when there is none.
 */
export function showDrop(rerun) {
  const el = box();
  const { drop } = page;
  el.hidden = !drop;
  if (!drop) {
    el.replaceChildren();
    return;
  }
  const files = drop.files.map((i) => page.files[i]);
  const walks = [...new Set(files.map((f) => f.walk))].map((id) => page.walks[id]);
  const count = `${files.length} file${files.length === 1 ? '' : 's'}`;
  const people = walks.length === 1 ? 'one new person' : `${walks.length} new people`;
  const summary = document.createElement('p');
  summary.id = 'drop-walk-summary';
  summary.textContent = `${count} → ${people}: ${walks.map((w) => `${walks.length > 1 ? `${w.name}: ` : ''}${w.files.map((i) => page.files[i].labels.action).join(', ')}`).join('; ')}`;
  const list = document.createElement('ul');
  for (const f of files) {
    const select = document.createElement('select');
    select.setAttribute('aria-label', `action of ${f.name}`);
    select.dataset.file = f.name;
    const actions = page.actions.includes(f.labels.action) ? page.actions : [...page.actions, f.labels.action];
    select.replaceChildren(...actions.map((a) => new Option(a, a, false, a === f.labels.action)));
    select.addEventListener('change', () => guarded(f.name, () => {
      setAction(f, select.value);
      rerun();
    }));
    const item = document.createElement('li');
    item.append(`${f.name} as `, select, ` (${detected(f)})`);
    list.append(item);
  }
  el.replaceChildren(summary, list);
  const separable = files.some((f) => page.walks[f.walk].files.length > 1);
  if (separable) {
    const button = document.createElement('button');
    button.type = 'button';
    button.id = 'split-drop';
    button.textContent = `Split into ${files.length} people, one per file`;
    button.addEventListener('click', () => guarded('split', () => {
      split();
      rerun();
    }));
    el.append(button);
  }
}

// Files dropped or picked: added to the workspace, labelled, and handed to the panel the drop's
// role names (a new person, a motion to recognize, a new action, a data set of the user's own).
// A drop that adds nothing leaves the page as it was.

import { wireDropZone } from '../drop.js';
import { $ } from './dom.js';
import { buildModel } from './model.js';
import { page } from './state.js';
import { errors, guarded, status } from './status.js';
import { primaryTakes } from './takes.js';

const withoutBvh = (name) => name.replace(/\.bvh$/i, '');

/** One accepted file as the drop reports it: its kind (how sure) and its cycles. */
const describe = (f) => {
  const kind = f.kind ? `${f.kind} (${Math.round(100 * f.kindConfidence)} % sure)` : 'locomotion';
  const tilt = f.floorTiltDegrees >= 1 ? `, floor tilted ${f.floorTiltDegrees.toFixed(1)}°` : '';
  return `${f.name}: ${kind}, ${f.cycles} cycle${f.cycles === 1 ? '' : 's'}${tilt}`;
};

/** Wires the drop zone and the file pickers; `ctx` is the panels' (app/panels.js). */
export function wireDrops(ctx) {
  wireDropZone($('drop-zone'), [$('pick-files'), $('pick-folder')], (files) => guarded('drop', () => onDrop(ctx, files)));
}

/** Adds the .bvh files of `files` (`[{ name, bytes }]`) as `role`; returns their page files. */
function addFiles(files, role) {
  const added = [];
  for (const { name, bytes } of files) {
    if (!/\.bvh$/i.test(name)) {
      errors.add({ file: name, problem: 'not a .bvh file; skipped' });
      continue;
    }
    const info = guarded(name, () => page.ws.addFile(name, bytes));
    if (!info) continue;
    info.grid = role === 'dataset' ? 'own' : 'extra';
    // Labels from the name when it follows the pattern (the default data's, unless changed).
    page.ws.applyPattern($('pattern').value, Uint32Array.of(info.index));
    info.labels = page.ws.fileInfo(info.index).labels;
    // Every file of a data set of one's own is in its model; dropped walks get theirs below.
    info.primary = role === 'dataset';
    info.walk = null;
    page.files[info.index] = info;
    added.push(info);
  }
  return added;
}

/**
 * Makes walks of files dropped as new people: one per top folder (one per file when several files
 * come without a folder; the file's name when alone), named so. Actions come from the names when
 * the pattern fits, else by recognition; each action's lowest take is the walk's recording of it.
 */
function addWalks(files, count) {
  const nameOf = (f) => withoutBvh(count > 1 ? f.name.split('/')[0] : f.name);
  // Every action first: a recognition that fails leaves no walk behind. A name that says the
  // action wins (the visitor's word), then the kind the engine saw in the motion, then recognition.
  const actions = files.map((f) => {
    if (f.labels && page.actions.includes(f.labels.action)) return f.labels.action;
    if (f.kind && page.actions.includes(f.kind)) return f.kind;
    buildModel();
    return page.ws.recognize(f.index).action;
  });
  const walks = new Map();
  files.forEach((f, k) => {
    const name = nameOf(f);
    if (!walks.has(name)) {
      walks.set(name, { id: page.walks.length, name, files: [] });
      page.walks.push(walks.get(name));
    }
    const walk = walks.get(name);
    f.recordedAs = f.labels?.person ?? null;
    f.labels = { ...(f.labels || {}), action: actions[k], person: walk.name };
    page.ws.setLabels(f.index, f.labels);
    f.walk = walk.id;
    walk.files.push(f.index);
  });
  for (const walk of walks.values()) {
    const own = walk.files.map((i) => page.files[i]);
    const primary = primaryTakes(own, (f) => f.labels);
    for (const f of own) f.primary = primary.has(f);
  }
  return [...walks.values()];
}

function onDrop(ctx, files) {
  errors.clear();
  const role = $('drop-role').value;
  const added = addFiles(files, role);
  if (added.length === 0) {
    status(files.length ? 'Nothing was added; the earlier state is unchanged.' : '');
    return;
  }
  for (const f of added) {
    if (f.cycles > 0) continue;
    const why = f.cycleError || 'no complete motion cycle found';
    errors.add({ file: f.name, problem: f.notLocomotion ? `refused, not a walk or run: ${why}` : why });
  }
  const good = added.filter((f) => f.cycles > 0);
  if (good.length === 0) return;
  status(good.map(describe).join('; '));
  const { panels } = ctx;
  if (role === 'person') {
    const [walk] = addWalks(good, files.length);
    page.selected = { kind: 'dropped', walk: walk.id };
    page.observed = [...new Set(good.map((f) => f.labels.action))];
    panels.person.refresh();
    ctx.selectTab('person');
    guarded(walk.name, panels.person.run);
  } else if (role === 'recognize') {
    panels.recognize.refresh(good[good.length - 1].index);
    ctx.selectTab('recognize');
    guarded(good[0].name, panels.recognize.run);
  } else if (role === 'action') {
    // The performer comes from the name when it follows the pattern, else by recognition.
    const label = withoutBvh(good[0].name);
    buildModel();
    for (const f of good) {
      if (!f.labels || !page.people.includes(f.labels.person)) {
        f.labels = { ...(f.labels || {}), person: page.ws.recognize(f.index).person };
      }
      f.labels = { ...f.labels, action: label };
      page.ws.setLabels(f.index, f.labels);
    }
    ctx.selectTab('action');
    panels.action.showNewAction({ label, column: page.actions.length, files: good });
  } else {
    panels.data.refresh();
    ctx.selectTab('data');
    status(`${good.length} files of your own added; check their labels, then "Build model from these files"`);
  }
}

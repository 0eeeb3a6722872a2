// Files dropped or picked: added to the workspace, labelled, and handed to the panel the drop's
// role names (a new person, a motion to recognize, a new action, a data set of the user's own).
// A drop that adds nothing leaves the page as it was.

import { wireDropZone } from '../drop.js';
import { $, nextTask } from './dom.js';
import { buildModel } from './model.js';
import { page } from './state.js';
import { dropProgress, errors, guarded, status } from './status.js';
import { addWalks, showDrop } from './dropwalks.js';

const withoutBvh = (name) => name.replace(/\.bvh$/i, '');

/** One accepted file as the drop reports it: its kind (how sure) and its cycles. */
const describe = (f) => {
  const kind = f.kind ? `${f.kind} (${Math.round(100 * f.kindConfidence)} % sure)` : 'locomotion';
  const tilt = f.floorTiltDegrees >= 1 ? `, floor tilted ${f.floorTiltDegrees.toFixed(1)}°` : '';
  return `${f.name}: ${kind}, ${f.cycles} cycle${f.cycles === 1 ? '' : 's'}${tilt}`;
};

/** Wires the drop zone and the file pickers; `ctx` is the panels' (app/panels.js). */
export function wireDrops(ctx) {
  wireDropZone($('drop-zone'), [$('pick-files'), $('pick-folder')], (files) => onDrop(ctx, files).catch((e) => errors.add(e, 'drop')));
}

/** Milliseconds of adding files between two yields to the browser (which draws and paints meanwhile). */
const SLICE_MS = 40;

/**
 * Adds the .bvh files of `files` (`[{ name, bytes }]`) as `role`; resolves to their page files.
 * Many files are added a slice at a time, counted in the drop's progress bar.
 */
async function addFiles(files, role) {
  const added = [];
  let slice = performance.now();
  for (const [k, { name, bytes }] of files.entries()) {
    if (performance.now() - slice > SLICE_MS) {
      dropProgress(`adding ${k} of ${files.length} files…`, k / files.length);
      await nextTask();
      slice = performance.now();
    }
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
  dropProgress(null);
  return added;
}

/** Shows the selected new person again: the panel's choices refilled, the synthesis rerun. */
function rerunPerson(ctx) {
  const { person } = ctx.panels;
  person.refresh();
  ctx.selectTab('person');
  guarded(page.walks[page.selected.walk].name, person.run);
  showDrop(() => rerunPerson(ctx));
}

async function onDrop(ctx, files) {
  errors.clear();
  const role = $('drop-role').value;
  const added = await addFiles(files, role);
  if (added.length === 0) {
    status(files.length ? 'Nothing was added; the earlier state is unchanged.' : '');
    return;
  }
  // The drop before is done with: its files stay, its line under the status goes.
  page.drop = null;
  showDrop();
  // Accepted, but likely wrong (a joint name used twice): said with the file's name.
  for (const f of added) {
    for (const w of f.warnings ?? []) errors.add({ file: f.name, problem: `warning: ${w}` }).classList.add('warning');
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
    const [walk] = addWalks(good);
    page.selected = { kind: 'dropped', walk: walk.id };
    page.observed = [...new Set(walk.files.map((i) => page.files[i].labels.action))];
    rerunPerson(ctx);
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

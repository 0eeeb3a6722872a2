// The focus view: the selected person's (or dropped walk's) recorded and synthesized actions,
// large, side by side or overlaid, seen from the front or the side, with each synthesized
// motion's errors under it. It opens when a person is synthesized; the grid is one click away.

import { inPlace } from '../motion-signatures.js';
import { Figure, Scene } from '../figures.js';
import { $ } from './dom.js';
import { COLORS } from './grid.js';
import { Labels } from './labels.js';
import { page, selectionName } from './state.js';

/** Figures of the focus view. */
export const focusScene = new Scene();

/** Between the pairs of an action (cm), between their rows, and between the two figures of a pair. */
const CELL_W = 290;
const CELL_H = 260;
const GAP = 115;

let labels = null;
/** The extra rows the focus view shows (it follows when the New person panel replaces them). */
let shownRows = null;
/** The grid's camera while the focus view is on. */
let gridCamera = null;

/** The selected person's rows of the grid: `{ synth, real }`, or null when none is synthesized. */
function personRows() {
  const synth = page.extraRows.find((r) => r.color === COLORS.synth);
  if (!synth || !page.selected) return null;
  return { synth, real: page.extraRows.find((r) => r.color === COLORS.real) ?? null };
}

/** Positions of a loop on the spot, centred, turned a quarter about the vertical for a side view. */
function placed(loop, side) {
  const p = inPlace(loop);
  let cx = 0;
  let cz = 0;
  for (let i = 0; i < p.length; i += 3) {
    cx += p[i];
    cz += p[i + 2];
  }
  cx /= p.length / 3;
  cz /= p.length / 3;
  for (let i = 0; i < p.length; i += 3) {
    const x = p[i] - cx;
    const z = p[i + 2] - cz;
    p[i] = side ? z : x;
    p[i + 2] = side ? -x : z;
  }
  return p;
}

const loopOf = (m) => (m.loop ??= m.file !== undefined ? page.ws.cycle(m.file) : page.ws.motion(m.id));

/** How a synthesized motion came about, from its colour. */
function kindOf(m) {
  if (m.color === COLORS.observed) return 'observed';
  if (m.color === COLORS.mirrored) return 'mirrored';
  return 'synthesized';
}

/** The errors of synthesized motion `m` against recording `real`, as caption lines. */
function errorLines(m, real) {
  if (!real) return ['no recording to compare'];
  try {
    const e = page.ws.compare(m.id, real.file);
    return [`MPJPE ${e.mpjpe.toFixed(1)} cm`, `root vel. ${e.rootVelocity.toFixed(1)} cm/s`, `duration ${e.duration.toFixed(2)} s`];
  } catch {
    return [];
  }
}

/** The world box the focus view's figures and captions take: [x0, y0, x1, y1] (cm). */
let extent = [0, 0, 1, 1];

/** Lays out the focus view's figures and captions from the person's rows. */
function build() {
  focusScene.figures.length = 0;
  labels ??= new Labels($('focus-labels'));
  labels.clear();
  const rows = personRows();
  shownRows = page.extraRows;
  if (!rows) return;
  const items = page.actions
    .map((action) => ({
      action,
      synth: rows.synth.motions.find((m) => m.action === action),
      real: rows.real?.motions.find((m) => m.action === action),
    }))
    .filter((it) => it.synth || it.real);
  // Two rows of pairs on a wide canvas; on a narrow one (a phone) two pairs a row.
  const narrow = $('view').clientWidth < 600;
  const cols = narrow ? Math.min(2, items.length) : items.length > 3 ? Math.ceil(items.length / 2) : Math.max(1, items.length);
  const { overlaid, side } = page.focus;
  items.forEach((it, i) => {
    const cx = (i % cols) * CELL_W;
    const y = -Math.floor(i / cols) * CELL_H;
    const pair = [];
    // The action's name heads the first caption of its pair (a title above would crowd the row).
    if (it.real) pair.push({ m: it.real, color: COLORS.real, lines: [it.action, 'recorded'] });
    if (it.synth) pair.push({ m: it.synth, color: it.synth.color || COLORS.synth, lines: [...(it.real ? [] : [it.action]), kindOf(it.synth), ...errorLines(it.synth, it.real)] });
    pair.forEach(({ m, color, lines }, k) => {
      const dx = pair.length === 1 ? 0 : (k - 0.5) * GAP;
      const offset = [cx + (overlaid ? 0 : dx), y, 0];
      const loop = loopOf(m);
      focusScene.figures.push(new Figure({ positions: placed(loop, side), parents: page.skeleton.parents, frameTime: loop.frameTime, color, offset }));
      labels.add(lines.join('\n'), [cx + dx, y - 12, 0], k === 0 && it.real ? 'caption real' : 'caption', 1, true);
    });
  });
  const nRows = Math.ceil(items.length / cols);
  // Room for the outer figures' swinging arms and for the captions under the lower row.
  const margin = GAP / 2 + 65;
  extent = [-margin, -(nRows - 1) * CELL_H - 70, (cols - 1) * CELL_W + margin, 185];
  $('focus-name').textContent = selectionName(page.selected);
}

/** Lays the focus view out again for the canvas's new shape (pairs per row follow its width). */
export function relayoutFocus() {
  if (focusScene.figures.length > 0) build();
}

/** Whether the focus view is drawn instead of the grid. */
export const focusShown = () => page.focus.on && focusScene.figures.length > 0;

/** Points `camera` at the focus view's figures on a canvas of `aspect`; a plain floor under the first row. */
export function frameFocus(camera, renderer, aspect) {
  const [x0, y0, x1, y1] = extent;
  camera.fovy = (30 * Math.PI) / 180;
  const t = Math.tan(camera.fovy / 2);
  camera.target = [(x0 + x1) / 2, (y0 + y1) / 2, 0];
  camera.yaw = 0;
  camera.pitch = 0.04;
  camera.distance = 1.02 * Math.max((y1 - y0) / 2 / t, (x1 - x0) / 2 / (t * aspect)) + 60;
  renderer.setGrid([x0, -60, x1, 60], 50);
}

/** Keeps the focus view in step with the page, once a frame: rebuilt when the person's rows change. */
export function syncFocus(view) {
  if (page.extraRows === shownRows) return;
  const had = focusScene.figures.length > 0;
  build();
  const has = focusScene.figures.length > 0;
  // A newly synthesized person opens the focus view; none left goes back to the grid.
  if (has && !had) setFocus(view, true);
  else if (!has && had) setFocus(view, false);
  else if (focusShown()) view.frameAll();
  showBar();
}

/** Turns the focus view on or off (the grid's camera kept for coming back). */
export function setFocus(view, on) {
  const { camera } = view;
  if (on && !gridCamera) gridCamera = { target: [...camera.target], distance: camera.distance, yaw: camera.yaw, pitch: camera.pitch, fovy: camera.fovy };
  page.focus.on = on;
  showBar();
  if (focusShown()) view.frameAll();
  else if (gridCamera) {
    Object.assign(camera, gridCamera);
    gridCamera = null;
    view.frameAll();
  }
}

/** Shows the focus bar's state: which view, and the two options. */
function showBar() {
  const has = focusScene.figures.length > 0;
  $('focus-bar').hidden = !has;
  $('focus-toggle').textContent = page.focus.on ? 'Show the grid' : 'Focus on the person';
  $('focus-overlay').setAttribute('aria-pressed', String(page.focus.overlaid));
  $('focus-side').setAttribute('aria-pressed', String(page.focus.side));
  $('stage').classList.toggle('focus', focusShown());
}

/** Wires the focus bar's buttons and keys (G: grid or focus; O: overlaid; S: from the side). */
export function wireFocus(view) {
  const toggle = () => setFocus(view, !page.focus.on);
  const option = (key) => {
    page.focus[key] = !page.focus[key];
    build();
    showBar();
  };
  $('focus-toggle').addEventListener('click', toggle);
  $('focus-overlay').addEventListener('click', () => option('overlaid'));
  $('focus-side').addEventListener('click', () => option('side'));
  window.addEventListener('keydown', (e) => {
    const t = e.target;
    if (t instanceof HTMLInputElement || t instanceof HTMLSelectElement || t instanceof HTMLTextAreaElement) return;
    if (e.ctrlKey || e.metaKey || e.altKey || focusScene.figures.length === 0) return;
    const key = e.key.toLowerCase();
    if (key === 'g') toggle();
    else if (key === 'o') option('overlaid');
    else if (key === 's') option('side');
  });
}

/** Places the focus view's captions (see Labels.place). */
export function placeFocusLabels(viewProjection, width, height) {
  labels?.place(viewProjection, width, height);
}

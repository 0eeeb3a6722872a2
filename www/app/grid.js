// The grid of walking figures: people as rows, actions as columns, extra rows (synthesized,
// blended) in front nearest the camera and a new action's column to the right. The figures go
// into one Scene; the row and column headers are DOM spans (text only) placed over the canvas.

import { inPlace } from '../motion-signatures.js';
import { Figure, Scene } from '../figures.js';
import { $ } from './dom.js';
import { Labels } from './labels.js';
import { page } from './state.js';

/** Between columns (actions) and between rows (people), cm. */
export const SPACING = 190;
export const ROW = 120;

/** Figure colours: recorded, observed, synthesized, mirrored, blended, and the user's own data. */
export const COLORS = {
  real: [0.9, 0.75, 0.35],
  observed: [0.45, 0.85, 0.5],
  synth: [1.0, 0.45, 0.4],
  mirrored: [1.0, 0.55, 0.85],
  blend: [0.75, 0.6, 1.0],
  own: [0.45, 0.7, 1.0],
};

/** Every figure drawn. */
export const scene = new Scene();

/** "row col" → { row, col, figure }: what each cell shows. */
const cells = new Map();
/** The row and column headers. */
let labels = null;

const cellKey = (row, col) => `${row} ${col}`;

/** Returns a Figure looping an engine motion in place (treadmill: travel per loop removed). */
function loopFigure(loop, color, offset, label) {
  return new Figure({ positions: inPlace(loop), parents: page.skeleton.parents, frameTime: loop.frameTime, color, offset, label });
}

function cellOffset(row, col) {
  return [col * SPACING, 0, row * ROW];
}

/** Shows an engine loop in a cell (row may be fractional: the extra rows), or empties it (null). */
export function setCell(row, col, loop, color = null, label = '') {
  setFigure(row, col, loop ? loopFigure(loop, color, cellOffset(row, col), label) : null);
}

function setFigure(row, col, figure) {
  const key = cellKey(row, col);
  const old = cells.get(key);
  if (old) scene.figures.splice(scene.figures.indexOf(old.figure), 1);
  if (figure) {
    cells.set(key, { row, col, figure });
    scene.figures.push(figure);
  } else cells.delete(key);
}

function clearRows(keep) {
  for (const { row, col } of [...cells.values()]) if (!keep(row)) setFigure(row, col, null);
}

/** Grid row of extra row `k` (synthesized, blended...): in front of the people, nearest the camera. */
const extraRow = (k) => page.people.length + 0.6 + k;

/** Rebuilds the row/column header labels for the current grid. */
export function rebuildLabels() {
  labels ??= new Labels($('labels'));
  labels.clear();
  // Column headers on the floor in front of the nearest row, where perspective spreads the columns
  // widest; they and the extra rows' names win over the people's where labels would overlap.
  const front = (extraRow(page.extraRows.length) - 0.1) * ROW;
  page.actions.forEach((a, c) => labels.add(a, [c * SPACING, 0, front], '', 2));
  if (page.extraColumn) labels.add(page.extraColumn, [page.actions.length * SPACING, 0, front], 'synth', 2);
  page.people.forEach((p, r) => labels.add(p, [-SPACING * 0.72, 10, r * ROW], '', 1));
  page.extraRows.forEach((row, k) => labels.add(row.label, [-SPACING * 0.72, 10, extraRow(k) * ROW], 'synth', 3));
}

/** Moves the header labels to where `viewProjection` puts them on a `width` × `height` canvas. */
export function placeLabels(viewProjection, width, height) {
  labels?.place(viewProjection, width, height);
}

/** Shows a file's cycle in its cell when it is a primary take of a person and action of the grid. */
export function showFile(f) {
  if (f.grid !== page.grid || !f.labels || f.cycles === 0 || !f.primary) return;
  const r = page.people.indexOf(f.labels.person);
  const c = page.actions.indexOf(f.labels.action);
  if (r < 0 || c < 0) return;
  setCell(r, c, page.ws.cycle(f.index), page.grid === 'own' ? COLORS.own : COLORS.real, f.name);
}

/** Redraws the whole grid: every primary file of the current grid, then the extra rows. */
export function showGrid() {
  clearRows(() => false);
  page.extraColumn = null;
  for (const f of page.files) if (f) showFile(f);
  showExtraRows();
}

/** Redraws the extra rows (page.extraRows) and the labels. */
export function showExtraRows() {
  clearRows((r) => r < page.people.length);
  page.extraRows.forEach((row, k) => {
    for (const m of row.motions) {
      const c = page.actions.indexOf(m.action);
      if (c < 0) continue;
      // Kept with the row, so redrawing never needs the engine's (possibly freed) copy.
      m.loop = m.loop || (m.file !== undefined ? page.ws.cycle(m.file) : page.ws.motion(m.id));
      setCell(extraRow(k), c, m.loop, m.color || row.color, m.label || '');
    }
  });
  rebuildLabels();
}

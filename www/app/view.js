// The 3-D view: the WebGL renderer, the orbit camera and the playback clock, the frame loop that
// draws the grid's scene and places its labels, and framing the whole grid.

import { StickRenderer } from '../render.js';
import { OrbitCamera } from '../camera.js';
import { Playback } from '../playback.js';
import { $ } from './dom.js';
import { scene, placeLabels, SPACING, ROW } from './grid.js';
import { focusScene, focusShown, frameFocus, placeFocusLabels, relayoutFocus, syncFocus, wireFocus } from './focus.js';
import { page } from './state.js';
import { timings, sinceStart } from './timings.js';

/** JS time (ms) of the latest frames: packing the figures and submitting the draw. */
export const frameTimes = [];
/** When the latest frames were drawn (rAF timestamps, ms): the benchmarks' frame gaps. */
export const drawStamps = [];

/**
 * Least time between drawn frames (ms) while the page shares the CPU: ~10 fps while files stream
 * in or workers compute the table, ~20 fps while a large file is read (software GL on 2 cores
 * otherwise leaves the parsing worker too little, and the frames stall: docs/benchmarks.md).
 */
const drawInterval = () => (page.loading || page.computing ? 100 : page.reading ? 50 : 0);

/**
 * Starts drawing on the page's canvas; returns `{ renderer, camera, playback, frameAll }`.
 * `frameAll()` points the camera at the whole grid (also the "frame all" button and the F key).
 */
export function startView() {
  const canvas = $('view');
  const renderer = new StickRenderer(canvas);
  const camera = new OrbitCamera();
  camera.attach(canvas);
  const playback = new Playback();
  playback.bind({
    play: $('play'), stepBack: $('step-back'), stepForward: $('step-forward'),
    speed: $('speed'), speedValue: $('speed-value'), scrub: $('scrub'), loop: $('loop'),
  });
  playback.setSpeed(page.speed);

  let firstFigure = false;
  let lastDraw = -Infinity;
  const view = { renderer, camera, playback, frameAll: () => {} };
  const frame = (now) => {
    requestAnimationFrame(frame);
    // A few ms of slack: rAF timestamps jitter around the display's period.
    if (now - lastDraw < drawInterval() - 4) return;
    lastDraw = now;
    drawStamps.push(now);
    if (drawStamps.length > 600) drawStamps.shift();
    const t = playback.tick(now);
    const t0 = performance.now();
    if (page.ws) syncFocus(view);
    const focus = focusShown();
    const packed = (focus ? focusScene : scene).pack(t);
    renderer.draw(camera, ...packed);
    const { width, height } = canvas.getBoundingClientRect();
    const vp = camera.viewProjection(canvas.width / canvas.height);
    if (focus) placeFocusLabels(vp, width, height);
    else placeLabels(vp, width, height);
    frameTimes.push(performance.now() - t0);
    if (frameTimes.length > 240) frameTimes.shift();
    if (!firstFigure && packed[1] > 0) {
      firstFigure = true;
      timings.firstFiguresMs = sinceStart('mosig-first-figures');
      document.body.dataset.figures = 'walking';
    }
  };
  requestAnimationFrame(frame);

  const frameAll = () => {
    const { width, height } = canvas.getBoundingClientRect();
    if (focusShown()) frameFocus(camera, renderer, width / Math.max(1, height));
    else frameGrid(camera, renderer, width / Math.max(1, height));
  };
  view.frameAll = frameAll;
  view.boxes = () => screenBoxes(focusShown() ? focusScene : scene, camera, canvas, playback.time);
  $('reset-view').addEventListener('click', frameAll);
  window.addEventListener('keydown', (e) => {
    if ((e.key === 'f' || e.key === 'F') && !(e.target instanceof HTMLInputElement)) frameAll();
  });
  wireFocus(view);
  // The focus view fills the canvas: framed again when the canvas changes shape.
  window.addEventListener('resize', () => {
    if (!focusShown()) return;
    relayoutFocus();
    frameAll();
  });
  return view;
}

/**
 * Points the camera at the whole grid, room for two extra rows in front and the people's names
 * included: a narrow field of view from afar, so the back rows are drawn nearly as large as the
 * front ones, tilted enough that the rows stand apart.
 */
function frameGrid(camera, renderer, aspect) {
  const rows = page.people.length + 2;
  const cols = Math.max(1, page.actions.length);
  const z1 = (rows - 1) * ROW;
  camera.fovy = (8 * Math.PI) / 180;
  camera.yaw = 0;
  // A tall canvas (a phone held upright) has height to spare: seen more from above, rows apart.
  camera.pitch = aspect < 1 ? 0.75 : 0.33;
  camera.fit([-SPACING * 1.05, 0, -ROW / 2, (cols - 0.5) * SPACING, 175, z1 + ROW / 3], aspect);
  renderer.setGrid([-SPACING, -ROW, cols * SPACING, z1 + ROW], 50);
}

/**
 * Returns where each figure of `shown` stands on the canvas at time `t`: `[{ x0, y0, x1, y1 }]`
 * in CSS pixels (the page tests check sizes with it).
 */
function screenBoxes(shown, camera, canvas, t) {
  const { width, height } = canvas.getBoundingClientRect();
  const m = camera.viewProjection(canvas.width / canvas.height);
  const p = [0, 0, 0];
  return shown.figures.map((fig) => {
    const box = { x0: Infinity, y0: Infinity, x1: -Infinity, y1: -Infinity };
    const f = fig.frameAt(t);
    for (let j = 0; j < fig.joints; j++) {
      fig.jointAt(f, j, p, 0);
      const w = m[3] * p[0] + m[7] * p[1] + m[11] * p[2] + m[15];
      const sx = (((m[0] * p[0] + m[4] * p[1] + m[8] * p[2] + m[12]) / w + 1) / 2) * width;
      const sy = ((1 - (m[1] * p[0] + m[5] * p[1] + m[9] * p[2] + m[13]) / w) / 2) * height;
      box.x0 = Math.min(box.x0, sx);
      box.x1 = Math.max(box.x1, sx);
      box.y0 = Math.min(box.y0, sy);
      box.y1 = Math.max(box.y1, sy);
    }
    return box;
  });
}

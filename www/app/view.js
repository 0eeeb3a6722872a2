// The 3-D view: the WebGL renderer, the orbit camera and the playback clock, the frame loop that
// draws the grid's scene and places its labels, and framing the whole grid.

import { StickRenderer } from '../render.js';
import { OrbitCamera } from '../camera.js';
import { Playback } from '../playback.js';
import { $ } from './dom.js';
import { scene, placeLabels, SPACING, ROW } from './grid.js';
import { page } from './state.js';
import { timings, sinceStart } from './timings.js';

/** JS time (ms) of the latest frames: packing the figures and submitting the draw. */
export const frameTimes = [];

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
  const frame = (now) => {
    requestAnimationFrame(frame);
    // While files stream in or workers compute the table, draw at ~10 fps so they keep the CPU.
    if ((page.loading || page.computing) && now - lastDraw < 100) return;
    lastDraw = now;
    const t = playback.tick(now);
    const t0 = performance.now();
    const packed = scene.pack(t);
    renderer.draw(camera, ...packed);
    const { width, height } = canvas.getBoundingClientRect();
    placeLabels(camera.viewProjection(canvas.width / canvas.height), width, height);
    frameTimes.push(performance.now() - t0);
    if (frameTimes.length > 240) frameTimes.shift();
    if (!firstFigure && packed[1] > 0) {
      firstFigure = true;
      timings.firstFiguresMs = sinceStart('mosig-first-figures');
      document.body.dataset.figures = 'walking';
    }
  };
  requestAnimationFrame(frame);

  const frameAll = () => frameGrid(camera, renderer);
  $('reset-view').addEventListener('click', frameAll);
  window.addEventListener('keydown', (e) => {
    if ((e.key === 'f' || e.key === 'F') && !(e.target instanceof HTMLInputElement)) frameAll();
  });
  return { renderer, camera, playback, frameAll };
}

/** Points the camera at the whole grid, room for two extra rows in front included. */
function frameGrid(camera, renderer) {
  const rows = page.people.length + 2;
  const cols = Math.max(1, page.actions.length);
  const z0 = 0;
  const z1 = (rows - 1) * ROW;
  camera.target = [((cols - 1) * SPACING) / 2, 40, z0 + 0.6 * (z1 - z0)];
  camera.distance = Math.max(500, 1.3 * Math.max(cols * SPACING, rows * ROW));
  camera.yaw = 0.1;
  camera.pitch = 0.6;
  renderer.setGrid([-SPACING, z0 - ROW, cols * SPACING, z1 + ROW], 50);
}

// The page: loads the wasm engine and the default data, then animates stick figures.

import { load, fetchBvh } from './motion-signatures.js';
import { StickRenderer } from './render.js';
import { OrbitCamera } from './camera.js';
import { Figure, Scene } from './figures.js';
import { Playback } from './playback.js';

const $ = (id) => document.getElementById(id);

function setProgress(fraction, text) {
  $('progress').value = fraction;
  $('status').textContent = text;
}

function showError(error) {
  const status = $('status');
  status.classList.add('error');
  status.textContent = error && error.message ? error.message : String(error);
  console.error(error);
}

/** Returns [minX, minZ, maxX, maxZ] of all positions, widened by `margin`. */
function groundExtent(positions, margin) {
  const box = [Infinity, Infinity, -Infinity, -Infinity];
  for (let i = 0; i < positions.length; i += 3) {
    box[0] = Math.min(box[0], positions[i]);
    box[1] = Math.min(box[1], positions[i + 2]);
    box[2] = Math.max(box[2], positions[i]);
    box[3] = Math.max(box[3], positions[i + 2]);
  }
  return [box[0] - margin, box[1] - margin, box[2] + margin, box[3] + margin];
}

async function main() {
  const canvas = $('view');
  const renderer = new StickRenderer(canvas);
  const camera = new OrbitCamera({ target: [0, 90, 0], distance: 420, yaw: 0.9, pitch: 0.22 });
  camera.attach(canvas);
  const scene = new Scene();
  const playback = new Playback();
  playback.bind({
    play: $('play'), stepBack: $('step-back'), stepForward: $('step-forward'),
    speed: $('speed'), speedValue: $('speed-value'), scrub: $('scrub'),
  });

  const version = await load();
  setProgress(0.2, `Engine ${version} ready; reading the data manifest…`);
  const manifest = await (await fetch('data/manifest.json')).json();
  const first = manifest.files.find((f) => f.action === manifest.default.action && f.person === manifest.default.person && f.take === manifest.default.take)
    || manifest.files[0];
  setProgress(0.5, `Parsing ${first.file}…`);
  const clip = await fetchBvh(`data/${encodeURIComponent(first.file)}`);
  if (!clip.canonical) throw clip.canonicalError;
  const figure = new Figure({
    positions: clip.canonical.positions,
    parents: clip.canonical.parents,
    frameTime: clip.frameTime,
    label: `${first.person} ${first.action}`,
  });
  scene.figures.push(figure);
  renderer.setGrid(groundExtent(figure.positions, 100), 50);
  playback.setDuration(figure.duration, figure.frameTime);
  $('status').textContent = `${first.file}: ${clip.frames} frames, ${clip.parents.length} joints, ${(1 / clip.frameTime).toFixed(0)} fps, mapped from ${clip.canonical.mapping.units.kind ?? ''} units onto the canonical skeleton`;
  $('progress').value = 1;
  $('loading').classList.add('done');

  const hips = 0; // canonical pelvis
  const follow = new Float32Array(3);
  let frames = 0;
  const frame = (now) => {
    const t = playback.tick(now);
    // Keep the walking figure in view: the camera target follows the hips over the ground.
    figure.jointAt(figure.frameAt(t), hips, follow, 0);
    camera.target[0] += (follow[0] - camera.target[0]) * 0.1;
    camera.target[2] += (follow[2] - camera.target[2]) * 0.1;
    renderer.draw(camera, ...scene.pack(t));
    frames += 1;
    if (frames === 2) document.body.dataset.state = 'ready';
    requestAnimationFrame(frame);
  };
  requestAnimationFrame(frame);
}

main().catch((e) => {
  document.body.dataset.state = 'failed';
  showError(e);
});

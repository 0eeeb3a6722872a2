// Checks that three.js's BVHLoader accepts BVH files exported by motion-signatures (BvhExport):
// 21 canonical joints, every frame keyed at the file's frame time, and — when FILE.positions.json
// (frames × 21 × [x, y, z], cm) sits beside FILE.bvh — that three.js's own forward kinematics puts
// every joint within 0.5 cm of the positions the file was exported from.
//
// Usage: node tests/node/bvhloader_accepts.mjs [--joints NAME,NAME,...] [FILE.bvh ...]
// --joints: the 21 joint names expected, in canonical order (default: the canonical names), for
// exports named after an observed rig.
// Without arguments it checks every .bvh in target/tmp/bvh-export/, which
// `cargo test --test motion` (export_parse_fk_round_trip) writes with its positions beside it
// (so there a missing positions file is a failure, as is finding no file). Exit status 1 on any
// failure.
import { readFileSync, readdirSync, existsSync } from 'node:fs';
import { join } from 'node:path';
import { AnimationMixer, LoopOnce, Vector3 } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

const CANONICAL = [
  'pelvis', 'spine', 'chest', 'neck', 'head',
  'left_collar', 'left_shoulder', 'left_elbow', 'left_wrist',
  'right_collar', 'right_shoulder', 'right_elbow', 'right_wrist',
  'left_hip', 'left_knee', 'left_ankle', 'left_toe',
  'right_hip', 'right_knee', 'right_ankle', 'right_toe',
];
const TOLERANCE_CM = 0.5;

let files = process.argv.slice(2);
const named = files.indexOf('--joints');
const JOINTS = named < 0 ? CANONICAL : files[named + 1].split(',');
if (named >= 0) files.splice(named, 2);
if (JOINTS.length !== CANONICAL.length) throw new Error(`--joints gives ${JOINTS.length} names, not ${CANONICAL.length}`);

function check(file, positionsRequired) {
  const text = readFileSync(file, 'utf8');
  const { skeleton, clip } = new BVHLoader().parse(text);
  const bones = skeleton.bones.filter((b) => b.name !== 'ENDSITE');
  const names = bones.map((b) => b.name);
  if (names.join() !== JOINTS.join()) throw new Error(`joints ${names.join(', ')}`);
  const frames = Number(/Frames:\s*(\d+)/.exec(text)[1]);
  const frameTime = Number(/Frame Time:\s*([0-9.eE+-]+)/.exec(text)[1]);
  if (clip.tracks.length !== 2 * JOINTS.length) throw new Error(`${clip.tracks.length} tracks`);
  for (const t of clip.tracks) {
    if (t.times.length !== frames) throw new Error(`${t.name}: ${t.times.length} keys for ${frames} frames`);
    const last = t.times[frames - 1];
    if (Math.abs(last - (frames - 1) * frameTime) > 1e-4) throw new Error(`${t.name}: last key at ${last} s`);
  }
  let worst = null;
  const sidecar = file.replace(/\.bvh$/, '.positions.json');
  if (!existsSync(sidecar) && positionsRequired) throw new Error(`no ${sidecar}`);
  if (existsSync(sidecar)) {
    const expected = JSON.parse(readFileSync(sidecar, 'utf8'));
    const root = bones[0];
    const mixer = new AnimationMixer(root);
    // Played once and held, so the last key is not wrapped back to the first.
    const action = mixer.clipAction(clip);
    action.setLoop(LoopOnce, 1);
    action.clampWhenFinished = true;
    action.play();
    const p = new Vector3();
    worst = 0;
    for (let f = 0; f < frames; f++) {
      mixer.setTime(f * frameTime);
      root.updateMatrixWorld(true);
      bones.forEach((b, j) => {
        b.getWorldPosition(p);
        const [x, y, z] = expected[f * JOINTS.length + j];
        worst = Math.max(worst, Math.hypot(p.x - x, p.y - y, p.z - z));
      });
    }
    if (!(worst <= TOLERANCE_CM)) throw new Error(`three.js FK is ${worst.toFixed(3)} cm off`);
  }
  return { frames, frameTime, worst };
}

const exported = files.length === 0;
if (exported) {
  const dir = 'target/tmp/bvh-export';
  files = existsSync(dir) ? readdirSync(dir).filter((f) => f.endsWith('.bvh')).map((f) => join(dir, f)) : [];
  if (files.length === 0) {
    console.error(`no exported BVH in ${dir}: run \`cargo test --test motion\` first, or pass files`);
    process.exit(1);
  }
}
let failed = 0;
for (const file of files) {
  try {
    const { frames, frameTime, worst } = check(file, exported);
    const fk = worst === null ? 'no positions to compare' : `three.js FK within ${worst.toFixed(4)} cm`;
    console.log(`ok   ${file}: ${JOINTS.length} joints, ${frames} frames at ${frameTime} s, ${fk}`);
  } catch (e) {
    failed++;
    console.log(`FAIL ${file}: ${e.message}`);
  }
}
process.exit(failed ? 1 : 0);

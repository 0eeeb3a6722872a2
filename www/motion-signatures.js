// motion-signatures: a small ES-module API over the wasm package, for this page and for tutorials.
//
//   import { load, parseBvh, Workspace, inPlace } from './motion-signatures.js';
//   await load();                                  // fetches and instantiates the wasm once
//   const clip = await parseBvh(text, 'walk.bvh');  // throws a located Error on bad input
//   clip.canonical.positions                       // Float32Array, (frame * 21 + joint) * 3, cm, Y up
//
// A Workspace holds clips, their gait cycles and the signature model (all numbers stay in wasm):
//
//   const ws = new Workspace();
//   const a = ws.addFile('walk_old.bvh', bytes);   // { index, cycles, cycleSeconds, ... } or throws
//   ws.setLabels(a.index, { person: 'old', action: 'walk' });
//   ws.applyPattern('{action}_{person}', Uint32Array.of(a.index));   // or labels from names
//   ws.build({ method: 'best' }, Uint32Array.from(indices));        // people × actions model
//   const { motions } = ws.synthesizePerson(Uint32Array.of(a.index), true); // [{ action, id, mirrored }]
//                                                  // (true: the mirror prior, walk-left → walk-right)
//   const loop = ws.motion(motions[0].id);          // { positions, frames, frameTime, shift, yaw }
//   inPlace(loop)                                   // positions looping on the spot
//   ws.exportBvh(motions[0].id)                     // BVH text on the canonical skeleton
//
// Also: ws.cycle(i) (a clip's own representative cycle), ws.recognize(i), ws.newAction(files),
// ws.blend(personA, personB, t), ws.compare(id, i), ws.nearest(id, files), ws.leaveOneOut(files, all),
// ws.methods(). Positions of a parsed clip's `positions` are in the file's units and axes.
// The table in parts, e.g. on web workers (loo-pool.js, loo-worker.js): ws.leaveOneOutSnapshot(files)
// gives bytes for `new Evaluation(bytes).part(all, index, count)`; mergeLeaveOneOut(parts, all)
// joins the parts into what ws.leaveOneOut(files, all) returns, with the same numbers.
// Errors carry `file`, `line`, `column`, `joint` and `problem` properties besides `message`.

import init, { Clip, Workspace, Evaluation, mergeLeaveOneOut, version, canonicalSkeleton as skeleton } from './pkg/motion_signatures.js';

let ready = null;
let compiled = null;

/** Loads the wasm module once (optionally from another URL); resolves to the engine version. */
export function load(wasmUrl) {
  if (!ready) {
    const url = wasmUrl ?? new URL('./pkg/motion_signatures_bg.wasm', import.meta.url);
    ready = compile(url)
      .then((module) => init({ module_or_path: (compiled = module) }))
      .then(() => version());
  }
  return ready;
}

async function compile(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  // Streaming compilation needs the wasm MIME type; from other servers the bytes are compiled.
  if (response.headers.get('Content-Type') === 'application/wasm') return WebAssembly.compileStreaming(response);
  return WebAssembly.compile(await response.arrayBuffer());
}

/**
 * Returns the compiled wasm module (after `load()`). Posted to a worker (loo-worker.js), it shares
 * the page's compiled code instead of compiling its own.
 */
export function wasmModule() {
  return compiled;
}

let canonical = null;

/**
 * Returns the canonical skeleton `{ names, parents }` (21 joints, pelvis first, parents -1 for
 * the root) that every canonical position array follows. Call after `load()`.
 */
export function canonicalSkeleton() {
  if (!canonical) canonical = skeleton();
  return canonical;
}

/**
 * Parses BVH text (or bytes: Uint8Array / ArrayBuffer) and runs forward kinematics.
 * Resolves to `{ name, frames, frameTime, jointNames, parents, positions, canonical,
 * canonicalError }`: `positions` are the file's own joints (file units and axes); `canonical` is
 * `{ positions, frames, frameTime, mapping, parents }` on the canonical skeleton (cm, Y up, floor
 * at 0), or null with `canonicalError` saying why the rig could not be mapped.
 */
export async function parseBvh(source, name = undefined) {
  await load();
  const clip = typeof source === 'string'
    ? Clip.parse(source, name)
    : Clip.fromBytes(source instanceof Uint8Array ? source : new Uint8Array(source), name);
  try {
    let mapped = null;
    let canonicalError = null;
    try {
      mapped = { ...clip.canonical(name), parents: canonicalSkeleton().parents };
    } catch (e) {
      canonicalError = e;
    }
    return {
      name,
      frames: clip.frameCount,
      frameTime: clip.frameTime,
      jointNames: clip.jointNames(),
      parents: clip.parents(),
      positions: clip.worldPositions(),
      canonical: mapped,
      canonicalError,
    };
  } finally {
    clip.free();
  }
}

/** Fetches a BVH file by URL and parses it (see parseBvh). */
export async function fetchBvh(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return parseBvh(new Uint8Array(await response.arrayBuffer()), decodeURIComponent(url.split('/').pop()));
}

export { Workspace, Evaluation, mergeLeaveOneOut };

/**
 * Returns a loop's positions with its travel removed (the root's displacement over one loop,
 * spread linearly over the frames) and centred on the origin: a figure walking on the spot
 * whose last frame runs seamlessly into its first.
 */
export function inPlace(loop) {
  const { positions, frames } = loop;
  const joints = positions.length / (3 * frames);
  const [sx, , sz] = loop.shift;
  let cx = 0;
  let cz = 0;
  for (let f = 0; f < frames; f++) {
    cx += positions[f * joints * 3] / frames;
    cz += positions[f * joints * 3 + 2] / frames;
  }
  const out = new Float32Array(positions.length);
  for (let f = 0; f < frames; f++) {
    const a = f / frames - 0.5;
    for (let j = 0; j < joints; j++) {
      const i = (f * joints + j) * 3;
      out[i] = positions[i] - sx * a - cx;
      out[i + 1] = positions[i + 1];
      out[i + 2] = positions[i + 2] - sz * a - cz;
    }
  }
  return out;
}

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
//                                                  // (true: the mirror prior, walk-left → walk-right;
//                                                  // then identity 0…1, and tempo: 'observed', the
//                                                  // person's own (default), or 'model')
//   const loop = ws.motion(motions[0].id);          // { positions, frames, frameTime, shift, yaw }
//   inPlace(loop)                                   // positions looping on the spot
//   ws.exportBvh(motions[0].id)                     // BVH on the canonical skeleton, joints named as in
//                                                  // the observed file where its rig maps one to one
//
// Also: ws.cycle(i) (a clip's own representative cycle), ws.recognize(i), ws.newAction(files),
// ws.blend(personA, personB, t), ws.compare(id, i), ws.nearest(id, files), ws.leaveOneOut(files, all),
// ws.methods(). Positions of a parsed clip's `positions` are in the file's units and axes.
// The table in parts, e.g. on web workers (loo-pool.js, loo-worker.js): ws.leaveOneOutSnapshot(files)
// gives bytes for `new Evaluation(bytes).part(all, index, count)`; mergeLeaveOneOut(parts, all)
// joins the parts into what ws.leaveOneOut(files, all) returns, with the same numbers.
// Errors carry `file`, `line`, `column`, `joint` and `problem` properties besides `message`.

// Two builds of the wasm package: the engine (pkg/: all of the above) and a viewer (pkg-viewer/,
// 129 KB gzipped against 314: parsing, the canonical skeleton and a clip's cycle), which parseBvh,
// fetchBvh, parseCycle and fetchCycle use unless load() asked for the engine:
//
//   await loadViewer();                             // only what <motion-figure> needs
//   const loop = await parseCycle(bytes, 'walk.bvh'); // representative cycle, as ws.cycle(i)

/** The engine's classes; set once `load()` resolves (live bindings). */
export let Workspace = null;
export let Evaluation = null;
export let mergeLeaveOneOut = null;

let engine = null;
let viewer = null;
let bindings = null;
let compiled = null;

/** Loads the engine's wasm module once (optionally from another URL); resolves to its version. */
export function load(wasmUrl) {
  if (!engine) {
    const url = wasmUrl ?? new URL('./pkg/motion_signatures_bg.wasm', import.meta.url);
    engine = instantiate('./pkg/motion_signatures.js', url, true).then((m) => {
      ({ Workspace, Evaluation, mergeLeaveOneOut } = m);
      bindings = m;
      return m.version();
    });
  }
  return engine;
}

/**
 * Loads the viewer's wasm module once (the engine instead when `load()` was called); resolves to
 * the version. Enough for parseBvh, fetchBvh, parseCycle and canonicalSkeleton.
 */
export function loadViewer() {
  if (engine) return engine;
  if (!viewer) {
    const url = new URL('./pkg-viewer/motion_signatures_bg.wasm', import.meta.url);
    viewer = instantiate('./pkg-viewer/motion_signatures.js', url, false).then((m) => {
      bindings ??= m;
      return m.version();
    });
  }
  return viewer;
}

async function instantiate(glue, url, keep) {
  const [m, module] = await Promise.all([import(new URL(glue, import.meta.url).href), compile(url)]);
  await m.default({ module_or_path: module });
  if (keep) compiled = module;
  return m;
}

async function compile(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  // Streaming compilation needs the wasm MIME type; from other servers the bytes are compiled.
  if (response.headers.get('Content-Type') === 'application/wasm') return WebAssembly.compileStreaming(response);
  return WebAssembly.compile(await response.arrayBuffer());
}

/**
 * Returns the engine's compiled wasm module (after `load()`). Posted to a worker (loo-worker.js),
 * it shares the page's compiled code instead of compiling its own.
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
  if (!canonical) canonical = bindings.canonicalSkeleton();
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
  const clip = await parse(source, name);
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
  return parseBvh(...(await download(url)));
}

/**
 * Parses BVH text or bytes and finds its gait cycles: resolves to the representative cycle as a
 * loop on the canonical skeleton, `{ positions, frames, frameTime, shift, yaw }` (what
 * `ws.cycle(i)` gives; `inPlace` puts it on the spot). Throws a located Error when the file does
 * not parse, the rig cannot be mapped or no complete cycle is found.
 */
export async function parseCycle(source, name = undefined) {
  const clip = await parse(source, name);
  try {
    return clip.cycle(name);
  } finally {
    clip.free();
  }
}

/** Fetches a BVH file by URL and returns its representative cycle (see parseCycle). */
export async function fetchCycle(url) {
  return parseCycle(...(await download(url)));
}

/** Fetches a file: resolves to `[bytes, file name]`. */
async function download(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return [new Uint8Array(await response.arrayBuffer()), decodeURIComponent(url.split('/').pop())];
}

async function parse(source, name) {
  await (engine ?? loadViewer());
  const { Clip } = bindings;
  return typeof source === 'string'
    ? Clip.parse(source, name)
    : Clip.fromBytes(source instanceof Uint8Array ? source : new Uint8Array(source), name);
}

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

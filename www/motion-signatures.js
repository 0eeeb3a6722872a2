// motion-signatures: a small ES-module API over the wasm package, for this page and for tutorials.
//
//   import { load, parseBvh } from './motion-signatures.js';
//   await load();                                  // fetches and instantiates the wasm once
//   const clip = await parseBvh(text, 'walk.bvh');  // throws a located Error on bad input
//   clip.positions                                 // Float32Array, (frame * joints + joint) * 3
//
// Positions of a parsed clip are in the file's units and axes. Errors thrown by the parser carry
// `file`, `line`, `column`, `joint` and `problem` properties besides `message`.

import init, { Clip, Workspace, version, canonicalSkeleton as skeleton } from './pkg/motion_signatures.js';

let ready = null;

/** Loads the wasm module once (optionally from another URL); resolves to the engine version. */
export function load(wasmUrl) {
  if (!ready) ready = init(wasmUrl ? { module_or_path: wasmUrl } : undefined).then(() => version());
  return ready;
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

export { Workspace };

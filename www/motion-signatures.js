// motion-signatures: a small ES-module API over the wasm package, for this page and for tutorials.
//
//   import { load, parseBvh } from './motion-signatures.js';
//   await load();                                  // fetches and instantiates the wasm once
//   const clip = await parseBvh(text, 'walk.bvh');  // throws a located Error on bad input
//   clip.positions                                 // Float32Array, (frame * joints + joint) * 3
//
// Positions of a parsed clip are in the file's units and axes. Errors thrown by the parser carry
// `file`, `line`, `column`, `joint` and `problem` properties besides `message`.

import init, { Clip, version } from './pkg/motion_signatures.js';

let ready = null;

/** Loads the wasm module once (optionally from another URL); resolves to the engine version. */
export function load(wasmUrl) {
  if (!ready) ready = init(wasmUrl ? { module_or_path: wasmUrl } : undefined).then(() => version());
  return ready;
}

/**
 * Parses BVH text (or bytes: Uint8Array / ArrayBuffer) and runs forward kinematics.
 * Resolves to `{ name, frames, frameTime, jointNames, parents, positions }`.
 */
export async function parseBvh(source, name = undefined) {
  await load();
  const clip = typeof source === 'string'
    ? Clip.parse(source, name)
    : Clip.fromBytes(source instanceof Uint8Array ? source : new Uint8Array(source), name);
  try {
    return {
      name,
      frames: clip.frameCount,
      frameTime: clip.frameTime,
      jointNames: clip.jointNames(),
      parents: clip.parents(),
      positions: clip.worldPositions(),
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

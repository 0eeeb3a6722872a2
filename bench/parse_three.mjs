// Times three.js's BVHLoader on every Bandai dataset-1 file, printing MB/s (1 MB = 10^6 bytes of
// BVH text; median of N runs, and the best run) in the same line format as `mosig bench parse`.
//
//   node bench/parse_three.mjs DIR [--runs N]
//
// DIR is the dataset-1 folder, a folder holding dataset-1/ (bandai-namco/), or one holding
// bandai-namco/dataset-1/. The helpers are exported so another engine (e.g. the crate's wasm
// build) can be measured the same way: `measure(label, engine, texts, parse, runs)` times any
// `parse(text)` callback over all texts and prints one line.
//
// "parse+FK" for three.js is its parse plus, for every frame, AnimationMixer.setTime and
// updateMatrixWorld with every bone's world position read: the work that gives world joint
// positions, as `world_positions()` does natively. Note that BVHLoader adds position channels to
// OFFSET (the crate replaces OFFSET, as the Bandai files need), which does not change its cost.

import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { AnimationMixer, Vector3 } from 'three';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';

/** Returns the sorted paths of the dataset-1 BVH files below `dir` (see the layouts above). */
export function dataset1Files(dir) {
  for (const candidate of [join(dir, 'bandai-namco', 'dataset-1'), join(dir, 'dataset-1'), dir]) {
    let names;
    try {
      names = readdirSync(candidate);
    } catch {
      continue;
    }
    const files = names
      .filter((n) => n.startsWith('dataset-1_') && n.endsWith('.bvh'))
      .sort()
      .map((n) => join(candidate, n));
    if (files.length > 0) return files;
  }
  throw new Error(`no dataset-1_*.bvh files in ${dir} (nor in its dataset-1/ or bandai-namco/dataset-1/)`);
}

/** Reads the files as text; returns `{ texts, bytes }` (bytes of UTF-8 text). */
export function loadTexts(files) {
  const texts = files.map((f) => readFileSync(f, 'utf8'));
  const bytes = files.reduce((sum, f, i) => sum + Buffer.byteLength(texts[i], 'utf8'), 0);
  return { texts, bytes };
}

/** Prints one result line as `mosig bench parse` does: median time and MB/s, best run's MB/s. */
export function report(label, engine, bytes, median, best) {
  const mbps = (s) => (bytes / 1e6 / s).toFixed(1);
  const ms = (median * 1e3).toFixed(1).padStart(9);
  console.log(
    `${label.padEnd(10)} ${engine.padEnd(28)} ${ms} ms ${mbps(median).padStart(9)} MB/s   (best ${mbps(best)} MB/s)`,
  );
}

/**
 * Times `parse(text)` over all texts `runs` times (after one untimed warm-up pass), prints the
 * median and best as one line and returns them in seconds. The callback's results are summed into a value
 * that is returned alongside so the work cannot be optimised away.
 */
export function measure(label, engine, texts, parse, runs = 7) {
  let keep = 0;
  const pass = () => {
    for (const t of texts) keep += Number(parse(t)) || 0;
  };
  pass();
  const times = [];
  for (let r = 0; r < runs; r++) {
    const start = process.hrtime.bigint();
    pass();
    times.push(Number(process.hrtime.bigint() - start) / 1e9);
  }
  times.sort((a, b) => a - b);
  const median = times[Math.floor(times.length / 2)];
  const bytes = texts.reduce((sum, t) => sum + Buffer.byteLength(t, 'utf8'), 0);
  report(label, engine, bytes, median, times[0]);
  return { seconds: median, best: times[0], keep };
}

/** Parses with three.js's BVHLoader; returns the number of keyframe values made. */
export function threeParse(text) {
  const { clip } = new BVHLoader().parse(text);
  return clip.tracks.reduce((n, t) => n + t.values.length, 0);
}

/** Parses with BVHLoader, then poses every frame and reads every bone's world position. */
export function threeParseFk(text) {
  const { skeleton, clip } = new BVHLoader().parse(text);
  const root = skeleton.bones[0];
  const mixer = new AnimationMixer(root);
  mixer.clipAction(clip).play();
  const times = clip.tracks[0].times;
  const v = new Vector3();
  let sum = 0;
  for (let f = 0; f < times.length; f++) {
    mixer.setTime(times[f]);
    root.updateMatrixWorld(true);
    for (const bone of skeleton.bones) sum += bone.getWorldPosition(v).y;
  }
  return Number.isFinite(sum) ? times.length * skeleton.bones.length : 0;
}

function main(argv) {
  let dir = null;
  let runs = 7;
  for (let i = 0; i < argv.length; i++) {
    if (argv[i] === '--runs') runs = Number(argv[++i]);
    else if (dir === null) dir = argv[i];
    else throw new Error(`unexpected argument '${argv[i]}'`);
  }
  if (dir === null || !(runs > 0)) throw new Error('usage: node bench/parse_three.mjs DIR [--runs N]');
  const files = dataset1Files(dir);
  const { texts, bytes } = loadTexts(files);
  console.log(
    `BVH parse benchmark: ${files.length} dataset-1 files, ${(bytes / 1e6).toFixed(2)} MB, ` +
      `median of ${runs} runs (Node ${process.version})`,
  );
  // BVHLoader logs nothing for these files; silence it anyway so timing is not console-bound.
  const warn = console.warn;
  console.warn = () => {};
  try {
    measure('parse', 'three.js BVHLoader (node)', texts, threeParse, runs);
    measure('parse+FK', 'three.js BVHLoader (node)', texts, threeParseFk, runs);
  } finally {
    console.warn = warn;
  }
}

if (import.meta.url === pathToFileURL(process.argv[1]).href) {
  try {
    main(process.argv.slice(2));
  } catch (e) {
    console.error(`parse_three: ${e.message}`);
    process.exit(1);
  }
}

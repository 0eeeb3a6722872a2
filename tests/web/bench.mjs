// Benchmarks of the wasm engine in Node (V8): BVH parse and parse + forward kinematics over every
// dataset-1 file, next to three.js's BVHLoader parsing the same text in the same engine.
// Usage: node tests/web/bench.mjs [DATA_DIR]   (DATA_DIR holds dataset-1/, or is it)
// Prints figures; never asserts on time.

import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { fileURLToPath } from 'node:url';
import { BVHLoader } from 'three/examples/jsm/loaders/BVHLoader.js';
import { initSync, Clip } from '../../www/pkg/motion_signatures.js';

const HERE = path.dirname(fileURLToPath(import.meta.url));
const ROOT = path.resolve(HERE, '../..');
const WASM = path.join(ROOT, 'www/pkg/motion_signatures_bg.wasm');

const arg = process.argv[2] || path.join(ROOT, '../shared/data/bandai-namco');
const dir = fs.existsSync(path.join(arg, 'dataset-1')) ? path.join(arg, 'dataset-1') : arg;
const names = fs.readdirSync(dir).filter((n) => n.endsWith('.bvh')).sort();
if (names.length === 0) throw new Error(`no .bvh files in ${dir}`);
const texts = names.map((n) => fs.readFileSync(path.join(dir, n), 'utf8'));
const bytes = names.map((n) => new Uint8Array(fs.readFileSync(path.join(dir, n))));
const megabytes = bytes.reduce((s, b) => s + b.length, 0) / 1e6;

const wasmBytes = fs.readFileSync(WASM);
initSync({ module: wasmBytes });

/** Runs `fn` over all files `rounds` times after one warm-up; returns the best round in seconds. */
function best(fn, rounds = 3) {
  fn();
  let min = Infinity;
  for (let r = 0; r < rounds; r++) {
    const t0 = performance.now();
    fn();
    min = Math.min(min, (performance.now() - t0) / 1000);
  }
  return min;
}

const results = [];
const row = (name, seconds) => {
  results.push({ name, seconds });
  console.log(`${name.padEnd(44)} ${(seconds * 1000).toFixed(0).padStart(7)} ms ${(megabytes / seconds).toFixed(1).padStart(8)} MB/s`);
};

console.log(`wasm engine in Node ${process.version}: ${names.length} dataset-1 files, ${megabytes.toFixed(1)} MB from ${dir}`);
console.log(`wasm size: ${(wasmBytes.length / 1024).toFixed(1)} KB raw, ${(zlib.gzipSync(wasmBytes, { level: 9 }).length / 1024).toFixed(1)} KB gzipped`);
let sink = 0;
row('wasm parse (JS string)', best(() => {
  for (let i = 0; i < texts.length; i++) { const c = Clip.parse(texts[i], names[i]); sink += c.frameCount; c.free(); }
}));
row('wasm parse (bytes)', best(() => {
  for (let i = 0; i < bytes.length; i++) { const c = Clip.fromBytes(bytes[i], names[i]); sink += c.frameCount; c.free(); }
}));
row('wasm parse + FK (bytes, Float32Array out)', best(() => {
  for (let i = 0; i < bytes.length; i++) {
    const c = Clip.fromBytes(bytes[i], names[i]);
    sink += c.worldPositions().length;
    c.free();
  }
}));
const loader = new BVHLoader();
row('three.js BVHLoader.parse (JS string)', best(() => {
  for (const t of texts) sink += loader.parse(t).clip.tracks.length;
}, 2));
const ours = results.find((r) => r.name === 'wasm parse (JS string)').seconds;
const three = results.find((r) => r.name.startsWith('three.js')).seconds;
console.log(`wasm parse is ${(three / ours).toFixed(1)}× three.js BVHLoader on the same text in the same engine (target ≥ 10×)`);
if (sink === 0) console.log('(nothing parsed)');

// The wasm-bindgen package (www/pkg, what the page runs) timed in Node's V8 over every dataset-1
// file, in the line format of `mosig bench parse` and bench/parse_three.mjs (whose helpers it
// uses), next to three.js's BVHLoader on the same text in the same engine; then the page
// benchmarks in headless Chromium (tests/web/bench-page.mjs).
// Usage: node tests/web/bench.mjs [DATA_DIR]. Prints figures; never asserts on time.

import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';
import { fileURLToPath } from 'node:url';
import { dataset1Files, loadTexts, measure, threeParse, threeParseFk } from '../../bench/parse_three.mjs';
import { initSync, Clip, Workspace } from '../../www/pkg/motion_signatures.js';

const ROOT = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const wasm = fs.readFileSync(path.join(ROOT, 'www/pkg/motion_signatures_bg.wasm'));
initSync({ module: wasm });

const files = dataset1Files(process.argv[2] || path.join(ROOT, '../shared/data'));
const { texts, bytes } = loadTexts(files);
const encoder = new TextEncoder();
console.log(`www/pkg wasm: ${(wasm.length / 1024).toFixed(1)} KB raw, ${(zlib.gzipSync(wasm, { level: 9 }).length / 1024).toFixed(1)} KB gzipped`);
console.log(`BVH parse benchmark: ${files.length} dataset-1 files, ${(bytes / 1e6).toFixed(2)} MB (Node ${process.version})`);

// The page fetches files as bytes (ArrayBuffer), so the bytes path is the one it runs; the string
// path pays an extra UTF-16 → UTF-8 transcoding on the way in.
const encoded = texts.map((t) => encoder.encode(t));
const parse = (t) => { const c = Clip.parse(t); const n = c.frameCount; c.free(); return n; };
const parseBytes = (b) => { const c = Clip.fromBytes(b); const n = c.frameCount; c.free(); return n; };
const parseFk = (b) => { const c = Clip.fromBytes(b); const n = c.worldPositions().length; c.free(); return n; };
const ours = measure('parse', 'wasm-bindgen pkg, UTF-8 bytes (node)', encoded, parseBytes).seconds;
measure('parse', 'wasm-bindgen pkg, JS string (node)', texts, parse);
measure('parse+FK', 'wasm-bindgen pkg, bytes (node)', encoded, parseFk);
const warn = console.warn;
console.warn = () => {};
const three = measure('parse', 'three.js BVHLoader (node)', texts, threeParse, 3).seconds;
measure('parse+FK', 'three.js BVHLoader (node)', texts, threeParseFk, 3);
console.warn = warn;
console.log(`wasm parse from bytes is ${(three / ours).toFixed(1)}× three.js BVHLoader (target ≥ 10×)`);

// Cycles + features of the page's 90 locomotion clips (take 001), after parsing, in the page's API.
const locomotion = files.filter((f) => /dataset-1_(walk|walk-back|walk-left|walk-right|run|dash)_[a-z-]+_001\.bvh$/.test(f));
const blobs = locomotion.map((f) => new Uint8Array(fs.readFileSync(f)));
const times = [];
for (let run = 0; run < 3; run++) {
  const ws = new Workspace();
  const t0 = performance.now();
  for (let i = 0; i < blobs.length; i++) ws.addFile(path.basename(locomotion[i]), blobs[i]);
  times.push(performance.now() - t0);
  ws.free();
}
times.sort((a, b) => a - b);
console.log(`Workspace.addFile (parse + canonical + cycles + features) of ${blobs.length} clips: ${times[1].toFixed(0)} ms (median of 3)`);

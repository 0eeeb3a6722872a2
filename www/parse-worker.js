// A module worker that reads a large BVH file, parses it and finds its gait cycles (all in wasm),
// so that the page keeps drawing meanwhile; it answers with a short excerpt of the file for the
// page's own workspace. The file is read in slices straight into wasm memory, so its bytes exist
// once; they are freed, the excerpt kept, before the cycles are looked for. Messages in:
// `{ module, name, file, seconds }` (`file` a File or Blob); out: `{ stage, fraction }` while
// working (`fraction` of that stage done, null when unknown), then `{ info, excerpt, kept }` or
// `{ error }` (the engine's error: file, line, column, joint, problem).
import init, { FileBytes, Workspace } from './pkg/motion_signatures.js';

/** Bytes read from the file at a time. */
const SLICE = 8 * 1024 * 1024;

/** Byte offsets where each line of `bytes` starts, from `from` on. */
function lineStarts(bytes, from) {
  const starts = [from];
  for (let i = from; i < bytes.length; i++) if (bytes[i] === 10 && i + 1 < bytes.length) starts.push(i + 1);
  return starts;
}

/** Finds `word` (ASCII) in `bytes` from `from`; returns its offset or -1. */
function find(bytes, word, from = 0) {
  const codes = [...word].map((c) => c.charCodeAt(0));
  outer: for (let i = from; i + codes.length <= bytes.length; i++) {
    for (let k = 0; k < codes.length; k++) if (bytes[i + k] !== codes[k]) continue outer;
    return i;
  }
  return -1;
}

/**
 * The excerpt: the header and at most `count` frame lines from the middle of the motion, with the
 * frame count set to match. Returns `{ bytes, kept }` (the frames kept).
 */
function excerpt(bytes, count) {
  const motion = find(bytes, 'MOTION');
  const frameTime = find(bytes, 'Frame Time', motion);
  const framesAt = find(bytes, 'Frames', motion);
  const firstFrame = bytes.indexOf(10, frameTime) + 1;
  const starts = lineStarts(bytes, firstFrame).filter((s) => s < bytes.length && bytes[s] !== 10 && bytes[s] !== 13);
  const kept = Math.min(count, starts.length);
  const first = Math.floor((starts.length - kept) / 2);
  const end = first + kept < starts.length ? starts[first + kept] : bytes.length;
  const encoder = new TextEncoder();
  const head = bytes.subarray(0, framesAt);
  const framesLine = encoder.encode(`Frames: ${kept}\n`);
  const timeLine = bytes.subarray(frameTime, firstFrame);
  const body = bytes.subarray(starts[first], end);
  const out = new Uint8Array(head.length + framesLine.length + timeLine.length + body.length);
  out.set(head, 0);
  out.set(framesLine, head.length);
  out.set(timeLine, head.length + framesLine.length);
  out.set(body, head.length + framesLine.length + timeLine.length);
  return { bytes: out, kept };
}

/** Reads `file` into `bytes` (a FileBytes of its size) slice by slice, reporting the fraction read. */
async function read(memory, file, bytes) {
  for (let at = 0; at < file.size; at += SLICE) {
    const end = Math.min(file.size, at + SLICE);
    const slice = new Uint8Array(await file.slice(at, end).arrayBuffer());
    new Uint8Array(memory.buffer, bytes.ptr, bytes.length).set(slice, at);
    self.postMessage({ stage: 'reading', fraction: end / file.size });
  }
}

self.onmessage = async ({ data: { module, name, file, seconds } }) => {
  try {
    const { memory } = await init({ module_or_path: module });
    self.postMessage({ stage: 'reading', fraction: 0 });
    const bytes = new FileBytes(file.size);
    await read(memory, file, bytes);
    self.postMessage({ stage: 'parsing', fraction: 0 });
    const clip = bytes.parse(name, (fraction) => self.postMessage({ stage: 'parsing', fraction }));
    const cut = excerpt(new Uint8Array(memory.buffer, bytes.ptr, bytes.length), Math.round(seconds / clip.frameTime));
    bytes.free();
    self.postMessage({ stage: 'finding cycles', fraction: null });
    const ws = new Workspace();
    const info = ws.addClip(name, clip);
    ws.free();
    self.postMessage({ info, excerpt: cut.bytes, kept: cut.kept }, [cut.bytes.buffer]);
  } catch (e) {
    const { file: where, line, column, joint, problem, message } = e;
    self.postMessage({ error: { file: where ?? name, line, column, joint, problem: problem ?? message ?? String(e) } });
  }
};

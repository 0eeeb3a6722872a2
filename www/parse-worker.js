// A module worker that parses a large BVH file and finds its gait cycles (all in wasm), so that the
// page keeps drawing meanwhile; it answers with a short excerpt of the file for the page's own
// workspace. Messages in: `{ module, name, bytes, seconds }`; out: `{ stage }` while working, then
// `{ info, excerpt, kept }` or `{ error }` (the engine's error: file, line, column, problem).
import init, { Workspace } from './pkg/motion_signatures.js';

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

self.onmessage = async ({ data: { module, name, bytes, seconds } }) => {
  try {
    await init({ module_or_path: module });
    self.postMessage({ stage: 'parsing and finding cycles' });
    const ws = new Workspace();
    const info = ws.addFile(name, bytes);
    ws.free();
    self.postMessage({ stage: 'keeping an excerpt' });
    const cut = excerpt(bytes, Math.round(seconds / info.frameTime));
    self.postMessage({ info, excerpt: cut.bytes, kept: cut.kept }, [cut.bytes.buffer]);
  } catch (e) {
    const { file, line, column, joint, problem, message } = e;
    self.postMessage({ error: { file: file ?? name, line, column, joint, problem: problem ?? message ?? String(e) } });
  }
};

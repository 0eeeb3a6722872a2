// A web worker measuring the error/identity curve of a grid (model::identity, chosen on the
// grid's own people): two model builds per person, too slow for the page's thread. It reads the
// grid's snapshot bytes (`{ snapshot }`) and answers `{ choice }` or `{ error }`. It measures one
// person at a time: `{ pause: true }` makes it stop after the person under way and answer
// `{ paused: true }`, `{ resume: true }` makes it go on.
import init, { Evaluation } from './pkg/motion_signatures.js';

/** While paused: a promise that resolves on resume, with its `resume` function. */
let paused = null;

async function measure(snapshot) {
  await init();
  const evaluation = new Evaluation(snapshot);
  try {
    for (;;) {
      // A message (pause) is read between two people.
      await new Promise((r) => setTimeout(r, 0));
      while (paused) await paused;
      const choice = evaluation.identityStep();
      if (choice) return choice;
    }
  } finally {
    evaluation.free();
  }
}

self.onmessage = async ({ data }) => {
  if (data.pause) {
    if (!paused) {
      let resume;
      paused = new Promise((r) => { resume = r; });
      paused.resume = resume;
    }
    self.postMessage({ paused: true });
    return;
  }
  if (data.resume) {
    paused?.resume();
    paused = null;
    return;
  }
  try {
    self.postMessage({ choice: await measure(data.snapshot) });
  } catch (e) {
    self.postMessage({ error: e?.message ?? String(e) });
  }
};

// A web worker measuring the error/identity curve of a grid (model::identity, chosen on the
// grid's own people): two model builds per person, too slow for the page's thread. It reads the
// grid's snapshot bytes (`{ snapshot }`) and answers `{ choice }` or `{ error }`.
import init, { Evaluation } from './pkg/motion_signatures.js';

self.onmessage = async ({ data: { snapshot } }) => {
  try {
    await init();
    const evaluation = new Evaluation(snapshot);
    const choice = evaluation.identityChoice();
    evaluation.free();
    self.postMessage({ choice });
  } catch (e) {
    self.postMessage({ error: e?.message ?? String(e) });
  }
};

// The first screen's story: the two "try it" buttons, the file pickers as buttons, and the legend
// naming each figure colour.

import { $ } from './dom.js';
import { COLORS } from './grid.js';

/** What each colour of the figures means, in the legend's order. */
const MEANINGS = [
  ['real', 'recorded'],
  ['observed', 'observed (what the new person is learnt from)'],
  ['synth', 'synthesized'],
  ['mirrored', 'mirrored (walk-left ↔ walk-right)'],
  ['blend', 'blended style'],
  ['own', 'your data'],
];

/** Returns the CSS colour of a figure colour. */
export const cssColor = ([r, g, b]) => `rgb(${Math.round(r * 255)}, ${Math.round(g * 255)}, ${Math.round(b * 255)})`;

/** Fills the legend and wires "drop a walk" (opens the file picker) and "pick a style" (`ctx.selectTab`). */
export function wireStory(ctx) {
  $('legend').replaceChildren(...MEANINGS.map(([key, text]) => {
    const item = document.createElement('li');
    const swatch = document.createElement('span');
    swatch.className = 'swatch';
    swatch.style.background = cssColor(COLORS[key]);
    item.append(swatch, document.createTextNode(text));
    return item;
  }));
  // The pickers are buttons (reachable by keyboard) that open the hidden file inputs.
  $('choose-files').addEventListener('click', () => $('pick-files').click());
  $('choose-folder').addEventListener('click', () => $('pick-folder').click());
  $('drop-zone').addEventListener('keydown', (e) => {
    if (e.target === $('drop-zone') && (e.key === 'Enter' || e.key === ' ')) {
      e.preventDefault();
      $('pick-files').click();
    }
  });
  $('try-drop').addEventListener('click', () => {
    $('drop-role').value = 'person';
    $('pick-files').click();
  });
  $('try-hold-out').addEventListener('click', () => {
    ctx.selectTab('person');
    $('held-out').focus();
    $('held-out').scrollIntoView({ block: 'center' });
  });
}

// The keyboard shortcuts, listed by the `?` key (and the "keys" button) in a dialog.

import { $ } from './dom.js';

/** Every shortcut of the page: [keys, what they do]. */
export const SHORTCUTS = [
  ['space', 'play / pause'],
  ['← / →', 'previous / next frame'],
  ['+ / −', 'faster / slower (0.1× to 3×)'],
  ['L', 'loop on / off'],
  ['F', 'frame all figures'],
  ['G', 'grid or focus view (a person selected)'],
  ['O', 'focus view: recorded and synthesized overlaid'],
  ['S', 'focus view: seen from the side'],
  ['arrows, + / − on the figures', 'orbit, zoom (the canvas focused)'],
  ['Tab / Shift+Tab', 'next / previous control'],
  ['?', 'this list'],
  ['Esc', 'close this list'],
];

/** Fills the shortcuts dialog and opens it on `?` (closes on Esc, its button, or `?` again). */
export function wireShortcuts() {
  const dialog = $('shortcuts');
  const list = $('shortcut-list');
  list.replaceChildren(...SHORTCUTS.flatMap(([keys, what]) => {
    const dt = document.createElement('dt');
    dt.textContent = keys;
    const dd = document.createElement('dd');
    dd.textContent = what;
    return [dt, dd];
  }));
  const toggle = () => (dialog.open ? dialog.close() : dialog.showModal());
  $('show-keys').addEventListener('click', toggle);
  $('close-keys').addEventListener('click', () => dialog.close());
  window.addEventListener('keydown', (e) => {
    const t = e.target;
    if (e.key !== '?' || t instanceof HTMLInputElement || t instanceof HTMLTextAreaElement) return;
    e.preventDefault();
    toggle();
  });
}

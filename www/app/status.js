// Progress while loading, the status line, and the list of errors next to the drop zone.

import { ErrorList } from '../drop.js';
import { $ } from './dom.js';

/** Sets a loading step's text (`step`: files, cycles, model) and optionally the progress bar. */
export function progress(step, text, fraction) {
  $(`step-${step}`).querySelector('span').textContent = text;
  if (fraction !== undefined) $('progress').value = fraction;
}

/** Shows one line of status text. */
export function status(text) {
  $('status').textContent = text;
}

/** The readable errors (file, line, problem) beside the drop zone. */
export const errors = new ErrorList($('errors'));

/** Runs an action; any thrown error is listed next to the drop zone and nothing else changes. */
export function guarded(label, fn) {
  try {
    return fn();
  } catch (e) {
    errors.add(e, label);
    return undefined;
  }
}

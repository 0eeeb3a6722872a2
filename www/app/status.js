// Progress while loading, the status line, and the list of errors next to the drop zone.

import { ErrorList } from '../drop.js';
import { $ } from './dom.js';

/** Sets a loading step's text (`step`: files, cycles, model) and optionally the progress bar. */
export function progress(step, text, fraction) {
  $(`step-${step}`).querySelector('span').textContent = text;
  if (fraction !== undefined) $('progress').value = fraction;
}

/**
 * Shows the drop's progress bar (`#big-file`, with its cancel): `text` and `fraction` done (null:
 * under way, no measure); `text` null hides it.
 */
export function dropProgress(text, fraction = null) {
  $('big-file').hidden = text === null;
  if (text === null) return;
  $('big-file-text').textContent = text;
  const bar = $('big-file-progress');
  if (fraction === null) bar.removeAttribute('value');
  else bar.value = fraction;
}

/** Shows one line of status text. */
export function status(text) {
  $('status').textContent = text;
}

/**
 * The readable errors (file, line, problem) beside the drop zone: the newest at the top, scrolled
 * into view. Each error belongs to the state it describes (its `scope`, such as 'pattern' or
 * 'your data'), and `clear(scope)` removes those errors once that state is gone or redone.
 */
class PageErrors {
  constructor(element) {
    this.element = element;
    this.list = new ErrorList(element);
  }

  /** Removes the errors of `scope`, or every error without one. */
  clear(scope) {
    if (scope === undefined) {
      this.list.clear();
      return;
    }
    for (const item of [...this.element.children]) if (item.dataset.scope === scope) item.remove();
  }

  /** Adds one error at the top (see `ErrorList.add`), as part of `scope`. */
  add(error, fallbackFile = '', scope = '') {
    const item = this.list.add(error, fallbackFile);
    item.dataset.scope = scope;
    this.element.prepend(item);
    item.scrollIntoView({ block: 'nearest' });
    return item;
  }
}

/** The errors beside the drop zone. */
export const errors = new PageErrors($('errors'));

/**
 * Runs an action; any thrown error is listed next to the drop zone (as part of `scope`, by default
 * the label) and nothing else changes.
 */
export function guarded(label, fn, scope = label) {
  try {
    return fn();
  } catch (e) {
    errors.add(e, label, scope);
    return undefined;
  }
}

// Small DOM helpers shared by the panels (text only, never markup).

/** Returns the element with id `id`. */
export const $ = (id) => document.getElementById(id);

/** Fills a <select> with `values` (text and value alike), `selected` chosen, an optional blank first. */
export function fillSelect(select, values, selected, blank = null) {
  select.replaceChildren();
  if (blank !== null) select.append(new Option(blank, ''));
  for (const v of values) select.append(new Option(v, v, false, v === selected));
}

/** Resolves after the browser had a turn (to paint, or to run other tasks). */
export const nextTask = () => new Promise((resolve) => setTimeout(resolve, 0));

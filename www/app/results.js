// Result tables of the panels: numbers and verdict cells (text only), and BVH download buttons.

import { fillTable } from '../plots.js';
import { guarded } from './status.js';
import { page } from './state.js';

/** A table cell with a verdict mark and a class saying whether it is right. */
export function verdictCell(ok, text) {
  return { text: `${ok ? '✓' : '✗'} ${text}`, cls: ok ? 'good' : 'bad' };
}

/** Fills a results table; cells are text, numbers or `verdictCell`s. */
export function fillResults(table, columns, rows) {
  fillTable(table, columns, rows.map((r) => r.map((v) => (v && typeof v === 'object' && 'text' in v ? v.text : v))));
  rows.forEach((r, i) => r.forEach((v, j) => {
    if (v && typeof v === 'object' && v.cls) table.tBodies[0].rows[i].cells[j].classList.add(v.cls);
  }));
}

/** Puts a button into `cell` that downloads engine motion `id` as BVH file `name`. */
export function addDownload(cell, id, name) {
  const button = document.createElement('button');
  button.type = 'button';
  button.textContent = 'BVH';
  button.title = `Download ${name}`;
  button.addEventListener('click', () => guarded(name, () => {
    const text = page.ws.exportBvh(id);
    const url = URL.createObjectURL(new Blob([text], { type: 'text/plain' }));
    const a = document.createElement('a');
    a.href = url;
    a.download = name;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 1000);
  }));
  cell.replaceChildren(button);
}

/** Returns text fit for a file name (runs of other characters than word characters and '-' → '_'). */
export const fileSafe = (text) => text.replace(/[^\w-]+/g, '_');

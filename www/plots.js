// SVG plots and HTML tables built with DOM calls (labels always as text nodes).

const SVG = 'http://www.w3.org/2000/svg';
const COLORS = ['#e6b85a', '#6cb6ff', '#ff7b72', '#7ee787', '#d2a8ff', '#ffa657'];

function el(name, attrs = {}, text = null) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  if (text !== null) node.textContent = text;
  return node;
}

function frame(svg, width, height, title) {
  svg.replaceChildren();
  svg.setAttribute('viewBox', `0 0 ${width} ${height}`);
  svg.setAttribute('role', 'img');
  svg.append(el('title', {}, title));
  svg.append(el('text', { x: 8, y: 16, class: 'plot-title' }, title));
}

/**
 * Plots mode singular-value spectra, each normalised to its largest value, on a log scale:
 * `modes` = [{ name, values }].
 */
export function spectrumPlot(svg, modes, title = 'Mode singular values (relative)') {
  const W = 360;
  const H = 220;
  const m = { l: 40, r: 10, t: 26, b: 28 };
  frame(svg, W, H, title);
  const n = Math.max(2, ...modes.map((d) => d.values.length));
  const floor = 1e-4;
  const x = (i) => m.l + (i / (n - 1)) * (W - m.l - m.r);
  const y = (v) => m.t + (Math.log10(Math.max(v, floor)) / Math.log10(floor)) * (H - m.t - m.b);
  for (const p of [1, 1e-1, 1e-2, 1e-3, 1e-4]) {
    svg.append(el('line', { x1: m.l, x2: W - m.r, y1: y(p), y2: y(p), class: 'plot-grid' }));
    svg.append(el('text', { x: m.l - 4, y: y(p) + 4, class: 'plot-tick', 'text-anchor': 'end' }, p >= 0.1 ? String(p) : `1e${Math.log10(p)}`));
  }
  svg.append(el('text', { x: W / 2, y: H - 6, class: 'plot-tick', 'text-anchor': 'middle' }, 'index'));
  modes.forEach((mode, k) => {
    const top = mode.values[0] || 1;
    const pts = mode.values.map((v, i) => `${x(i).toFixed(1)},${y(v / top).toFixed(1)}`).join(' ');
    const color = COLORS[k % COLORS.length];
    svg.append(el('polyline', { points: pts, fill: 'none', stroke: color, 'stroke-width': 2 }));
    mode.values.forEach((v, i) => svg.append(el('circle', { cx: x(i), cy: y(v / top), r: 2.5, fill: color })));
    svg.append(el('text', { x: W - m.r - 4, y: m.t + 12 + 14 * k, fill: color, class: 'plot-legend', 'text-anchor': 'end' }, `${mode.name} (${mode.values.length})`));
  });
}

/** Scatters labelled points `[{ x, y, label, highlight }]` (e.g. the first two coordinates of P). */
export function scatterPlot(svg, points, title) {
  const W = 360;
  const H = 260;
  const m = { l: 16, r: 16, t: 28, b: 16 };
  frame(svg, W, H, title);
  if (points.length === 0) return;
  const xs = points.map((p) => p.x);
  const ys = points.map((p) => p.y);
  const [x0, x1] = [Math.min(...xs), Math.max(...xs)];
  const [y0, y1] = [Math.min(...ys), Math.max(...ys)];
  const sx = (v) => m.l + ((v - x0) / (x1 - x0 || 1)) * (W - m.l - m.r - 70);
  const sy = (v) => H - m.b - ((v - y0) / (y1 - y0 || 1)) * (H - m.t - m.b);
  for (const p of points) {
    const color = p.highlight ? COLORS[2] : COLORS[1];
    svg.append(el('circle', { cx: sx(p.x), cy: sy(p.y), r: p.highlight ? 5 : 3.5, fill: color }));
    svg.append(el('text', { x: sx(p.x) + 6, y: sy(p.y) + 4, class: 'plot-label' }, p.label));
  }
}

/** Fills a <table> with a header row and body rows (cells as text; numbers formatted to `digits`). */
export function fillTable(table, columns, rows, digits = 2) {
  table.replaceChildren();
  const head = table.createTHead().insertRow();
  for (const c of columns) {
    const th = document.createElement('th');
    th.textContent = c;
    head.append(th);
  }
  const body = table.createTBody();
  for (const row of rows) {
    const tr = body.insertRow();
    for (const value of row) {
      const td = tr.insertCell();
      if (typeof value === 'number') {
        td.textContent = Number.isFinite(value) ? value.toFixed(digits) : '–';
        td.className = 'num';
      } else td.textContent = value ?? '';
    }
  }
}

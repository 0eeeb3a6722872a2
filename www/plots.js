// SVG plots and HTML tables built with DOM calls (labels always as text nodes). Plots have axes
// with ticks and values, a title on each axis saying what it measures, point labels placed
// where they overlap nothing (else left to the point's hover text), and hover values.

const SVG = 'http://www.w3.org/2000/svg';
const COLORS = ['#e6b85a', '#6cb6ff', '#ff7b72', '#7ee787', '#d2a8ff', '#ffa657'];

function el(name, attrs = {}, text = null) {
  const node = document.createElementNS(SVG, name);
  for (const [k, v] of Object.entries(attrs)) node.setAttribute(k, String(v));
  if (text !== null) node.textContent = text;
  return node;
}

/** Appends a hover text (an SVG <title>, which browsers show as a tooltip) to `node`. */
function hover(node, text) {
  node.append(el('title', {}, text));
  return node;
}

function frame(svg, width, height, title) {
  svg.replaceChildren();
  svg.setAttribute('viewBox', `0 0 ${width} ${height}`);
  svg.setAttribute('role', 'img');
  svg.setAttribute('aria-label', title);
  svg.append(el('title', {}, title));
  svg.append(el('text', { x: 8, y: 16, class: 'plot-title' }, title));
}

/** Returns about `count` round tick values covering [lo, hi]. */
export function niceTicks(lo, hi, count = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / count;
  const mag = 10 ** Math.floor(Math.log10(raw));
  const step = [1, 2, 2.5, 5, 10].map((f) => f * mag).find((s) => s >= raw);
  const ticks = [];
  for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
  // At least three values on an axis, so that its scale reads.
  return ticks.length < 3 && count < 40 ? niceTicks(lo, hi, count * 2) : ticks;
}

/** Formats a tick value with as few digits as its step needs. */
const tickText = (v, step) => v.toFixed(Math.max(0, -Math.floor(Math.log10(step || 1) + 1e-9)));

/** Draws an x axis at `y0` and a y axis at `x0` with ticks, grid lines and axis titles. */
function axes(svg, { sx, sy, xTicks, yTicks, box, xTitle, yTitle, xText = tickText, yText = tickText }) {
  const [l, t, r, b] = box;
  const xStep = xTicks[1] - xTicks[0];
  const yStep = yTicks[1] - yTicks[0];
  for (const v of xTicks) {
    svg.append(el('line', { x1: sx(v), x2: sx(v), y1: t, y2: b, class: 'plot-grid' }));
    svg.append(el('text', { x: sx(v), y: b + 12, class: 'plot-tick', 'text-anchor': 'middle' }, xText(v, xStep)));
  }
  for (const v of yTicks) {
    svg.append(el('line', { x1: l, x2: r, y1: sy(v), y2: sy(v), class: 'plot-grid' }));
    svg.append(el('text', { x: l - 4, y: sy(v) + 3, class: 'plot-tick', 'text-anchor': 'end' }, yText(v, yStep)));
  }
  svg.append(el('line', { x1: l, x2: r, y1: b, y2: b, class: 'plot-axis' }));
  svg.append(el('line', { x1: l, x2: l, y1: t, y2: b, class: 'plot-axis' }));
  svg.append(el('text', { x: (l + r) / 2, y: b + 26, class: 'plot-axis-title', 'text-anchor': 'middle' }, xTitle));
  svg.append(el('text', { x: 0, y: 0, class: 'plot-axis-title', 'text-anchor': 'middle', transform: `translate(11 ${(t + b) / 2}) rotate(-90)` }, yTitle));
}

/**
 * Plots mode singular-value spectra, each normalised to its largest value, on a log scale:
 * `modes` = [{ name, values }].
 */
export function spectrumPlot(svg, modes, title = 'Singular values of each mode') {
  const W = 380;
  const H = 260;
  const box = [52, 26, W - 12, H - 40];
  frame(svg, W, H, title);
  const n = Math.max(2, ...modes.map((d) => d.values.length));
  const floor = 1e-4;
  const sx = (i) => box[0] + ((i - 1) / (n - 1)) * (box[2] - box[0]);
  const sy = (v) => box[1] + (Math.log10(Math.max(v, floor)) / Math.log10(floor)) * (box[3] - box[1]);
  const xTicks = niceTicks(1, n, 6).filter((v) => Number.isInteger(v) && v >= 1);
  axes(svg, {
    sx, sy, box, xTicks, yTicks: [1, 1e-1, 1e-2, 1e-3, 1e-4],
    xTitle: 'component k', yTitle: 'σₖ / σ₁ (log scale)',
    yText: (v) => (v >= 0.01 ? String(v) : `1e${Math.round(Math.log10(v))}`),
  });
  modes.forEach((mode, k) => {
    const top = mode.values[0] || 1;
    const pts = mode.values.map((v, i) => `${sx(i + 1).toFixed(1)},${sy(v / top).toFixed(1)}`).join(' ');
    const color = COLORS[k % COLORS.length];
    svg.append(el('polyline', { points: pts, fill: 'none', stroke: color, 'stroke-width': 2 }));
    mode.values.forEach((v, i) => svg.append(hover(el('circle', { cx: sx(i + 1), cy: sy(v / top), r: 3, fill: color, class: 'plot-point' }),
      `${mode.name} mode, component ${i + 1}: σ = ${v.toPrecision(3)}, ${(v / top).toPrecision(3)} of σ₁`)));
    svg.append(el('text', { x: box[2] - 4, y: box[1] + 12 + 14 * k, fill: color, class: 'plot-legend', 'text-anchor': 'end' }, `${mode.name} (${mode.values.length} components)`));
  });
}

/**
 * Scatters labelled points `[{ x, y, label, highlight }]` (e.g. the first two coordinates of P),
 * with axis titles `xTitle` and `yTitle` saying what the coordinates are.
 */
export function scatterPlot(svg, points, title, { xTitle = 'coordinate 1', yTitle = 'coordinate 2' } = {}) {
  const W = 380;
  const H = 280;
  const box = [52, 26, W - 14, H - 40];
  frame(svg, W, H, title);
  if (points.length === 0) return;
  const pad = (lo, hi) => {
    const d = (hi - lo || Math.abs(hi) || 1) * 0.08;
    return [lo - d, hi + d];
  };
  const [x0, x1] = pad(Math.min(...points.map((p) => p.x)), Math.max(...points.map((p) => p.x)));
  const [y0, y1] = pad(Math.min(...points.map((p) => p.y)), Math.max(...points.map((p) => p.y)));
  const sx = (v) => box[0] + ((v - x0) / (x1 - x0)) * (box[2] - box[0]);
  const sy = (v) => box[3] - ((v - y0) / (y1 - y0)) * (box[3] - box[1]);
  axes(svg, { sx, sy, box, xTicks: niceTicks(x0, x1, 5), yTicks: niceTicks(y0, y1, 4), xTitle, yTitle });
  const placed = labelPlaces(points.map((p) => [sx(p.x), sy(p.y)]), points.map((p) => p.label), box);
  points.forEach((p, i) => {
    const color = p.highlight ? COLORS[2] : COLORS[1];
    svg.append(hover(el('circle', { cx: sx(p.x), cy: sy(p.y), r: p.highlight ? 5 : 3.5, fill: color, class: 'plot-point' }),
      `${p.label}: (${p.x.toFixed(3)}, ${p.y.toFixed(3)})`));
    if (placed[i]) svg.append(el('text', { ...placed[i], class: 'plot-label' }, p.label));
  });
}

/** Estimated width of a 10-px plot label (px). */
const labelWidth = (text) => 5.6 * text.length + 2;

/**
 * Places a label beside each point `[x, y]` (right, left, above or below, centred or to one side)
 * where it overlaps no other label, no point and stays inside `box`; returns text attributes per
 * point, or null where none fits (the point's hover text still names it).
 */
function labelPlaces(xy, texts, box) {
  const boxes = xy.map(([x, y]) => [x - 4, y - 4, x + 4, y + 4]);
  const hit = (b) => b[0] < box[0] || b[2] > box[2] + 10 || b[1] < box[1] - 6 || b[3] > box[3]
    || boxes.some((o) => b[0] < o[2] && o[0] < b[2] && b[1] < o[3] && o[1] < b[3]);
  return xy.map(([x, y], i) => {
    const w = labelWidth(texts[i]);
    const h = 11;
    const tries = [
      [[x + 6, y - h / 2, x + 6 + w, y + h / 2], { x: x + 6, y: y + 3.5 }],
      [[x - 6 - w, y - h / 2, x - 6, y + h / 2], { x: x - 6, y: y + 3.5, 'text-anchor': 'end' }],
      [[x - w / 2, y - 6 - h, x + w / 2, y - 6], { x, y: y - 8, 'text-anchor': 'middle' }],
      [[x - w / 2, y + 6, x + w / 2, y + 6 + h], { x, y: y + 15, 'text-anchor': 'middle' }],
      // Above or below, running off to one side (a point near the plot's edge).
      [[x - 4, y - 6 - h, x - 4 + w, y - 6], { x: x - 4, y: y - 8 }],
      [[x + 4 - w, y - 6 - h, x + 4, y - 6], { x: x + 4, y: y - 8, 'text-anchor': 'end' }],
      [[x - 4, y + 6, x - 4 + w, y + 6 + h], { x: x - 4, y: y + 15 }],
      [[x + 4 - w, y + 6, x + 4, y + 6 + h], { x: x + 4, y: y + 15, 'text-anchor': 'end' }],
    ];
    const fit = tries.find(([b]) => !hit(b));
    if (!fit) return null;
    boxes.push(fit[0]);
    return fit[1];
  });
}

/** Fills a <table> with a header row and body rows (cells as text; numbers formatted to `digits`). */
export function fillTable(table, columns, rows, digits = 2) {
  table.replaceChildren();
  const head = table.createTHead().insertRow();
  for (const c of columns) {
    const th = document.createElement('th');
    th.textContent = c;
    th.scope = 'col';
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

// Text labels over the canvas: DOM spans (text only) that follow points of the 3-D scene. Where
// two would overlap, the one of lower priority is left out for that frame, so labels never cover
// one another however the camera moves.

/** A set of labels in one host element. */
export class Labels {
  constructor(host) {
    this.host = host;
    /** @type {{ span: HTMLElement, pos: number[], priority: number, below: boolean, w: number, h: number }[]} */
    this.nodes = [];
  }

  /** Removes every label. */
  clear() {
    this.host.replaceChildren();
    this.nodes.length = 0;
  }

  /**
   * Adds label `text` at scene point `pos` (cm), centred on it or hanging `below` it; higher
   * `priority` wins where labels overlap.
   */
  add(text, pos, cls = '', priority = 0, below = false) {
    const span = document.createElement('span');
    span.textContent = text;
    if (cls) span.className = cls;
    this.host.append(span);
    if (below) span.classList.add('below');
    this.nodes.push({ span, pos, priority, below, w: 0, h: 0 });
  }

  /** Places the labels where `viewProjection` puts their points on a `width` × `height` canvas. */
  place(viewProjection, width, height) {
    const m = viewProjection;
    const shown = [];
    const order = this.nodes.map((n, i) => [n, i]).sort((a, b) => b[0].priority - a[0].priority || a[1] - b[1]);
    for (const [n] of order) {
      const [x, y, z] = n.pos;
      const w = m[3] * x + m[7] * y + m[11] * z + m[15];
      const sx = (((m[0] * x + m[4] * y + m[8] * z + m[12]) / w + 1) / 2) * width;
      const sy = ((1 - (m[1] * x + m[5] * y + m[9] * z + m[13]) / w) / 2) * height;
      if (w <= 0 || sx < 0 || sx > width || sy < 0 || sy > height) {
        n.span.hidden = true;
        continue;
      }
      if (n.w === 0) {
        n.span.hidden = false;
        n.w = n.span.offsetWidth;
        n.h = n.span.offsetHeight;
      }
      // Centred on the point, or hanging below it (the CSS translates the spans so), 2 px apart at least.
      const top = n.below ? sy : sy - n.h / 2;
      const box = [sx - n.w / 2 - 1, top - 1, sx + n.w / 2 + 1, top + n.h + 1];
      const hit = shown.some((b) => box[0] < b[2] && b[0] < box[2] && box[1] < b[3] && b[1] < box[3]);
      n.span.hidden = hit;
      if (hit) continue;
      shown.push(box);
      n.span.style.left = `${sx.toFixed(1)}px`;
      n.span.style.top = `${sy.toFixed(1)}px`;
    }
  }
}

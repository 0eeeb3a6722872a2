// <motion-figure src="walk.bvh"></motion-figure>: one animated stick figure for tutorial pages.
//
//   <script type="module" src="motion-figure.js"></script>
//   <motion-figure src="data/dataset-1_walk_happy_001.bvh" speed="1"></motion-figure>
//
// Attributes: `src` (BVH URL), `speed` (playback rate, default 1), `color` (CSS hex, #rrggbb),
// `cycle` (present: loop the clip's representative gait cycle on the spot instead of the clip).
// Property: `figure = { positions, parents, frameTime }` shows motion computed elsewhere (for
// example a synthesized one from motion-signatures.js). Drag to orbit, wheel to zoom. Fires
// `load` when the motion is shown and `error` (detail: the Error) when it cannot be.

import { fetchBvh, fetchCycle, canonicalSkeleton, inPlace } from './motion-signatures.js';
import { StickRenderer } from './render.js';
import { OrbitCamera } from './camera.js';
import { Figure, Scene, visibleBones } from './figures.js';

const STYLE = ':host { display: inline-block; width: 320px; height: 320px; position: relative; }'
  + ' canvas { width: 100%; height: 100%; display: block; border-radius: 6px; touch-action: none; }'
  + ' p { position: absolute; inset: auto 8px 8px 8px; margin: 0; color: #ff7b72; font: 12px system-ui, sans-serif; }';

function hexColor(text) {
  const m = /^#?([0-9a-f]{6})$/i.exec(text || '');
  if (!m) return [0.9, 0.75, 0.35];
  const v = parseInt(m[1], 16);
  return [(v >> 16) / 255, ((v >> 8) & 255) / 255, (v & 255) / 255];
}

export class MotionFigure extends HTMLElement {
  static observedAttributes = ['src', 'speed', 'color', 'cycle'];

  constructor() {
    super();
    const root = this.attachShadow({ mode: 'open' });
    const sheet = new CSSStyleSheet();
    sheet.replaceSync(STYLE);
    root.adoptedStyleSheets = [sheet];
    this.canvas = document.createElement('canvas');
    this.message = document.createElement('p');
    root.append(this.canvas, this.message);
    this.scene = new Scene();
    this.camera = new OrbitCamera();
    this.camera.attach(this.canvas);
    this.renderer = null;
    try {
      this.renderer = new StickRenderer(this.canvas);
    } catch (e) {
      this.initError = e;
    }
    this.raf = 0;
    this.start = 0;
  }

  connectedCallback() {
    if (this.initError) {
      this.fail(this.initError);
      return;
    }
    const loop = (now) => {
      this.draw(now);
      this.raf = requestAnimationFrame(loop);
    };
    this.raf = requestAnimationFrame(loop);
  }

  disconnectedCallback() {
    cancelAnimationFrame(this.raf);
  }

  attributeChangedCallback(name) {
    if ((name === 'src' || name === 'cycle') && this.getAttribute('src')) this.load(this.getAttribute('src'));
    if (name === 'color') for (const f of this.scene.figures) f.color = hexColor(this.getAttribute('color'));
  }

  async load(url) {
    try {
      const href = new URL(url, document.baseURI).href;
      if (this.hasAttribute('cycle')) {
        const loop = await fetchCycle(href);
        this.figure = { positions: inPlace(loop), parents: canonicalSkeleton().parents, frameTime: loop.frameTime };
        return;
      }
      const clip = await fetchBvh(href);
      // The canonical skeleton when the rig maps onto it, else the file's own joints.
      const shown = clip.canonical || clip;
      this.figure = { positions: shown.positions, parents: shown.parents, frameTime: clip.frameTime };
    } catch (e) {
      this.fail(e);
    }
  }

  fail(error) {
    this.message.textContent = error && error.message ? error.message : String(error);
    this.dispatchEvent(new CustomEvent('error', { detail: error }));
  }

  /** Shows motion given as `{ positions, parents, frameTime }` and frames the camera on it. */
  set figure({ positions, parents, frameTime }) {
    const figure = new Figure({
      positions, parents, frameTime,
      bones: visibleBones(positions, parents),
      color: hexColor(this.getAttribute('color')),
    });
    this.scene.figures = [figure];
    const lo = [Infinity, Infinity, Infinity];
    const hi = [-Infinity, -Infinity, -Infinity];
    for (let i = 0; i < positions.length; i += 3) {
      for (let k = 0; k < 3; k++) {
        lo[k] = Math.min(lo[k], positions[i + k]);
        hi[k] = Math.max(hi[k], positions[i + k]);
      }
    }
    // Frame the body (its height), then follow its root over the ground while it plays.
    this.camera.target = lo.map((v, k) => (v + hi[k]) / 2);
    this.camera.distance = 2.6 * Math.max(hi[1] - lo[1], 50);
    this.follow = new Float32Array(3);
    this.renderer?.setGrid([lo[0] - 50, lo[2] - 50, hi[0] + 50, hi[2] + 50], 50);
    this.message.textContent = '';
    this.start = performance.now();
    this.dispatchEvent(new Event('load'));
  }

  draw(now) {
    if (!this.renderer) return;
    const speed = Number(this.getAttribute('speed') || 1);
    const t = ((now - this.start) / 1000) * (Number.isFinite(speed) ? speed : 1);
    const figure = this.scene.figures[0];
    if (figure) {
      figure.jointAt(figure.frameAt(t), 0, this.follow, 0);
      this.camera.target[0] += (this.follow[0] - this.camera.target[0]) * 0.2;
      this.camera.target[2] += (this.follow[2] - this.camera.target[2]) * 0.2;
    }
    this.renderer.draw(this.camera, ...this.scene.pack(t));
  }
}

if (!customElements.get('motion-figure')) customElements.define('motion-figure', MotionFigure);

// Column-major 4x4 matrices (as WebGL expects) and an orbit camera with zoom and pan.

/** Returns a × b (column-major). */
export function multiply(a, b) {
  const out = new Float32Array(16);
  for (let c = 0; c < 4; c++) {
    for (let r = 0; r < 4; r++) {
      let s = 0;
      for (let k = 0; k < 4; k++) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  }
  return out;
}

/** Returns a perspective projection (vertical field of view in radians). */
export function perspective(fovy, aspect, near, far) {
  const f = 1 / Math.tan(fovy / 2);
  const nf = 1 / (near - far);
  return new Float32Array([f / aspect, 0, 0, 0, 0, f, 0, 0, 0, 0, (far + near) * nf, -1, 0, 0, 2 * far * near * nf, 0]);
}

/** Returns the view matrix of an eye looking at `target` with +Y up. */
export function lookAt(eye, target, up = [0, 1, 0]) {
  let z = [eye[0] - target[0], eye[1] - target[1], eye[2] - target[2]];
  const zl = Math.hypot(...z) || 1;
  z = z.map((v) => v / zl);
  let x = [up[1] * z[2] - up[2] * z[1], up[2] * z[0] - up[0] * z[2], up[0] * z[1] - up[1] * z[0]];
  const xl = Math.hypot(...x) || 1;
  x = x.map((v) => v / xl);
  const y = [z[1] * x[2] - z[2] * x[1], z[2] * x[0] - z[0] * x[2], z[0] * x[1] - z[1] * x[0]];
  const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  return new Float32Array([x[0], y[0], z[0], 0, x[1], y[1], z[1], 0, x[2], y[2], z[2], 0, -dot(x, eye), -dot(y, eye), -dot(z, eye), 1]);
}

/**
 * An orbit camera around `target` (centimetres, Y up): yaw/pitch in radians, distance in cm.
 * Mouse: left drag orbits, right or shift drag pans, wheel zooms; touch: one finger orbits, two
 * pinch; keys on the focused element: arrows orbit, +/− zoom.
 */
export class OrbitCamera {
  constructor({ target = [0, 90, 0], distance = 600, yaw = 0.6, pitch = 0.25 } = {}) {
    this.target = [...target];
    this.distance = distance;
    this.yaw = yaw;
    this.pitch = pitch;
    this.fovy = (40 * Math.PI) / 180;
  }

  /** Returns the eye position in world coordinates. */
  eye() {
    const c = Math.cos(this.pitch);
    return [
      this.target[0] + this.distance * c * Math.sin(this.yaw),
      this.target[1] + this.distance * Math.sin(this.pitch),
      this.target[2] + this.distance * c * Math.cos(this.yaw),
    ];
  }

  /** Returns projection × view for a viewport of this aspect ratio. */
  viewProjection(aspect) {
    const near = Math.max(1, this.distance / 100);
    return multiply(perspective(this.fovy, aspect, near, this.distance * 20 + 5000), lookAt(this.eye(), this.target));
  }

  /**
   * Sets the distance so that box `[x0, y0, z0, x1, y1, z1]` (cm) just fits a viewport of `aspect`,
   * within `margin` of its edges (in normalised device units), looking at the box's centre.
   */
  fit([x0, y0, z0, x1, y1, z1], aspect, margin = 0.04) {
    this.target = [(x0 + x1) / 2, (y0 + y1) / 2, (z0 + z1) / 2];
    const corners = [];
    for (const x of [x0, x1]) for (const y of [y0, y1]) for (const z of [z0, z1]) corners.push([x, y, z]);
    const fits = () => {
      const m = this.viewProjection(aspect);
      return corners.every(([x, y, z]) => {
        const w = m[3] * x + m[7] * y + m[11] * z + m[15];
        const limit = (1 - margin) * w;
        return w > 0 && Math.abs(m[0] * x + m[4] * y + m[8] * z + m[12]) <= limit && Math.abs(m[1] * x + m[5] * y + m[9] * z + m[13]) <= limit;
      });
    };
    let [near, far] = [50, 200000];
    for (let k = 0; k < 40; k++) {
      this.distance = (near + far) / 2;
      if (fits()) far = this.distance;
      else near = this.distance;
    }
    this.distance = far;
  }

  orbit(dx, dy) {
    this.yaw -= dx * 0.008;
    this.pitch = Math.min(1.45, Math.max(-0.2, this.pitch + dy * 0.008));
  }

  zoom(factor) {
    this.distance = Math.min(200000, Math.max(50, this.distance * factor));
  }

  /** Moves the target in the view plane by a drag of (dx, dy) pixels on a canvas `height` tall. */
  pan(dx, dy, height) {
    const scale = (2 * this.distance * Math.tan(this.fovy / 2)) / Math.max(1, height);
    const right = [Math.cos(this.yaw), 0, -Math.sin(this.yaw)];
    const up = [-Math.sin(this.pitch) * Math.sin(this.yaw), Math.cos(this.pitch), -Math.sin(this.pitch) * Math.cos(this.yaw)];
    for (let i = 0; i < 3; i++) this.target[i] += (-dx * right[i] + dy * up[i]) * scale;
  }

  /**
   * Wires mouse, wheel, touch and keyboard input on `element`: one finger orbits, two pinch to
   * zoom (and pan with their midpoint); with the element focused, arrow keys orbit, +/− zoom.
   */
  attach(element) {
    /** Active pointers: id → [x, y]. */
    const pointers = new Map();
    let mode = 'orbit';
    let pinch = null;
    const spread = () => {
      const [a, b] = [...pointers.values()];
      return { d: Math.hypot(a[0] - b[0], a[1] - b[1]), mid: [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2] };
    };
    element.addEventListener('contextmenu', (e) => e.preventDefault());
    element.addEventListener('pointerdown', (e) => {
      pointers.set(e.pointerId, [e.clientX, e.clientY]);
      mode = e.button === 2 || e.shiftKey ? 'pan' : 'orbit';
      pinch = pointers.size === 2 ? spread() : null;
      // Keeps the drag when it leaves the element (a pointer the browser does not know is left be).
      try {
        element.setPointerCapture(e.pointerId);
      } catch {
        /* not an active pointer */
      }
    });
    element.addEventListener('pointermove', (e) => {
      const last = pointers.get(e.pointerId);
      if (!last) return;
      pointers.set(e.pointerId, [e.clientX, e.clientY]);
      if (pointers.size === 2 && pinch) {
        const now = spread();
        if (now.d > 0 && pinch.d > 0) this.zoom(pinch.d / now.d);
        this.pan(now.mid[0] - pinch.mid[0], now.mid[1] - pinch.mid[1], element.clientHeight);
        pinch = now;
        return;
      }
      if (pointers.size > 1) return;
      const dx = e.clientX - last[0];
      const dy = e.clientY - last[1];
      if (mode === 'pan') this.pan(dx, dy, element.clientHeight);
      else this.orbit(dx, dy);
    });
    const end = (e) => {
      pointers.delete(e.pointerId);
      pinch = pointers.size === 2 ? spread() : null;
    };
    element.addEventListener('pointerup', end);
    element.addEventListener('pointercancel', end);
    element.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.zoom(Math.exp(e.deltaY * 0.001));
    }, { passive: false });
    element.addEventListener('keydown', (e) => {
      const turns = { ArrowLeft: [-20, 0], ArrowRight: [20, 0], ArrowUp: [0, -20], ArrowDown: [0, 20] };
      if (turns[e.key]) this.orbit(...turns[e.key]);
      else if (e.key === '+' || e.key === '=') this.zoom(1 / 1.15);
      else if (e.key === '-') this.zoom(1.15);
      else return;
      // The canvas's keys, not the page's (frame steps, speed).
      e.preventDefault();
      e.stopPropagation();
    });
  }
}

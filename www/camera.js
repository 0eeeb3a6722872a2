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
 * Mouse: left drag orbits, right or shift drag pans, wheel zooms; touch: one finger orbits.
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

  orbit(dx, dy) {
    this.yaw -= dx * 0.008;
    this.pitch = Math.min(1.45, Math.max(-0.2, this.pitch + dy * 0.008));
  }

  zoom(factor) {
    this.distance = Math.min(50000, Math.max(50, this.distance * factor));
  }

  /** Moves the target in the view plane by a drag of (dx, dy) pixels on a canvas `height` tall. */
  pan(dx, dy, height) {
    const scale = (2 * this.distance * Math.tan(this.fovy / 2)) / Math.max(1, height);
    const right = [Math.cos(this.yaw), 0, -Math.sin(this.yaw)];
    const up = [-Math.sin(this.pitch) * Math.sin(this.yaw), Math.cos(this.pitch), -Math.sin(this.pitch) * Math.cos(this.yaw)];
    for (let i = 0; i < 3; i++) this.target[i] += (-dx * right[i] + dy * up[i]) * scale;
  }

  /** Wires mouse, wheel and touch input on `element`. */
  attach(element) {
    let last = null;
    let mode = 'orbit';
    element.addEventListener('contextmenu', (e) => e.preventDefault());
    element.addEventListener('pointerdown', (e) => {
      last = [e.clientX, e.clientY];
      mode = e.button === 2 || e.shiftKey ? 'pan' : 'orbit';
      element.setPointerCapture(e.pointerId);
    });
    element.addEventListener('pointermove', (e) => {
      if (!last) return;
      const dx = e.clientX - last[0];
      const dy = e.clientY - last[1];
      last = [e.clientX, e.clientY];
      if (mode === 'pan') this.pan(dx, dy, element.clientHeight);
      else this.orbit(dx, dy);
    });
    const end = () => { last = null; };
    element.addEventListener('pointerup', end);
    element.addEventListener('pointercancel', end);
    element.addEventListener('wheel', (e) => {
      e.preventDefault();
      this.zoom(Math.exp(e.deltaY * 0.001));
    }, { passive: false });
  }
}

// Stick figures: joint positions over time, packed into the renderer's instance arrays.

import { BONE_STRIDE, JOINT_STRIDE } from './render.js';

/**
 * One animated stick figure.
 * - `positions`: Float32Array, frame-major, `(frame * joints + joint) * 3`, centimetres, Y up;
 * - `parents`: parent index per joint (-1 for a root); bones are parent → child;
 * - `frameTime`: seconds per frame; `offset`: where the figure stands in the scene;
 * - `loop`: when true the last frame is followed by the first (a cycle), else the clip wraps
 *   back to its start after its last frame.
 */
export class Figure {
  constructor({ positions, parents, frameTime, color = [0.9, 0.75, 0.35], offset = [0, 0, 0], label = '', bones = null }) {
    this.joints = parents.length;
    this.frames = Math.floor(positions.length / (3 * this.joints));
    if (this.frames < 1) throw new Error('a figure needs at least one frame');
    this.positions = positions;
    this.parents = Array.from(parents);
    this.frameTime = frameTime;
    this.color = color;
    this.offset = offset;
    this.label = label;
    this.bones = bones || this.parents.flatMap((p, c) => (p >= 0 ? [[p, c]] : []));
  }

  /** Returns the clip's length in seconds. */
  get duration() {
    return this.frames * this.frameTime;
  }

  /** Returns the (fractional) frame shown at time `t` seconds, wrapped to the clip. */
  frameAt(t) {
    const f = t / this.frameTime;
    return ((f % this.frames) + this.frames) % this.frames;
  }

  /** Writes joint `j` at fractional frame `f` (linear between frames) into `out[o..o+3]`. */
  jointAt(f, j, out, o) {
    const f0 = Math.floor(f);
    const f1 = (f0 + 1) % this.frames;
    const a = f - f0;
    const p = this.positions;
    const i0 = (f0 * this.joints + j) * 3;
    const i1 = (f1 * this.joints + j) * 3;
    for (let k = 0; k < 3; k++) out[o + k] = p[i0 + k] * (1 - a) + p[i1 + k] * a + this.offset[k];
  }

  /** Packs this figure at time `t` into the bone and joint arrays; returns the counts written. */
  pack(t, bones, boneStart, joints, jointStart) {
    const f = this.frameAt(t);
    const [r, g, b] = this.color;
    for (let j = 0; j < this.joints; j++) {
      const o = (jointStart + j) * JOINT_STRIDE;
      this.jointAt(f, j, joints, o);
      joints[o + 3] = r;
      joints[o + 4] = g;
      joints[o + 5] = b;
    }
    for (let k = 0; k < this.bones.length; k++) {
      const [p, c] = this.bones[k];
      const o = (boneStart + k) * BONE_STRIDE;
      const jp = (jointStart + p) * JOINT_STRIDE;
      const jc = (jointStart + c) * JOINT_STRIDE;
      for (let i = 0; i < 3; i++) {
        bones[o + i] = joints[jp + i];
        bones[o + 3 + i] = joints[jc + i];
      }
      bones[o + 6] = r * 0.85;
      bones[o + 7] = g * 0.85;
      bones[o + 8] = b * 0.85;
    }
    return [this.bones.length, this.joints];
  }
}

/**
 * Returns the bones worth drawing for raw FK joints: parent → child, leaving out bones from a
 * root that never moves while its child does (a dummy root such as Bandai's `joint_Root`).
 */
export function visibleBones(positions, parents) {
  const joints = parents.length;
  const frames = Math.floor(positions.length / (3 * joints));
  const still = (j) => {
    for (let f = 1; f < frames; f++) {
      for (let k = 0; k < 3; k++) {
        if (Math.abs(positions[(f * joints + j) * 3 + k] - positions[j * 3 + k]) > 1e-6) return false;
      }
    }
    return true;
  };
  const bones = [];
  parents.forEach((p, c) => {
    if (p < 0) return;
    if (parents[p] < 0 && still(p) && !still(c)) return;
    bones.push([p, c]);
  });
  return bones;
}

/** A set of figures drawn together; grows its instance arrays as needed. */
export class Scene {
  constructor() {
    this.figures = [];
    this.bones = new Float32Array(0);
    this.joints = new Float32Array(0);
  }

  /** Packs every figure at time `t`; returns [bones, boneCount, joints, jointCount]. */
  pack(t) {
    let nb = 0;
    let nj = 0;
    for (const fig of this.figures) {
      nb += fig.bones.length;
      nj += fig.joints;
    }
    if (this.bones.length < nb * BONE_STRIDE) this.bones = new Float32Array(nb * BONE_STRIDE * 2);
    if (this.joints.length < nj * JOINT_STRIDE) this.joints = new Float32Array(nj * JOINT_STRIDE * 2);
    let bi = 0;
    let ji = 0;
    for (const fig of this.figures) {
      const [b, j] = fig.pack(t, this.bones, bi, this.joints, ji);
      bi += b;
      ji += j;
    }
    return [this.bones, bi, this.joints, ji];
  }
}

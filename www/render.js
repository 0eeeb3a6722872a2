// WebGL2 stick-figure renderer: bones as screen-facing thin quads, joints as round sprites, a
// ground grid. Each batch is one draw call however many figures are on screen. The quads are
// written out as 4 vertices each rather than drawn instanced: software GL (SwiftShader, what a
// browser without a usable GPU gets) pays per instance, and the 90-figure grid's 3700 instanced
// quads took 50–67 ms a frame there against 17–33 ms written out (docs/benchmarks.md).

import { createProgram, DynamicBuffer, resizeToDisplaySize } from './gl.js';

const BONE_VS = `#version 300 es
// One vertex per corner of a bone's quad (the bone repeated on each), widened perpendicular on screen.
layout(location = 0) in vec2 aCorner;   // x: 0 at start, 1 at end; y: -1 or +1 side
layout(location = 1) in vec3 aStart;
layout(location = 2) in vec3 aEnd;
layout(location = 3) in vec3 aColor;
uniform mat4 uViewProjection;
uniform vec2 uViewport;     // drawing-buffer size in pixels
uniform float uWidth;       // bone width in world units (cm)
uniform float uFocal;       // pixels per world unit at clip w = 1
out vec3 vColor;
out float vSide;
void main() {
  vec4 a = uViewProjection * vec4(aStart, 1.0);
  vec4 b = uViewProjection * vec4(aEnd, 1.0);
  vec4 p = mix(a, b, aCorner.x);
  vec2 sa = a.xy / max(a.w, 1e-3) * uViewport;
  vec2 sb = b.xy / max(b.w, 1e-3) * uViewport;
  vec2 dir = sb - sa;
  dir = length(dir) > 1e-4 ? normalize(dir) : vec2(1.0, 0.0);
  vec2 normal = vec2(-dir.y, dir.x);
  float pixels = max(1.5, uWidth * uFocal / max(p.w, 1e-3));
  p.xy += normal * aCorner.y * pixels / uViewport * p.w;
  gl_Position = p;
  vColor = aColor;
  vSide = aCorner.y;
}`;

const BONE_FS = `#version 300 es
precision mediump float;
in vec3 vColor;
in float vSide;
out vec4 outColor;
void main() {
  outColor = vec4(vColor * (1.0 - 0.35 * vSide * vSide), 1.0);
}`;

const JOINT_VS = `#version 300 es
layout(location = 0) in vec2 aCorner;   // -1..1 square
layout(location = 1) in vec3 aCenter;
layout(location = 2) in vec3 aColor;
uniform mat4 uViewProjection;
uniform vec2 uViewport;
uniform float uRadius;
uniform float uFocal;
out vec3 vColor;
out vec2 vCorner;
void main() {
  vec4 p = uViewProjection * vec4(aCenter, 1.0);
  float pixels = max(2.0, uRadius * uFocal / max(p.w, 1e-3));
  p.xy += aCorner * pixels / uViewport * p.w;
  gl_Position = p;
  vColor = aColor;
  vCorner = aCorner;
}`;

const JOINT_FS = `#version 300 es
precision mediump float;
in vec3 vColor;
in vec2 vCorner;
out vec4 outColor;
void main() {
  float r = dot(vCorner, vCorner);
  if (r > 1.0) discard;
  outColor = vec4(vColor * (1.0 - 0.3 * r) + 0.15, 1.0);
}`;

const GRID_VS = `#version 300 es
layout(location = 0) in vec3 aPosition;
layout(location = 1) in float aWeight;
uniform mat4 uViewProjection;
out float vWeight;
void main() {
  gl_Position = uViewProjection * vec4(aPosition, 1.0);
  vWeight = aWeight;
}`;

const GRID_FS = `#version 300 es
precision mediump float;
in float vWeight;
uniform vec3 uColor;
out vec4 outColor;
void main() {
  outColor = vec4(uColor * (0.6 + 0.4 * vWeight), 1.0);
}`;

/** Floats per packed bone: start xyz, end xyz, colour rgb. */
export const BONE_STRIDE = 9;
/** Floats per packed joint: centre xyz, colour rgb. */
export const JOINT_STRIDE = 6;

/**
 * Quads of one kind: each quad's floats (`stride` of them, attributes `layout` as
 * `[location, size]`) repeated on its 4 corners (attribute 0, `corners` as 4 xy pairs in
 * triangle-strip order), drawn as indexed triangles in one call.
 */
class QuadBatch {
  constructor(gl, corners, layout, stride) {
    this.gl = gl;
    this.corners = corners;
    this.stride = stride;
    this.vertex = 2 + stride;
    this.data = new Float32Array(0);
    this.buffer = new DynamicBuffer(gl);
    this.indices = gl.createBuffer();
    this.indexed = 0;
    this.vao = gl.createVertexArray();
    gl.bindVertexArray(this.vao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffer.buffer);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 2, gl.FLOAT, false, this.vertex * 4, 0);
    let offset = 2;
    for (const [location, size] of layout) {
      gl.enableVertexAttribArray(location);
      gl.vertexAttribPointer(location, size, gl.FLOAT, false, this.vertex * 4, offset * 4);
      offset += size;
    }
    gl.bindBuffer(gl.ELEMENT_ARRAY_BUFFER, this.indices);
    gl.bindVertexArray(null);
  }

  /** Draws the first `count` quads of `quads` (packed `stride` floats each) with the bound program. */
  draw(quads, count) {
    const gl = this.gl;
    const { corners, stride, vertex } = this;
    if (this.data.length < count * 4 * vertex) this.data = new Float32Array(count * 8 * vertex);
    const out = this.data;
    for (let q = 0, o = 0; q < count; q++) {
      const from = q * stride;
      for (let c = 0; c < 4; c++, o += vertex) {
        out[o] = corners[2 * c];
        out[o + 1] = corners[2 * c + 1];
        for (let k = 0; k < stride; k++) out[o + 2 + k] = quads[from + k];
      }
    }
    gl.bindVertexArray(this.vao);
    this.buffer.upload(out.subarray(0, count * 4 * vertex));
    if (count > this.indexed) {
      this.indexed = Math.max(count, 2 * this.indexed);
      const index = new Uint32Array(this.indexed * 6);
      for (let q = 0; q < this.indexed; q++) index.set([0, 1, 2, 2, 1, 3].map((i) => 4 * q + i), 6 * q);
      gl.bufferData(gl.ELEMENT_ARRAY_BUFFER, index, gl.STATIC_DRAW);
    }
    gl.drawElements(gl.TRIANGLES, count * 6, gl.UNSIGNED_INT, 0);
  }
}

export class StickRenderer {
  /** Creates the renderer on a canvas; throws when WebGL2 is unavailable or a shader fails. */
  constructor(canvas, { background = [0.07, 0.08, 0.1], boneWidth = 2.2, jointRadius = 2.6 } = {}) {
    const gl = canvas.getContext('webgl2', { antialias: true, preserveDrawingBuffer: false });
    if (!gl) throw new Error('WebGL2 is not available in this browser');
    this.gl = gl;
    this.canvas = canvas;
    this.background = background;
    this.boneWidth = boneWidth;
    this.jointRadius = jointRadius;
    this.bone = createProgram(gl, BONE_VS, BONE_FS);
    this.joint = createProgram(gl, JOINT_VS, JOINT_FS);
    this.grid = createProgram(gl, GRID_VS, GRID_FS);
    this.gridBuffer = new DynamicBuffer(gl);
    this.gridVertices = 0;

    this.bones = new QuadBatch(gl, [0, -1, 0, 1, 1, -1, 1, 1], [[1, 3], [2, 3], [3, 3]], BONE_STRIDE);
    this.joints = new QuadBatch(gl, [-1, -1, 1, -1, -1, 1, 1, 1], [[1, 3], [2, 3]], JOINT_STRIDE);

    this.gridVao = gl.createVertexArray();
    gl.bindVertexArray(this.gridVao);
    gl.bindBuffer(gl.ARRAY_BUFFER, this.gridBuffer.buffer);
    gl.enableVertexAttribArray(0);
    gl.vertexAttribPointer(0, 3, gl.FLOAT, false, 16, 0);
    gl.enableVertexAttribArray(1);
    gl.vertexAttribPointer(1, 1, gl.FLOAT, false, 16, 12);
    gl.bindVertexArray(null);
    this.setGrid([-300, -300, 300, 300], 50);
  }

  /** Lays a ground grid on y = 0 over [minX, minZ, maxX, maxZ] with lines every `step` cm. */
  setGrid([minX, minZ, maxX, maxZ], step) {
    const v = [];
    const x0 = Math.floor(minX / step) * step;
    const z0 = Math.floor(minZ / step) * step;
    const x1 = Math.ceil(maxX / step) * step;
    const z1 = Math.ceil(maxZ / step) * step;
    const weight = (t) => (Math.abs(Math.round(t / step) % 4) === 0 ? 1 : 0);
    for (let x = x0; x <= x1 + 1e-6; x += step) v.push(x, 0, z0, weight(x), x, 0, z1, weight(x));
    for (let z = z0; z <= z1 + 1e-6; z += step) v.push(x0, 0, z, weight(z), x1, 0, z, weight(z));
    this.gridBuffer.upload(new Float32Array(v));
    this.gridVertices = v.length / 4;
  }

  /**
   * Draws one frame: resizes the canvas to its display size, clears, then the grid, all bones
   * and all joints (three draw calls). `bones`/`joints` are packed as BONE_STRIDE/JOINT_STRIDE.
   */
  draw(camera, bones, boneCount, joints, jointCount) {
    const gl = this.gl;
    resizeToDisplaySize(this.canvas);
    const w = gl.drawingBufferWidth;
    const h = gl.drawingBufferHeight;
    gl.viewport(0, 0, w, h);
    gl.clearColor(...this.background, 1);
    gl.clear(gl.COLOR_BUFFER_BIT | gl.DEPTH_BUFFER_BIT);
    gl.enable(gl.DEPTH_TEST);
    const vp = camera.viewProjection(w / h);
    const focal = (h / 2) / Math.tan(camera.fovy / 2);
    const viewport = [w / 2, h / 2];

    gl.useProgram(this.grid.program);
    gl.uniformMatrix4fv(this.grid.uniforms.uViewProjection, false, vp);
    gl.uniform3f(this.grid.uniforms.uColor, 0.22, 0.25, 0.3);
    gl.bindVertexArray(this.gridVao);
    gl.drawArrays(gl.LINES, 0, this.gridVertices);

    if (boneCount > 0) {
      gl.useProgram(this.bone.program);
      gl.uniformMatrix4fv(this.bone.uniforms.uViewProjection, false, vp);
      gl.uniform2f(this.bone.uniforms.uViewport, ...viewport);
      gl.uniform1f(this.bone.uniforms.uWidth, this.boneWidth);
      gl.uniform1f(this.bone.uniforms.uFocal, focal / 2);
      this.bones.draw(bones, boneCount);
    }
    if (jointCount > 0) {
      gl.useProgram(this.joint.program);
      gl.uniformMatrix4fv(this.joint.uniforms.uViewProjection, false, vp);
      gl.uniform2f(this.joint.uniforms.uViewport, ...viewport);
      gl.uniform1f(this.joint.uniforms.uRadius, this.jointRadius);
      gl.uniform1f(this.joint.uniforms.uFocal, focal);
      this.joints.draw(joints, jointCount);
    }
    gl.bindVertexArray(null);
  }
}

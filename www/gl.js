// Small WebGL2 helpers: shader programs with readable compile errors, canvas sizing, buffers.

/** Error thrown when a shader does not compile or a program does not link. */
export class ShaderError extends Error {}

/** Returns the shader source with 1-based line numbers, for error messages. */
function numbered(source) {
  return source.split('\n').map((line, i) => `${String(i + 1).padStart(3)}| ${line}`).join('\n');
}

/**
 * Compiles one shader. On failure throws a ShaderError whose message holds the driver log
 * (which names lines as `0:LINE`) followed by the numbered source, so the line can be found.
 */
export function compileShader(gl, type, source, label) {
  const shader = gl.createShader(type);
  gl.shaderSource(shader, source);
  gl.compileShader(shader);
  if (!gl.getShaderParameter(shader, gl.COMPILE_STATUS)) {
    const log = gl.getShaderInfoLog(shader) || 'no log';
    gl.deleteShader(shader);
    const lines = [...log.matchAll(/ERROR: \d+:(\d+)/g)].map((m) => Number(m[1]));
    const src = source.split('\n');
    const context = lines.map((n) => `  line ${n}: ${(src[n - 1] || '').trim()}`).join('\n');
    throw new ShaderError(`${label} shader failed to compile:\n${log}\n${context}\n${numbered(source)}`);
  }
  return shader;
}

/** Links a program from vertex and fragment sources; `attributes` fixes attribute locations. */
export function createProgram(gl, vertexSource, fragmentSource, attributes = {}) {
  const vs = compileShader(gl, gl.VERTEX_SHADER, vertexSource, 'vertex');
  const fs = compileShader(gl, gl.FRAGMENT_SHADER, fragmentSource, 'fragment');
  const program = gl.createProgram();
  gl.attachShader(program, vs);
  gl.attachShader(program, fs);
  for (const [name, location] of Object.entries(attributes)) gl.bindAttribLocation(program, location, name);
  gl.linkProgram(program);
  gl.deleteShader(vs);
  gl.deleteShader(fs);
  if (!gl.getProgramParameter(program, gl.LINK_STATUS)) {
    const log = gl.getProgramInfoLog(program);
    gl.deleteProgram(program);
    throw new ShaderError(`program failed to link:\n${log}`);
  }
  const uniforms = {};
  const count = gl.getProgramParameter(program, gl.ACTIVE_UNIFORMS);
  for (let i = 0; i < count; i++) {
    const info = gl.getActiveUniform(program, i);
    uniforms[info.name] = gl.getUniformLocation(program, info.name);
  }
  return { program, uniforms };
}

/**
 * Resizes the canvas drawing buffer to its displayed size times devicePixelRatio (call every
 * frame, like twgl's resizeCanvasToDisplaySize). Returns true when the size changed.
 */
export function resizeToDisplaySize(canvas, maxRatio = 2) {
  const ratio = Math.min(window.devicePixelRatio || 1, maxRatio);
  const width = Math.max(1, Math.round(canvas.clientWidth * ratio));
  const height = Math.max(1, Math.round(canvas.clientHeight * ratio));
  if (canvas.width !== width || canvas.height !== height) {
    canvas.width = width;
    canvas.height = height;
    return true;
  }
  return false;
}

/** A growable dynamic vertex buffer: `upload(array, count)` keeps GPU storage when it fits. */
export class DynamicBuffer {
  constructor(gl) {
    this.gl = gl;
    this.buffer = gl.createBuffer();
    this.capacity = 0;
  }

  upload(data) {
    const gl = this.gl;
    gl.bindBuffer(gl.ARRAY_BUFFER, this.buffer);
    if (data.byteLength > this.capacity) {
      this.capacity = Math.max(data.byteLength, this.capacity * 2);
      gl.bufferData(gl.ARRAY_BUFFER, this.capacity, gl.DYNAMIC_DRAW);
    }
    gl.bufferSubData(gl.ARRAY_BUFFER, 0, data);
  }
}

// Runs the `mosig` CLI compiled to wasm32-wasip1 inside Node's V8 (the engine of Chromium), so every
// `mosig bench ...` figure can be measured in WebAssembly with the same code as natively.
//   node bench/wasi.mjs target/wasm32-wasip1/release/mosig.wasm bench all DATA_DIR
// Every absolute path argument that exists is pre-opened for the module, read-only use only.
import { readFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { resolve } from 'node:path';
import { WASI } from 'node:wasi';
import process from 'node:process';

const [wasmPath, ...args] = process.argv.slice(2);
if (!wasmPath) {
  console.error('usage: node bench/wasi.mjs MOSIG.wasm ARGS...');
  process.exit(2);
}
const preopens = {};
const mapped = args.map((a) => {
  if (!a.includes('/') || !existsSync(a)) return a;
  const full = resolve(a);
  preopens[full] = full;
  return full;
});
const wasi = new WASI({ version: 'preview1', args: ['mosig', ...mapped], env: {}, preopens, returnOnExit: true });
const module = await WebAssembly.compile(await readFile(wasmPath));
const instance = await WebAssembly.instantiate(module, wasi.getImportObject());
process.exitCode = wasi.start(instance);

// Runs the `mosig` CLI compiled to wasm32-wasip1 inside Node's V8 (the engine of Chromium), so every
// `mosig bench ...` figure can be measured in WebAssembly with the same code as natively.
//   node bench/wasi.mjs target/wasm32-wasip1/release/mosig.wasm bench all DATA_DIR
// Every absolute path argument that exists is pre-opened for the module, read-only use only.
//
// The module runs in a child Node process that reports the program's exit code on a pipe before it
// exits: Node 20 sometimes crashes (SIGSEGV) while tearing down after a long wasm run has already
// finished and printed everything, and that crash must not turn a finished benchmark into a failure.
import { readFile } from 'node:fs/promises';
import { existsSync, writeSync } from 'node:fs';
import { resolve } from 'node:path';
import { spawn } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { WASI } from 'node:wasi';
import process from 'node:process';

const CHILD = '--wasi-child';

async function child(wasmPath, args) {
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
  const code = wasi.start(instance);
  writeSync(3, `${code}\n`);
  process.exitCode = code;
}

function parent(argv) {
  const kid = spawn(process.execPath, [...process.execArgv, fileURLToPath(import.meta.url), CHILD, ...argv], {
    stdio: ['inherit', 'inherit', 'inherit', 'pipe'],
  });
  let reported = '';
  kid.stdio[3].on('data', (d) => { reported += d; });
  kid.on('close', (code, signal) => {
    const finished = /^\d+\n$/.test(reported) ? Number(reported) : null;
    if (signal && finished !== null) {
      console.error(`(node died of ${signal} while exiting; the wasm program had finished with code ${finished})`);
      process.exitCode = finished;
    } else {
      process.exitCode = code ?? 1;
      if (signal) console.error(`wasm run killed by ${signal} before it finished`);
    }
  });
}

const [first, ...rest] = process.argv.slice(2);
if (first === CHILD) {
  await child(rest[0], rest.slice(1));
} else if (!first) {
  console.error('usage: node bench/wasi.mjs MOSIG.wasm ARGS...');
  process.exit(2);
} else {
  parent([first, ...rest]);
}

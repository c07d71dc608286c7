// Reads a LAS file with loaders.gl's LAS 1.4 loader (laz-rs compiled to WebAssembly), an
// implementation independent of satstereo's writer, and prints what it sees as one JSON object:
// the loader's header, the points' attributes, and the file's VLRs (user ID, record ID, payload
// text) read from the bytes as the LAS 1.4 specification lays them out.
//   node read_las.mjs FILE.las
import {readFileSync} from 'fs';
import {parse} from '@loaders.gl/core';
import {LAZRsLoader} from '@loaders.gl/las';

// The loader fetches its WebAssembly by URL, which Node's fetch cannot do for file: URLs: load it here.
const wasmDir = new URL('./node_modules/@loaders.gl/las/dist/libs/laz-rs-wasm/', import.meta.url);
const {initSync} = await import(new URL('laz_rs_wasm.js', wasmDir));
initSync({module: readFileSync(new URL('laz_rs_wasm_bg.wasm', wasmDir))});

const bytes = readFileSync(process.argv[2]);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const data = await parse(buffer, LAZRsLoader, {worker: false, las: {shape: 'mesh', fp64: true, skip: 1}});

const view = new DataView(buffer);
const text = (offset, length) => {
  const raw = new Uint8Array(buffer, offset, length);
  const end = raw.indexOf(0);
  return new TextDecoder().decode(end < 0 ? raw : raw.subarray(0, end));
};
const headerSize = view.getUint16(94, true);
const vlrCount = view.getUint32(100, true);
const vlrs = [];
for (let i = 0, at = headerSize; i < vlrCount; ++i) {
  const length = view.getUint16(at + 20, true);
  vlrs.push({user_id: text(at + 2, 16), record_id: view.getUint16(at + 18, true), payload: text(at + 54, length)});
  at += 54 + length;
}
console.log(JSON.stringify({
  signature: text(0, 4),
  global_encoding: view.getUint16(6, true),
  header: data.loaderData,
  vlrs,
  attributes: Object.fromEntries(Object.entries(data.attributes).map(([name, a]) => [name, Array.from(a.value)])),
}));

// Module worker of HfdracoDecoderPool (GLTFHfdracoExtension.js): one WebAssembly decoder
// instance per worker; messages {id, bytes: Uint8Array} -> {id, result} or {id, error}. The
// result's arrays are transferred, not copied.
import HfdracoDecoderModule from './hfdraco_decoder.mjs';

// A WebAssembly memory never shrinks: after a decode that left it larger than this (a huge or
// crafted file), the next task gets a fresh instance and the old one is garbage collected.
const MAX_IDLE_MEMORY = 512 * 1024 * 1024;
let decoderReady = HfdracoDecoderModule();

self.onmessage = async (event) => {
  const { id, bytes } = event.data;
  let decoder;
  try {
    decoder = await decoderReady;
  } catch (e) {
    self.postMessage({ id, error: 'the WebAssembly decoder failed to load: ' + (e && e.message ? e.message : e) });
    return;
  }
  try {
    const start = performance.now();
    const result = decoder.decode(bytes);
    result.decodeMs = performance.now() - start;
    const transfer = result.attributeList.map((a) => a.array.buffer);
    if (result.indices) transfer.push(result.indices.buffer);
    self.postMessage({ id, result }, transfer);
  } catch (e) {
    self.postMessage({ id, error: e && e.message ? e.message : String(e) });
  }
  if (decoder.memoryBytes() > MAX_IDLE_MEMORY) decoderReady = HfdracoDecoderModule();
};


// ---- web/wasm/encoder_module.js (appended by scripts/web.sh) ----
// The ES module interface: `const m = await HfdracoEncoderModule(); m.encode(points, options)`.
// Browsers and workers fetch hfdraco_encoder.wasm next to this file; Node reads it from disk
// (emscripten 3.1.6's own Node path cannot load a .wasm from an ES module). Options are
// emscripten's (wasmBinary, locateFile, ...).
const hfdIsNode = typeof process === 'object' && typeof process.versions === 'object' &&
    typeof process.versions.node === 'string' && typeof window === 'undefined' &&
    typeof importScripts !== 'function';

export default async function HfdracoEncoderModule(options = {}) {
  const settings = Object.assign({}, options);
  const wasmUrl = new URL('hfdraco_encoder.wasm', import.meta.url);
  if (!settings.wasmBinary && !settings.instantiateWasm) {
    if (hfdIsNode) {
      const fs = await import('node:fs');
      settings.wasmBinary = fs.readFileSync(wasmUrl);
    } else if (!settings.locateFile) {
      settings.locateFile = (path) => new URL(path, import.meta.url).href;
    }
  }
  return HfdracoEncoderCore(settings);
}
export { HfdracoEncoderModule };

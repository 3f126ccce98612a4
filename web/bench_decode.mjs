// Median decode time of .drc files with the WebAssembly decoder in Node, and with the native
// hfdraco_decoder (its own "Decode time" line, file reading and writing excluded) when --bin is
// given. Usage: node web/bench_decode.mjs [--web build/web] [--bin build/bin] [--runs 7] FILE.drc...
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';

const files = [];
const opt = { web: 'build/web', bin: '', runs: '7' };
for (let i = 2; i < process.argv.length; ++i) {
  const a = process.argv[i];
  if (a.startsWith('--')) opt[a.slice(2)] = process.argv[++i];
  else files.push(a);
}
const runs = Number(opt.runs);
const median = (v) => v.slice().sort((a, b) => a - b)[v.length >> 1];
const { default: HfdracoDecoderModule } = await import(path.resolve(opt.web, 'hfdraco_decoder.mjs'));
const decoder = await HfdracoDecoderModule();
for (const file of files) {
  const bytes = new Uint8Array(fs.readFileSync(file));
  // The first decode in a fresh instance pays for compilation tiers and heap growth (as the
  // native tool, a fresh process, pays for page faults); the median is of warm runs.
  const first = performance.now();
  decoder.decode(bytes);
  const firstMs = performance.now() - first;
  // Native and WebAssembly runs alternate, so that load from other processes hits both alike.
  const wasm = [];
  const native = [];
  const out = path.join(os.tmpdir(), `bench_decode_${process.pid}.ply`);
  let points = 0;
  for (let r = 0; r < runs; ++r) {
    const t = performance.now();
    points = decoder.decode(bytes).pointCount;
    wasm.push(performance.now() - t);
    if (opt.bin) {
      const text = execFileSync(path.join(opt.bin, 'hfdraco_decoder'), ['-i', file, '-o', out]).toString();
      native.push(Number(/Decode time: ([\d.]+) ms/.exec(text)[1]));
    }
  }
  fs.rmSync(out, { force: true });
  let line = `${path.basename(file)}: ${bytes.length} bytes, ${points} points; wasm first ${firstMs.toFixed(1)} ms, median ${median(wasm).toFixed(1)} ms`;
  if (opt.bin) {
    line += `, native median ${median(native).toFixed(1)} ms, ratio ${(median(wasm) / median(native)).toFixed(2)}`;
  }
  console.log(line);
}

// The WebAssembly encoder against the native one (build/bin/hfdraco_encoder -method heightfield
// -threads 1), in Node: the same input and options give the same bytes (a generated surface
// with and without normals and colours, at -bpp, -bytes, -psnr and a few other flags; the bunny
// with its faces as the reference of the points metric where ../shared/models has it); the
// report is that of the stream; the WebAssembly decoder reads the result as the native decoder
// does; bad input and bad options fail with clear messages; encode() frees all it allocates.
//
// Usage: node node_encoder_test.mjs --web build/web --bin build/bin --tmp DIR [--models DIR]
// Exit code 77 = skipped (no WebAssembly encoder).
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

const SKIP = 77;
const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const web = path.resolve(args.web || 'build/web');
const bin = path.resolve(args.bin || 'build/bin');
const tmp = path.resolve(args.tmp || fs.mkdtempSync('/tmp/hfdraco_web_enc_'));
const models = args.models ? path.resolve(args.models) : '';

for (const file of ['hfdraco_encoder.mjs', 'hfdraco_encoder.wasm', 'hfdraco_decoder.mjs']) {
  if (!fs.existsSync(path.join(web, file))) {
    console.log(`SKIP: no ${file} in ${web} (run scripts/web.sh; needs emscripten)`);
    process.exit(SKIP);
  }
}
for (const tool of ['hfdraco_encoder', 'hfdraco_decoder', 'hfdraco_make_surface']) {
  if (!fs.existsSync(path.join(bin, tool))) {
    console.log(`SKIP: ${tool} not built in ${bin}`);
    process.exit(SKIP);
  }
}
fs.rmSync(tmp, { recursive: true, force: true });
fs.mkdirSync(tmp, { recursive: true });

const { default: HfdracoEncoderModule } = await import(path.join(web, 'hfdraco_encoder.mjs'));
const { default: HfdracoDecoderModule } = await import(path.join(web, 'hfdraco_decoder.mjs'));
const encoder = await HfdracoEncoderModule();
const decoder = await HfdracoDecoderModule();

let failures = 0;
let checks = 0;
function check(condition, message) {
  ++checks;
  if (!condition) {
    ++failures;
    console.log(`FAIL: ${message}`);
  }
}
const run = (tool, ...toolArgs) => execFileSync(path.join(bin, tool), toolArgs, { stdio: ['ignore', 'pipe', 'pipe'] });

// Binary little-endian PLY: vertex properties (float or uchar) and `list uchar int` faces.
function readPly(bytes) {
  const end = bytes.indexOf('end_header\n');
  const header = bytes.subarray(0, end).toString('latin1').split('\n');
  const view = new DataView(bytes.buffer, bytes.byteOffset + end + 11);
  const props = [];
  let count = 0;
  let faces = 0;
  let element = '';
  for (const line of header) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'element') {
      element = w[1];
      if (element === 'vertex') count = Number(w[2]);
      if (element === 'face') faces = Number(w[2]);
    } else if (w[0] === 'property' && element === 'vertex') {
      if (w[1] !== 'float' && w[1] !== 'uchar') throw new Error(`PLY property type ${w[1]}`);
      props.push({ type: w[1], name: w[2] });
    }
  }
  const columns = Object.fromEntries(props.map((p) => [p.name, []]));
  let offset = 0;
  for (let i = 0; i < count; ++i) {
    for (const p of props) {
      if (p.type === 'float') { columns[p.name].push(view.getFloat32(offset, true)); offset += 4; }
      else { columns[p.name].push(view.getUint8(offset)); offset += 1; }
    }
  }
  const indices = new Uint32Array(faces * 3);
  for (let f = 0; f < faces; ++f) {
    const n = view.getUint8(offset);
    offset += 1;
    if (n !== 3) throw new Error('PLY face is not a triangle');
    for (let k = 0; k < 3; ++k, offset += 4) indices[3 * f + k] = view.getInt32(offset, true);
  }
  const interleave = (names, Type) => {
    if (!names.every((n) => columns[n])) return undefined;
    const out = new Type(count * names.length);
    for (let i = 0; i < count; ++i) names.forEach((n, k) => { out[i * names.length + k] = columns[n][i]; });
    return out;
  };
  return {
    count,
    positions: interleave(['x', 'y', 'z'], Float32Array),
    normals: interleave(['nx', 'ny', 'nz'], Float32Array),
    colors: interleave(['red', 'green', 'blue'], Uint8Array),
    indices: faces ? indices : undefined,
  };
}

// Writes positions (+ normals, + uchar RGB) as a binary PLY point cloud.
function writePly(file, { positions, normals, colors }) {
  const count = positions.length / 3;
  let header = `ply\nformat binary_little_endian 1.0\nelement vertex ${count}\nproperty float x\nproperty float y\nproperty float z\n`;
  if (normals) header += 'property float nx\nproperty float ny\nproperty float nz\n';
  if (colors) header += 'property uchar red\nproperty uchar green\nproperty uchar blue\n';
  header += 'end_header\n';
  const stride = 12 + (normals ? 12 : 0) + (colors ? 3 : 0);
  const body = Buffer.alloc(count * stride);
  for (let i = 0, o = 0; i < count; ++i) {
    for (let k = 0; k < 3; ++k, o += 4) body.writeFloatLE(positions[3 * i + k], o);
    if (normals) for (let k = 0; k < 3; ++k, o += 4) body.writeFloatLE(normals[3 * i + k], o);
    if (colors) for (let k = 0; k < 3; ++k, o += 1) body.writeUInt8(colors[3 * i + k], o);
  }
  fs.writeFileSync(file, Buffer.concat([Buffer.from(header, 'latin1'), body]));
}

const FLAGS = {
  bitsPerPoint: '-bpp', bytes: '-bytes', psnr: '-psnr', maxPatches: '-max_patches', scale: '-scale',
  qualityMetric: '-quality_metric', trimBorders: '-trim_borders', levels: '-levels',
  splitAngle: '-split_angle', mergeAngle: '-merge_angle', precompensate: '-precompensate',
  quantizeNormal: '-qn', compressionLevel: '-cl',
  colorCodec: '-color_codec', colorWeight: '-color_weight', colorBpp: '-color_bpp',
  normals: '-normals',
};
function nativeEncode(ply, options, asPointCloud) {
  const out = path.join(tmp, `native_${Math.random().toString(36).slice(2)}.drc`);
  const flags = ['-i', ply, '-o', out, '-method', 'heightfield', '-threads', '1', '-quiet'];
  if (asPointCloud) flags.push('-point_cloud');
  for (const [key, value] of Object.entries(options)) {
    if (value === true) flags.push(FLAGS[key]);
    else flags.push(FLAGS[key], String(value));
  }
  run('hfdraco_encoder', ...flags);
  return new Uint8Array(fs.readFileSync(out));
}

function firstDifference(a, b) {
  const n = Math.min(a.length, b.length);
  for (let i = 0; i < n; ++i) if (a[i] !== b[i]) return i;
  return a.length === b.length ? -1 : n;
}

// exact: the same bytes (both builds use scalar Eigen: with SSE packets the native build summed
// small vectors in another order and, with input normals, took a few other decisions). The
// non-exact mode only checks the same count and size within 1 %.
function compareEncoders(label, plyFile, points, options, asPointCloud = false, exact = true) {
  const before = encoder.heapInUse();
  const t0 = performance.now();
  const wasm = encoder.encode(points, options);
  const wasmMs = performance.now() - t0;
  check(encoder.heapInUse() === before, `${label}: encode() leaked ${encoder.heapInUse() - before} bytes`);
  const t1 = performance.now();
  const native = nativeEncode(plyFile, options, asPointCloud);
  const nativeMs = performance.now() - t1;
  const at = firstDifference(wasm, native);
  if (exact) {
    check(at < 0, `${label}: WebAssembly stream (${wasm.length} bytes) differs from native (${native.length} bytes) at byte ${at}`);
  } else {
    const a = decoder.decode(wasm);
    const b = decoder.decode(native);
    check(a.pointCount === b.pointCount && Math.abs(wasm.length - native.length) <= 0.01 * native.length,
      `${label}: WebAssembly ${a.pointCount} points in ${wasm.length} bytes, native ${b.pointCount} points in ${native.length} bytes`);
    if (at >= 0) console.log(`${label}: note: streams differ from byte ${at} (${wasm.length} vs ${native.length} bytes)`);
  }
  const r = wasm.report;
  check(r.fileBytes === wasm.length, `${label}: report.fileBytes ${r.fileBytes} != ${wasm.length}`);
  check(r.inputPoints === points.positions.length / 3, `${label}: report.inputPoints ${r.inputPoints}`);
  check(r.patches > 0, `${label}: report.patches ${r.patches}`);
  const partBits = Object.values(r.bits).reduce((a, b) => a + b, 0);
  check(partBits === 8 * wasm.length, `${label}: bits by part sum to ${partBits}, stream has ${8 * wasm.length}`);
  const decoded = decoder.decode(wasm);
  check(decoded.method === 'heightfield', `${label}: decoded method ${decoded.method}`);
  check(decoded.pointCount === r.outputPoints, `${label}: decoded ${decoded.pointCount} points, report ${r.outputPoints}`);
  console.log(`${label}: ${wasm.length} bytes, ${r.patches} patches, ${decoded.pointCount} points; ` +
              `WebAssembly ${wasmMs.toFixed(0)} ms, native (process) ${nativeMs.toFixed(0)} ms`);
  return wasm;
}

// --- A generated surface: positions only, then with normals and colours. ---
const surfaceFile = path.join(tmp, 'surface.ply');
run('hfdraco_make_surface', '-o', surfaceFile, '-n', '20000');
const surface = readPly(fs.readFileSync(surfaceFile));
// The first call allocates function-local statics that stay; the leak checks start after it.
encoder.encode({ positions: surface.positions.subarray(0, 3000) }, {});
compareEncoders('surface, default 2 bpp', surfaceFile, { positions: surface.positions }, {});
compareEncoders('surface, 3 bpp', surfaceFile, { positions: surface.positions }, { bitsPerPoint: 3 });
compareEncoders('surface, 1500 bytes', surfaceFile, { positions: surface.positions }, { bytes: 1500 });
compareEncoders('surface, psnr 60', surfaceFile, { positions: surface.positions }, { psnr: 60 });
compareEncoders('surface, flags', surfaceFile, { positions: surface.positions },
  { bitsPerPoint: 2.5, maxPatches: 40, levels: 3, qualityMetric: 'mls', trimBorders: 'on' });
compareEncoders('surface, 3 bpp, scale 1', surfaceFile, { positions: surface.positions }, { bitsPerPoint: 3, scale: 1 });
compareEncoders('surface, 4 bpp, scale auto', surfaceFile, { positions: surface.positions }, { bitsPerPoint: 4, scale: 'auto' });

const count = surface.count;
const normals = new Float32Array(3 * count);
const colors = new Uint8Array(3 * count);
for (let i = 0; i < count; ++i) {
  const [x, y, z] = surface.positions.subarray(3 * i, 3 * i + 3);
  const n = Math.hypot(x, y, z);
  normals.set([x / n, y / n, z / n], 3 * i);
  colors.set([Math.round(127.5 * (x / n + 1)), Math.round(127.5 * (y / n + 1)), (i * 7) % 256], 3 * i);
}
const attributedFile = path.join(tmp, 'surface_nc.ply');
writePly(attributedFile, { positions: surface.positions, normals, colors });
const attributed = readPly(fs.readFileSync(attributedFile));
check(attributed.normals && attributed.colors, 'the written PLY has normals and colours');
const colouredFile = path.join(tmp, 'surface_c.ply');
writePly(colouredFile, { positions: surface.positions, colors });
const coloured = { positions: surface.positions, colors: readPly(fs.readFileSync(colouredFile)).colors };
{
  const stream = compareEncoders('surface with colours', colouredFile, coloured, { compressionLevel: 5 });
  const c = stream.report.color;
  check(c.coded && c.bits > 0 && c.bits === stream.report.bits.color && c.layerBits <= c.bits &&
        c.codingMse >= 0 && c.resamplingMse >= 0,
    `surface with colours: report.color ${JSON.stringify(c)}`);
  check(decoder.decode(stream).attributes.COLOR_0 instanceof Uint8Array, 'surface with colours: decoded COLOR_0');
}
{
  const weighted = compareEncoders('surface with colours, colorWeight 4', colouredFile, coloured,
    { bitsPerPoint: 4, colorWeight: 4, colorCodec: 'heightfield' });
  const even = encoder.encode(coloured, { bitsPerPoint: 4 });
  check(weighted.report.color.bits > even.report.color.bits,
    `colorWeight 4 gives ${weighted.report.color.bits} colour bits, weight 1 ${even.report.color.bits}`);
  const pinned = compareEncoders('surface with colours, colorBpp 1', colouredFile, coloured, { bitsPerPoint: 4, colorBpp: 1 });
  const share = pinned.report.color.bits / count;
  check(share > 0.75 && share <= 1.01, `colorBpp 1: ${share} colour bits per point`);
  const stock = compareEncoders('surface with colours, colorCodec draco', colouredFile, coloured, { bitsPerPoint: 12, colorCodec: 'draco' });
  check(!stock.report.color.coded && stock.report.color.bits === 0 && stock.report.bits.color === 0,
    `colorCodec draco: report.color ${JSON.stringify(stock.report.color)}`);
  check(decoder.decode(stock).attributes.COLOR_0 instanceof Uint8Array, 'colorCodec draco: decoded COLOR_0');
}
const withAttributes = compareEncoders('surface with normals and colours', attributedFile,
  { positions: attributed.positions, normals: attributed.normals, colors: attributed.colors }, { quantizeNormal: 10 }, false, true);
{
  const decoded = decoder.decode(withAttributes);
  check(decoded.attributes.NORMAL instanceof Float32Array && decoded.attributes.COLOR_0 instanceof Uint8Array,
    'normals and colours are in the stream');
  check(!withAttributes.report.normalsDerived, 'coded normals: report.normalsDerived is false');
}
{
  // Derived normals: the same bytes as hfdraco_encoder -normals derived, no normal bits, and
  // the decoder gives normals all the same.
  const points = { positions: attributed.positions, normals: attributed.normals, colors: attributed.colors };
  const derived = compareEncoders('surface with normals and colours, normals derived', attributedFile, points,
    { normals: 'derived' }, false, true);
  check(derived.report.normalsDerived, 'normals derived: report.normalsDerived');
  const decoded = decoder.decode(derived);
  check(decoded.attributes.NORMAL instanceof Float32Array && decoded.attributes.NORMAL.length === 3 * decoded.pointCount,
    'normals derived: the decoder gives a normal per point');
  check(derived.length < withAttributes.length || derived.report.bits.wavelet > withAttributes.report.bits.wavelet,
    `normals derived: the normals' bits go to the geometry (${derived.report.bits.wavelet} against ${withAttributes.report.bits.wavelet} wavelet bits)`);
}

// --- The bunny (real scan, with faces: the reference of the points metric). ---
const bunnyFile = models && path.join(models, 'bunny.ply');
if (bunnyFile && fs.existsSync(bunnyFile)) {
  const bunny = readPly(fs.readFileSync(bunnyFile));
  check(bunny.indices && bunny.indices.length > 0, 'bunny.ply has faces');
  compareEncoders('bunny with its faces, 2 bpp', bunnyFile, { positions: bunny.positions, indices: bunny.indices }, {}, true);
} else {
  console.log('note: no bunny.ply in the models folder; bunny not tested');
}

// --- Errors: bad options and bad input, each with its message; nothing leaks. ---
const before = encoder.heapInUse();
const expectError = (label, fn, pattern) => {
  try {
    fn();
    check(false, `${label}: no error`);
  } catch (error) {
    check(pattern.test(error.message), `${label}: message "${error.message}" does not match ${pattern}`);
  }
};
const p = { positions: surface.positions };
expectError('negative bpp', () => encoder.encode(p, { bitsPerPoint: -1 }), /bitsPerPoint expects a rate in \(0, 1000\]/);
expectError('two rates', () => encoder.encode(p, { bitsPerPoint: 2, psnr: 50 }), /only one of bitsPerPoint, bytes, psnr/);
expectError('fractional bytes', () => encoder.encode(p, { bytes: 10.5 }), /bytes expects a positive whole number/);
expectError('unknown option', () => encoder.encode(p, { bpp: 2 }), /unknown option "bpp"/);
expectError('bad metric', () => encoder.encode(p, { qualityMetric: 'foo' }), /qualityMetric expects "points" or "mls"/);
expectError('string bpp', () => encoder.encode(p, { bitsPerPoint: '2' }), /bitsPerPoint expects/);
expectError('bad colour codec', () => encoder.encode(p, { colorCodec: 'jpeg' }), /colorCodec expects "heightfield" or "draco", got "jpeg"/);
expectError('negative colour weight', () => encoder.encode(p, { colorWeight: -1 }), /colorWeight expects a weight in \[0, 1000\], got -1/);
expectError('bad normals mode', () => encoder.encode(p, { normals: 'estimated' }), /normals expects "coded" or "derived", got "estimated"/);
expectError('zero colour bpp', () => encoder.encode(p, { colorBpp: 0 }), /colorBpp expects bits per point in \(0, 1000\]/);
expectError('colour share above the rate', () => encoder.encode(coloured, { bitsPerPoint: 2, colorBpp: 3 }),
  /colour bits per point must be below the file's bits per point/);
expectError('no positions', () => encoder.encode({}, {}), /give the positions once/);
expectError('float64 positions', () => encoder.encode({ positions: new Float64Array(9) }, {}), /Float32Array/);
expectError('short normals', () => encoder.encode({ positions: surface.positions, normals: new Float32Array(3) }, {}),
  /normals has 3 values, not 20000 points/);
expectError('face index out of range', () => encoder.encode({ positions: surface.positions, indices: new Uint32Array([0, 1, 99999]) }, {}),
  /face index 99999 is out of range/);
expectError('NaN position', () => {
  const bad = surface.positions.slice();
  bad[5] = NaN;
  encoder.encode({ positions: bad }, {});
}, /./);
expectError('empty cloud', () => encoder.encode({ positions: new Float32Array(0) }, {}), /./);
check(encoder.heapInUse() === before, `errors leaked ${encoder.heapInUse() - before} bytes`);

console.log(`${checks} checks, ${failures} failures`);
process.exit(failures ? 1 : 0);

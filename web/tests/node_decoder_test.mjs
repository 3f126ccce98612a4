// The WebAssembly decoder against the native one (build/bin/hfdraco_decoder), in Node:
// every file decodes to bit-identical positions (and normals, colours, faces where the PLY
// the native decoder writes carries them); damaged files fail with the native message, or,
// where the native decoder accepts them (a height-field stream cut inside its embedded
// coefficient data decodes to a coarser result), decode to the same points; decode() frees
// all it allocates.
//
// Usage: node node_decoder_test.mjs --web build/web --bin build/bin --tmp DIR [--models DIR]
// Exit code 77 = skipped (no WebAssembly build).
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';

const SKIP = 77;
const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const web = path.resolve(args.web || 'build/web');
const bin = path.resolve(args.bin || 'build/bin');
const tmp = path.resolve(args.tmp || fs.mkdtempSync('/tmp/hfdraco_web_'));
const models = args.models ? path.resolve(args.models) : '';

if (!fs.existsSync(path.join(web, 'hfdraco_decoder.mjs')) || !fs.existsSync(path.join(web, 'hfdraco_decoder.wasm'))) {
  console.log(`SKIP: no WebAssembly decoder in ${web} (run scripts/web.sh; needs emscripten)`);
  process.exit(SKIP);
}
for (const tool of ['hfdraco_decoder', 'hfdraco_encoder', 'hfdraco_make_surface']) {
  if (!fs.existsSync(path.join(bin, tool))) {
    console.log(`SKIP: ${tool} not built in ${bin}`);
    process.exit(SKIP);
  }
}
fs.rmSync(tmp, { recursive: true, force: true });
fs.mkdirSync(tmp, { recursive: true });

const { default: HfdracoDecoderModule } = await import(path.join(web, 'hfdraco_decoder.mjs'));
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
// The leak checks below compare heapInUse() before and after: it must see an allocation.
{
  const before = decoder.heapInUse();
  const p = decoder._malloc(1000);
  check(decoder.heapInUse() - before >= 1000, 'heapInUse() does not count a malloc of 1000 bytes');
  decoder._free(p);
  check(decoder.heapInUse() === before, 'heapInUse() does not return after free');
}

const run = (tool, ...toolArgs) => execFileSync(path.join(bin, tool), toolArgs, { stdio: ['ignore', 'pipe', 'pipe'] });

// Native decode: {ok, message} or {ok, ply: {count, faces, props, rows, faceIndices}}.
function nativeDecode(drc) {
  const out = drc + '.native.ply';
  fs.rmSync(out, { force: true });
  const r = spawnSync(path.join(bin, 'hfdraco_decoder'), ['-i', drc, '-o', out], { encoding: 'utf8' });
  if (r.status !== 0) {
    const prefix = `hfdraco_decoder: error: ${drc}: `;
    const line = r.stderr.split('\n').find((l) => l.startsWith('hfdraco_decoder: error:')) || r.stderr;
    return { ok: false, status: r.status, message: line.startsWith(prefix) ? line.slice(prefix.length) : line };
  }
  return { ok: true, ply: readBinaryPly(fs.readFileSync(out)) };
}

const PLY_TYPES = {
  char: ['getInt8', 1], uchar: ['getUint8', 1], short: ['getInt16', 2], ushort: ['getUint16', 2],
  int: ['getInt32', 4], uint: ['getUint32', 4], float: ['getFloat32', 4], double: ['getFloat64', 8],
};

// Draco's PLY writer: binary little endian, vertex properties, then `list uchar int` faces.
function readBinaryPly(bytes) {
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
      props.push({ type: w[1], name: w[2] });
    }
  }
  const columns = Object.fromEntries(props.map((p) => [p.name, []]));
  let offset = 0;
  for (let i = 0; i < count; ++i) {
    for (const p of props) {
      const [getter, size] = PLY_TYPES[p.type];
      columns[p.name].push(view[getter](offset, true));
      offset += size;
    }
  }
  const faceIndices = [];
  for (let f = 0; f < faces; ++f) {
    const n = view.getUint8(offset);
    offset += 1;
    for (let k = 0; k < n; ++k, offset += 4) faceIndices.push(view.getInt32(offset, true));
  }
  return { count, faces, props, columns, faceIndices };
}

function firstMismatch(column, array, stride, component) {
  for (let i = 0; i < column.length; ++i) {
    if (!Object.is(column[i], array[i * stride + component])) return i;
  }
  return -1;
}

// Compares the WebAssembly result with the native PLY.
function compareWithNative(label, result, ply) {
  check(result.pointCount === ply.count, `${label}: ${result.pointCount} points, native ${ply.count}`);
  check(result.positions instanceof Float32Array && result.positions.length === 3 * result.pointCount,
    `${label}: positions are a Float32Array of 3 x points`);
  ['x', 'y', 'z'].forEach((axis, c) => {
    const i = firstMismatch(ply.columns[axis], result.positions, 3, c);
    check(i < 0, `${label}: position ${axis} of point ${i} differs: ${result.positions[3 * i + c]} vs native ${ply.columns[axis][i]}`);
  });
  if (ply.columns.nx) {
    check(result.attributes.NORMAL instanceof Float32Array, `${label}: NORMAL attribute present`);
    ['nx', 'ny', 'nz'].forEach((axis, c) => {
      check(result.attributes.NORMAL && firstMismatch(ply.columns[axis], result.attributes.NORMAL, 3, c) < 0,
        `${label}: normals ${axis} differ from native`);
    });
  }
  if (ply.columns.red) {
    const channels = ['red', 'green', 'blue', 'alpha'].filter((n) => ply.columns[n]);
    const colour = result.attributes.COLOR_0;
    check(colour instanceof Uint8Array, `${label}: COLOR_0 is a Uint8Array`);
    channels.forEach((name, c) => {
      check(colour && firstMismatch(ply.columns[name], colour, channels.length, c) < 0, `${label}: colour ${name} differs from native`);
    });
  }
  if (ply.faces > 0) {
    check(result.faceCount === ply.faces, `${label}: ${result.faceCount} faces, native ${ply.faces}`);
    check(result.indices instanceof Uint32Array && result.indices.length === ply.faceIndices.length &&
      ply.faceIndices.every((v, i) => v === result.indices[i]), `${label}: face indices differ from native`);
  } else {
    check(result.indices === undefined, `${label}: a point cloud has no indices`);
  }
}

// Decodes `bytes` both ways and checks that they agree; returns the WebAssembly result.
function decodeBoth(label, bytes) {
  const drc = path.join(tmp, label.replace(/[^A-Za-z0-9_.-]/g, '_') + '.drc');
  fs.writeFileSync(drc, bytes);
  const native = nativeDecode(drc);
  const before = decoder.heapInUse();
  let result = null;
  let error = null;
  try {
    result = decoder.decode(new Uint8Array(bytes));
  } catch (e) {
    error = e;
  }
  check(decoder.heapInUse() === before, `${label}: decode() left ${decoder.heapInUse() - before} bytes allocated`);
  if (!native.ok) {
    check(error instanceof Error, `${label}: native fails (${native.message}) but WebAssembly decodes`);
    if (error) check(error.message === native.message, `${label}: message "${error.message}", native "${native.message}"`);
    return { native, error };
  }
  check(error === null, `${label}: native decodes but WebAssembly throws ${error && error.message}`);
  if (result) compareWithNative(label, result, native.ply);
  return { native, result };
}

// ---- inputs ----
const plyAscii = (file, header, rows) => fs.writeFileSync(file, `ply\nformat ascii 1.0\n${header}end_header\n${rows.join('\n')}\n`);

const surface = path.join(tmp, 'surface.ply');
run('hfdraco_make_surface', '-o', surface, '-n', '20000');

// The surface with normals and colours (rows of the generated PLY + derived attributes).
function readAsciiOrBinaryPositions(file) {
  return readBinaryOrAsciiPly(fs.readFileSync(file));
}
function readBinaryOrAsciiPly(bytes) {
  const text = bytes.subarray(0, 200).toString('latin1');
  if (text.includes('format binary_little_endian')) return readBinaryPly(bytes);
  const all = bytes.toString('latin1');
  const [head, body] = all.split('end_header\n');
  const count = Number(/element vertex (\d+)/.exec(head)[1]);
  const rows = body.trim().split('\n').slice(0, count).map((l) => l.trim().split(/\s+/).map(Number));
  return { count, columns: { x: rows.map((r) => r[0]), y: rows.map((r) => r[1]), z: rows.map((r) => r[2]) } };
}
const s = readAsciiOrBinaryPositions(surface);
const attributed = path.join(tmp, 'surface_attributes.ply');
{
  const rows = [];
  for (let i = 0; i < s.count; ++i) {
    const x = s.columns.x[i], y = s.columns.y[i], z = s.columns.z[i];
    const r = Math.hypot(x, y, z) || 1;
    rows.push(`${x} ${y} ${z} ${x / r} ${y / r} ${z / r} ${(i * 7) % 256} ${(i * 13) % 256} ${(i * 29) % 256}`);
  }
  plyAscii(attributed, `element vertex ${s.count}\nproperty float x\nproperty float y\nproperty float z\n` +
    'property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n', rows);
}
// A small triangle mesh (a bumpy grid) for Draco's mesh methods.
const meshPly = path.join(tmp, 'grid_mesh.ply');
{
  const n = 30;
  const rows = [];
  for (let j = 0; j <= n; ++j) for (let i = 0; i <= n; ++i) rows.push(`${i / n} ${j / n} ${0.1 * Math.sin(i * 0.7) * Math.cos(j * 0.5)}`);
  const faces = [];
  for (let j = 0; j < n; ++j) for (let i = 0; i < n; ++i) {
    const a = j * (n + 1) + i;
    faces.push(`3 ${a} ${a + 1} ${a + n + 2}`, `3 ${a} ${a + n + 2} ${a + n + 1}`);
  }
  plyAscii(meshPly, `element vertex ${rows.length}\nproperty float x\nproperty float y\nproperty float z\n` +
    `element face ${faces.length}\nproperty list uchar int vertex_indices\n`, rows.concat(faces));
}

const cases = [];  // [label, input, encoder flags]
for (const bpp of ['1', '2', '4']) cases.push([`surface_hf_${bpp}bpp`, surface, ['-point_cloud', '-method', 'heightfield', '-bpp', bpp]]);
cases.push(['surface_attributes_hf', attributed, ['-point_cloud', '-method', 'heightfield', '-bpp', '8']]);
cases.push(['surface_kd_tree', surface, ['-point_cloud', '-method', 'kd_tree']]);
cases.push(['surface_kd_tree_qp14_cl10', surface, ['-point_cloud', '-method', 'kd_tree', '-qp', '14', '-cl', '10']]);
cases.push(['surface_sequential', surface, ['-point_cloud', '-method', 'sequential']]);
cases.push(['surface_attributes_kd_tree', attributed, ['-point_cloud', '-method', 'kd_tree']]);
cases.push(['surface_attributes_sequential_float_positions', attributed, ['-point_cloud', '-method', 'sequential', '-qp', '0']]);
cases.push(['mesh_edgebreaker', meshPly, ['-method', 'edgebreaker']]);
cases.push(['mesh_sequential', meshPly, ['-method', 'sequential']]);

const haveModels = models && fs.existsSync(path.join(models, 'bunny.ply'));
if (haveModels) {
  for (const bpp of ['0.5', '2', '4']) cases.push([`bunny_hf_${bpp}bpp`, path.join(models, 'bunny.ply'), ['-point_cloud', '-method', 'heightfield', '-bpp', bpp]]);
  cases.push(['bunny_kd_tree', path.join(models, 'bunny.ply'), ['-point_cloud', '-method', 'kd_tree']]);
  if (fs.existsSync(path.join(models, 'dragon.ply'))) {
    for (const bpp of ['1', '2']) cases.push([`dragon_hf_${bpp}bpp`, path.join(models, 'dragon.ply'), ['-point_cloud', '-method', 'heightfield', '-bpp', bpp]]);
    cases.push(['dragon_kd_tree', path.join(models, 'dragon.ply'), ['-point_cloud', '-method', 'kd_tree']]);
  }
} else {
  console.log(`note: models folder ${models || '(none given)'} absent: bunny and dragon cases skipped`);
}

const encoded = {};
for (const [label, input, flags] of cases) {
  const drc = path.join(tmp, label + '.drc');
  const extra = flags.includes('heightfield') ? ['-quiet'] : [];
  run('hfdraco_encoder', '-i', input, '-o', drc, ...flags, ...extra);
  const bytes = fs.readFileSync(drc);
  encoded[label] = bytes;
  const { result } = decodeBoth(label, bytes);
  if (result) {
    const method = flags[flags.indexOf('-method') + 1];
    const expected = { heightfield: 'heightfield', kd_tree: 'kd_tree', sequential: flags.includes('-point_cloud') ? 'sequential' : 'mesh_sequential', edgebreaker: 'edgebreaker' }[method];
    check(result.method === expected, `${label}: method ${result.method}, expected ${expected}`);
    console.log(`ok ${label}: ${bytes.length} bytes, ${result.pointCount} points${result.faceCount ? `, ${result.faceCount} faces` : ''}, attributes [${Object.keys(result.attributes)}]`);
  }
}
// The attributes the glTF extension maps by unique id are reported with their ids.
{
  const r = decoder.decode(encoded.surface_attributes_hf);
  const ids = r.attributeList.map((a) => a.uniqueId);
  check(new Set(ids).size === ids.length && r.attributeList[0].name === 'POSITION' && r.attributeList[0].itemSize === 3,
    'attributeList: POSITION first, unique ids distinct');
  const colour = r.attributeList.find((a) => a.name === 'COLOR_0');
  check(colour && colour.componentType === 5121 && colour.itemSize === 3, 'attributeList: COLOR_0 unsigned byte VEC3');
}

// The Draco stream of the first KHR_draco_mesh_compression primitive of a .gltf with a data: URI.
function extractDracoStream(gltfFile) {
  if (!fs.existsSync(gltfFile)) return null;
  const gltf = JSON.parse(fs.readFileSync(gltfFile, 'utf8'));
  const data = Buffer.from(gltf.buffers[0].uri.split(',', 2)[1], 'base64');
  const ext = gltf.meshes[0].primitives[0].extensions.KHR_draco_mesh_compression;
  const view = gltf.bufferViews[ext.bufferView];
  return data.subarray(view.byteOffset || 0, (view.byteOffset || 0) + view.byteLength);
}

// ---- damaged input ----
let threw = 0;
function expectThrowLikeNative(label, bytes) {
  const { native, error } = decodeBoth(label, bytes);
  check(!native.ok, `${label}: the native decoder accepts it (test input not damaged enough)`);
  if (error) ++threw;
  return error;
}
let seed = 12345;
const random = () => ((seed = (seed * 1103515245 + 12345) >>> 0) >>> 8) & 0xff;
const garbage = Buffer.from(Array.from({ length: 4096 }, random));
expectThrowLikeNative('garbage', garbage);
expectThrowLikeNative('garbage_with_magic', Buffer.concat([Buffer.from('DRACO'), garbage]));
expectThrowLikeNative('header_only', encoded.surface_hf_2bpp.subarray(0, 11));
expectThrowLikeNative('short_magic', Buffer.from('DRA'));
// An unknown method byte in a valid header.
{
  const b = Buffer.from(encoded.surface_kd_tree);
  b[8] = 77;
  expectThrowLikeNative('unknown_method', b);
}
const hf = encoded.surface_hf_2bpp;
for (const n of [12, 16, 24, 40, 64]) expectThrowLikeNative(`heightfield_truncated_${n}`, hf.subarray(0, n));
const kd = encoded.surface_kd_tree;
for (const f of [0.1, 0.5, 0.9]) expectThrowLikeNative(`kd_tree_truncated_${f}`, kd.subarray(0, Math.floor(kd.length * f)));
for (const f of [0.5, 0.9]) expectThrowLikeNative(`edgebreaker_truncated_${f}`, encoded.mesh_edgebreaker.subarray(0, Math.floor(encoded.mesh_edgebreaker.length * f)));
// Cut inside the embedded coefficient data, or with flipped bytes: whatever the native
// decoder does (a coarser decode or an error), the WebAssembly decoder does the same.
for (const f of [0.3, 0.6, 0.95]) decodeBoth(`heightfield_cut_${f}`, hf.subarray(0, Math.floor(hf.length * f)));
for (let k = 0; k < 12; ++k) {
  const b = Buffer.from(hf);
  const at = 11 + ((k * 7919) % (b.length - 11));
  b[at] ^= 1 << (k % 8);
  decodeBoth(`heightfield_flip_${k}`, b);
}
check(threw >= 15, `only ${threw} damaged inputs threw`);
// A stock stream declaring 67,108,864 points without their data (fuzz finding kept in
// testdata/regressions): Draco allocates 805 MB first, then fails like the native decoder.
const huge = extractDracoStream(path.join(path.dirname(new URL(import.meta.url).pathname),
  '../../testdata/regressions/gltf_expand/draco-sequential-huge-point-count.gltf'));
if (huge) {
  expectThrowLikeNative('huge_point_count', huge);
  // 2^30 points: an allocation beyond the 2 GB WebAssembly memory, refused with an error (the
  // native decoder is not run on it: it would try to allocate 12 GB). No abort, nothing left.
  const bigger = Buffer.from(huge);
  check(bigger.readUInt32LE(11) === 67108864, 'huge_point_count: point count at byte 11');
  bigger.writeUInt32LE(1 << 30, 11);
  const before = decoder.heapInUse();
  try {
    decoder.decode(bigger);
    check(false, 'a stream declaring 2^30 points decodes');
  } catch (e) {
    check(e instanceof Error && !(e instanceof WebAssembly.RuntimeError) && /allocate|memory/.test(e.message),
      `2^30 points: ${e}`);
  }
  check(decoder.heapInUse() === before, '2^30 points: memory left allocated');
} else {
  console.log('note: testdata/regressions/gltf_expand/draco-sequential-huge-point-count.gltf absent');
}
try {
  decoder.decode('not bytes');
  check(false, 'a string is refused');
} catch (e) {
  check(e instanceof TypeError, `a string is refused with a TypeError (${e})`);
}

// Still healthy after all the errors, and memory back where it was.
{
  const before = decoder.heapInUse();
  const r = decoder.decode(encoded.surface_hf_2bpp);
  check(r.pointCount > 0 && decoder.heapInUse() === before, 'decoder healthy after the errors, no leak');
}

console.log(`${checks} checks, ${failures} failures`);
process.exit(failures ? 1 : 0);

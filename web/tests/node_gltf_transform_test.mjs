// The glTF-Transform extensions and CLI command of build/web/gltf-transform against the native
// tools, in Node:
//  - a wrapped generated surface and the bunny (where ../shared/models has it): the stream
//    glTF-Transform writes is byte for byte the one `hfdraco_gltf compress` writes, with the same
//    extension JSON and accessors; a file written by either decodes to the same points in the
//    other; positions equal hfdraco_decoder's;
//  - a mixed scene (a textured indexed mesh with a material, a point cloud with colours): only
//    the points are compressed, the rest comes back unchanged;
//  - KHR_draco_mesh_compression point clouds (hfdraco_gltf -method kd_tree) read through the
//    replacement Draco extension, and point clouds written by it read by hfdraco_gltf expand;
//  - the CLI: `hfdraco` with --bpp, --bytes, --psnr (same bytes as hfdraco_gltf), help text,
//    bad options, and other commands with the same config (inspect, copy, draco);
//  - extensionsRequired; malformed extension JSON and bad options give clear errors;
//  - Khronos glTF-Validator: 0 errors on every output.
//
// Usage: node node_gltf_transform_test.mjs --web build/web --bin build/bin --tmp DIR
//            [--models DIR] [--validator DIR]
// Exit code 77 = skipped (no WebAssembly encoder or no glTF-Transform in build/web/node_modules).
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { createRequire } from 'node:module';

const SKIP = 77;
const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const web = path.resolve(args.web || 'build/web');
const bin = path.resolve(args.bin || 'build/bin');
const tmp = path.resolve(args.tmp || fs.mkdtempSync('/tmp/hfdraco_web_gt_'));
const models = args.models ? path.resolve(args.models) : '';
const validatorDir = args.validator ? path.resolve(args.validator) : '';

for (const file of ['hfdraco_encoder.mjs', 'hfdraco_decoder.mjs', 'gltf-transform/index.mjs',
                    'node_modules/@gltf-transform/core/package.json', 'node_modules/@gltf-transform/cli/bin/cli.js',
                    'node_modules/draco3dgltf/package.json']) {
  if (!fs.existsSync(path.join(web, file))) {
    console.log(`SKIP: no ${file} in ${web} (run scripts/web.sh; needs emscripten and npm)`);
    process.exit(SKIP);
  }
}
for (const tool of ['hfdraco_gltf', 'hfdraco_decoder', 'hfdraco_make_surface']) {
  if (!fs.existsSync(path.join(bin, tool))) {
    console.log(`SKIP: ${tool} not built in ${bin}`);
    process.exit(SKIP);
  }
}
fs.rmSync(tmp, { recursive: true, force: true });
fs.mkdirSync(tmp, { recursive: true });

const requireWeb = createRequire(path.join(web, 'node_modules', 'x.js'));
// The ES module builds, which the extensions import (require.resolve would give the CommonJS
// ones: a second copy of every class).
const esm = (name) => import(path.join(web, 'node_modules', name, 'dist/index.js'));
const core = await esm('@gltf-transform/core');
const { ALL_EXTENSIONS, KHRDracoMeshCompression } = await esm('@gltf-transform/extensions');
const draco3d = requireWeb('draco3dgltf');
const hf = await import(path.join(web, 'gltf-transform/index.mjs'));
const { Document, NodeIO, Primitive } = core;
const { HfdracoPointCloudCompression, KHRDracoPointsCompression, hfdraco } = hf;

let validator = null;
if (validatorDir && fs.existsSync(path.join(validatorDir, 'package.json'))) {
  validator = createRequire(import.meta.url)(validatorDir);
} else {
  console.log('note: no gltf-validator (scripts/setup.sh installs it into build/node); validation not run');
}

let failures = 0;
let checks = 0;
function check(condition, message) {
  ++checks;
  if (!condition) {
    ++failures;
    console.log(`FAIL: ${message}`);
  }
  return condition;
}
const run = (tool, ...toolArgs) => execFileSync(path.join(bin, tool), toolArgs, { stdio: ['ignore', 'pipe', 'pipe'] });
const file = (name) => path.join(tmp, name);

const dependencies = {
  ...(await hf.hfdracoDependencies()),
  'draco3d.decoder': await draco3d.createDecoderModule(),
  'draco3d.encoder': await draco3d.createEncoderModule(),
};
const hfDecoder = dependencies['hfdraco.decoder'];
const extensions = [...ALL_EXTENSIONS.filter((e) => e.EXTENSION_NAME !== 'KHR_draco_mesh_compression'),
                    KHRDracoPointsCompression, HfdracoPointCloudCompression];
const io = new NodeIO().registerExtensions(extensions).registerDependencies(dependencies);
const HF = 'HFDRACO_point_cloud_compression';
const DRACO = 'KHR_draco_mesh_compression';

// --- GLB helpers. ---
function readGlb(name) {
  const bytes = fs.readFileSync(name);
  const jsonLength = bytes.readUInt32LE(12);
  const json = JSON.parse(bytes.subarray(20, 20 + jsonLength).toString('utf8'));
  const binStart = 20 + jsonLength;
  const bin = binStart < bytes.length ? bytes.subarray(binStart + 8, binStart + 8 + bytes.readUInt32LE(binStart)) : Buffer.alloc(0);
  return { json, bin };
}
function writeGlb(name, { json, bin }) {
  let text = Buffer.from(JSON.stringify(json), 'utf8');
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const padded = Buffer.concat([bin, Buffer.alloc((4 - (bin.length % 4)) % 4)]);
  const header = Buffer.alloc(12);
  header.write('glTF', 0, 'latin1');
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + text.length + (padded.length ? 8 + padded.length : 0), 8);
  const chunk = (type, data) => {
    const h = Buffer.alloc(8);
    h.writeUInt32LE(data.length, 0);
    h.write(type, 4, 'latin1');
    return Buffer.concat([h, data]);
  };
  fs.writeFileSync(name, Buffer.concat([header, chunk('JSON', text), ...(padded.length ? [chunk('BIN\0', padded)] : [])]));
}
// The compressed streams of a GLB: [{mesh, primitive, name, ext, bytes, primDef}].
function streams(name) {
  const { json, bin } = readGlb(name);
  const out = [];
  (json.meshes || []).forEach((mesh, m) => mesh.primitives.forEach((primDef, p) => {
    for (const ext of [HF, DRACO]) {
      const e = primDef.extensions && primDef.extensions[ext];
      if (!e) continue;
      const view = json.bufferViews[e.bufferView];
      out.push({ mesh: m, primitive: p, name: ext, ext: e, primDef, json,
                 bytes: bin.subarray(view.byteOffset || 0, (view.byteOffset || 0) + view.byteLength) });
    }
  }));
  return out;
}
function sameBytes(a, b) {
  return a.length === b.length && Buffer.compare(Buffer.from(a), Buffer.from(b)) === 0;
}
function sameArray(a, b) {
  if (!a || !b || a.length !== b.length) return false;
  for (let i = 0; i < a.length; ++i) if (!Object.is(a[i], b[i])) return false;
  return true;
}
async function validate(label, name) {
  if (!validator) return;
  const report = await validator.validateBytes(new Uint8Array(fs.readFileSync(name)), { uri: path.basename(name), maxIssues: 100 });
  const errors = report.issues.messages.filter((m) => m.severity === 0);
  check(report.issues.numErrors === 0,
    `${label}: glTF-Validator reports ${report.issues.numErrors} errors: ${errors.slice(0, 3).map((m) => `${m.code} ${m.pointer} ${m.message}`).join('; ')}`);
}
// Native decode of a .drc: positions as written by hfdraco_decoder (binary PLY, x y z first).
function nativePositions(bytes, label) {
  const drc = file(`${label.replace(/\W+/g, '_')}.drc`);
  fs.writeFileSync(drc, bytes);
  run('hfdraco_decoder', '-i', drc, '-o', drc + '.ply');
  const ply = fs.readFileSync(drc + '.ply');
  const end = ply.indexOf('end_header\n');
  const header = ply.subarray(0, end).toString('latin1');
  const count = Number(/element vertex (\d+)/.exec(header)[1]);
  const props = header.split('\n').filter((l) => l.startsWith('property')).length;
  const sizes = { float: 4, uchar: 1, char: 1, short: 2, ushort: 2, int: 4, uint: 4, double: 8 };
  let stride = 0;
  let inVertex = false;
  for (const line of header.split('\n')) {
    const w = line.trim().split(/\s+/);
    if (w[0] === 'element') inVertex = w[1] === 'vertex';
    else if (w[0] === 'property' && inVertex) stride += sizes[w[1]];
  }
  const view = new DataView(ply.buffer, ply.byteOffset + end + 11);
  const out = new Float32Array(count * 3);
  for (let i = 0; i < count; ++i) for (let k = 0; k < 3; ++k) out[3 * i + k] = view.getFloat32(i * stride + 4 * k, true);
  void props;
  return out;
}
function pointPrimitives(document) {
  return document.getRoot().listMeshes().flatMap((m) => m.listPrimitives()).filter((p) => p.getMode() === Primitive.Mode.POINTS);
}
async function expectReject(label, promise, pattern) {
  try {
    await promise;
    check(false, `${label}: no error`);
  } catch (error) {
    check(pattern.test(error.message), `${label}: message "${error.message}" does not match ${pattern}`);
  }
}

// --- 1. Wrapped point clouds: glTF-Transform and hfdraco_gltf write the same stream. ---
const clouds = [];
run('hfdraco_make_surface', '-o', file('surface.ply'), '-n', '20000');
clouds.push(['surface', file('surface.ply')]);
if (models && fs.existsSync(path.join(models, 'bunny.ply'))) clouds.push(['bunny', path.join(models, 'bunny.ply')]);
else console.log('note: no bunny.ply in the models folder; bunny not tested');

for (const [label, ply] of clouds) {
  const plain = file(`${label}.glb`);
  run('hfdraco_gltf', 'wrap', ply, plain);
  const native = file(`${label}_native_hf.glb`);
  run('hfdraco_gltf', 'compress', plain, native, '-bpp', '2');

  const document = await io.read(plain);
  const inputCount = pointPrimitives(document)[0].getAttribute('POSITION').getCount();
  await document.transform(hfdraco({ bitsPerPoint: 2 }));
  const ours = file(`${label}_gt_hf.glb`);
  await io.write(ours, document);
  const [a] = streams(ours);
  const [b] = streams(native);
  check(a && a.name === HF, `${label}: glTF-Transform wrote ${HF}`);
  if (!a || !b) continue;
  check(sameBytes(a.bytes, b.bytes), `${label}: stream of glTF-Transform (${a.bytes.length} bytes) differs from hfdraco_gltf's (${b.bytes.length} bytes)`);
  check(JSON.stringify(a.ext.attributes) === JSON.stringify(b.ext.attributes),
    `${label}: attributes ${JSON.stringify(a.ext.attributes)} vs native ${JSON.stringify(b.ext.attributes)}`);
  const accA = a.json.accessors[a.primDef.attributes.POSITION];
  const accB = b.json.accessors[b.primDef.attributes.POSITION];
  check(accA.count === accB.count && JSON.stringify(accA.min) === JSON.stringify(accB.min) &&
        JSON.stringify(accA.max) === JSON.stringify(accB.max) && accA.bufferView === undefined,
    `${label}: POSITION accessor ${JSON.stringify(accA)} vs native ${JSON.stringify(accB)}`);
  check(a.json.extensionsRequired.includes(HF) && a.json.extensionsUsed.includes(HF), `${label}: ${HF} used and required`);
  await validate(`${label} (glTF-Transform)`, ours);

  // Each file decodes identically in the other tool; positions equal hfdraco_decoder's.
  const expected = nativePositions(b.bytes, label);
  const readNative = await io.read(native);
  const pNative = pointPrimitives(readNative)[0].getAttribute('POSITION').getArray();
  check(sameArray(pNative, expected), `${label}: glTF-Transform's decode of the hfdraco_gltf file differs from hfdraco_decoder`);
  check(pNative.length / 3 === accB.count && accB.count > 0.5 * inputCount,
    `${label}: ${pNative.length / 3} decoded points (accessor ${accB.count}, input ${inputCount})`);
  const expanded = file(`${label}_gt_hf_expanded.glb`);
  run('hfdraco_gltf', 'expand', ours, expanded);
  const plainIo = new NodeIO();
  const pExpanded = pointPrimitives(await plainIo.read(expanded))[0].getAttribute('POSITION').getArray();
  check(sameArray(pExpanded, expected), `${label}: hfdraco_gltf expand of the glTF-Transform file differs from hfdraco_decoder`);

  // Without the extension registered the file is refused, as glTF-Transform does for Draco.
  await expectReject(`${label}: read without the extension`, plainIo.read(ours), /Missing required extension, "HFDRACO_point_cloud_compression"/);
  console.log(`${label}: ${inputCount} points -> ${accA.count}, ${a.bytes.length} bytes (same as hfdraco_gltf)`);
}

// --- 2. A mixed scene: a textured mesh with a material, and a point cloud with colours. ---
function png2x2() {
  // A 2x2 RGB PNG (zlib stored block), made here so the test needs no image file.
  const crcTable = Array.from({ length: 256 }, (_, n) => {
    let c = n;
    for (let k = 0; k < 8; ++k) c = c & 1 ? 0xedb88320 ^ (c >>> 1) : c >>> 1;
    return c >>> 0;
  });
  const crc = (buf) => { let c = 0xffffffff; for (const b of buf) c = crcTable[(c ^ b) & 0xff] ^ (c >>> 8); return (c ^ 0xffffffff) >>> 0; };
  const chunk = (type, data) => {
    const len = Buffer.alloc(4); len.writeUInt32BE(data.length);
    const td = Buffer.concat([Buffer.from(type, 'latin1'), data]);
    const c = Buffer.alloc(4); c.writeUInt32BE(crc(td));
    return Buffer.concat([len, td, c]);
  };
  const ihdr = Buffer.from([0, 0, 0, 2, 0, 0, 0, 2, 8, 2, 0, 0, 0]);
  const raw = Buffer.from([0, 255, 0, 0, 0, 255, 0, 0, 0, 0, 255, 255, 255, 255]);
  let a = 1, b = 0;
  for (const x of raw) { a = (a + x) % 65521; b = (b + a) % 65521; }
  const adler = Buffer.alloc(4); adler.writeUInt32BE(((b << 16) | a) >>> 0);
  const zlib = Buffer.concat([Buffer.from([0x78, 0x01, 0x01, raw.length, 0, ~raw.length & 0xff, 0xff]), raw, adler]);
  return new Uint8Array(Buffer.concat([Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]), chunk('IHDR', ihdr), chunk('IDAT', zlib), chunk('IEND', Buffer.alloc(0))]));
}
const surfaceDoc = await io.read(file('surface.glb'));
const surfacePositions = pointPrimitives(surfaceDoc)[0].getAttribute('POSITION').getArray();
function mixedScene() {
  const doc = new Document();
  const buffer = doc.createBuffer();
  const texture = doc.createTexture('checker').setImage(png2x2()).setMimeType('image/png');
  const material = doc.createMaterial('painted').setBaseColorTexture(texture).setRoughnessFactor(0.7);
  const quad = doc.createPrimitive()
    .setAttribute('POSITION', doc.createAccessor().setType('VEC3').setBuffer(buffer)
      .setArray(new Float32Array([0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0])))
    .setAttribute('TEXCOORD_0', doc.createAccessor().setType('VEC2').setBuffer(buffer)
      .setArray(new Float32Array([0, 0, 1, 0, 1, 1, 0, 1])))
    .setIndices(doc.createAccessor().setType('SCALAR').setBuffer(buffer).setArray(new Uint16Array([0, 1, 2, 0, 2, 3])))
    .setMaterial(material);
  const count = surfacePositions.length / 3;
  const colours = new Uint8Array(4 * count);
  for (let i = 0; i < count; ++i) colours.set([i % 256, (3 * i) % 256, 128, 255], 4 * i);
  const points = doc.createPrimitive().setMode(Primitive.Mode.POINTS)
    .setAttribute('POSITION', doc.createAccessor().setType('VEC3').setBuffer(buffer).setArray(surfacePositions.slice()))
    .setAttribute('COLOR_0', doc.createAccessor().setType('VEC4').setBuffer(buffer).setNormalized(true).setArray(colours));
  const scene = doc.createScene();
  scene.addChild(doc.createNode('quad').setMesh(doc.createMesh('quad').addPrimitive(quad)));
  scene.addChild(doc.createNode('scan').setMesh(doc.createMesh('scan').addPrimitive(points)));
  return doc;
}
{
  const plain = file('mixed.glb');
  await io.write(plain, mixedScene());
  await validate('mixed scene (plain)', plain);
  const doc = await io.read(plain);
  await doc.transform(hfdraco({ bitsPerPoint: 3 }));
  const ours = file('mixed_gt_hf.glb');
  await io.write(ours, doc);
  await validate('mixed scene (glTF-Transform, hfdraco)', ours);
  const native = file('mixed_native_hf.glb');
  run('hfdraco_gltf', 'compress', plain, native, '-bpp', '3');
  const [a] = streams(ours);
  const [b] = streams(native);
  check(streams(ours).length === 1 && a.mesh === 1, 'mixed scene: exactly the point cloud is compressed');
  check(a && b && sameBytes(a.bytes, b.bytes), 'mixed scene: stream differs from hfdraco_gltf\'s');
  const back = await io.read(ours);
  const [quadBack] = back.getRoot().listMeshes()[0].listPrimitives();
  check(quadBack.getMode() === Primitive.Mode.TRIANGLES && sameArray(quadBack.getIndices().getArray(), [0, 1, 2, 0, 2, 3]) &&
        sameArray(quadBack.getAttribute('POSITION').getArray(), [0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0]),
    'mixed scene: the mesh comes back unchanged');
  const mat = quadBack.getMaterial();
  check(mat && mat.getName() === 'painted' && mat.getRoughnessFactor() === 0.7 &&
        sameBytes(mat.getBaseColorTexture().getImage(), png2x2()), 'mixed scene: material and texture unchanged');
  const pointsBack = pointPrimitives(back)[0];
  const colour = pointsBack.getAttribute('COLOR_0');
  check(colour.getArray() instanceof Uint8Array && colour.getNormalized() && colour.getElementSize() === 4 &&
        colour.getCount() === pointsBack.getAttribute('POSITION').getCount(), 'mixed scene: colours decoded as normalized RGBA bytes');
  check(sameArray(pointsBack.getAttribute('POSITION').getArray(), nativePositions(a.bytes, 'mixed')),
    'mixed scene: decoded positions differ from hfdraco_decoder');
  const expanded = file('mixed_gt_hf_expanded.glb');
  run('hfdraco_gltf', 'expand', ours, expanded);
  await validate('mixed scene (hfdraco_gltf expand of glTF-Transform output)', expanded);
}

// Nothing to compress (a mesh only): the extension is neither used nor required, as
// glTF-Transform's Draco extension does when it compressed nothing.
{
  const doc = mixedScene();
  doc.getRoot().listMeshes()[1].dispose();
  await doc.transform(hfdraco());
  await io.write(file('mesh_only.glb'), doc);
  const { json } = readGlb(file('mesh_only.glb'));
  check(!(json.extensionsUsed || []).includes(HF) && !(json.extensionsRequired || []).includes(HF) &&
        json.meshes.length === 1 && json.meshes[0].primitives[0].indices !== undefined,
    `mesh only: extensionsUsed ${JSON.stringify(json.extensionsUsed)}, extensionsRequired ${JSON.stringify(json.extensionsRequired)}`);
}

// --- 3. KHR_draco_mesh_compression point clouds, both ways. ---
{
  const kd = file('surface_kd.glb');
  run('hfdraco_gltf', 'compress', file('surface.glb'), kd, '-method', 'kd_tree');
  const stockIo = new NodeIO().registerExtensions([KHRDracoMeshCompression]).registerDependencies(dependencies);
  await expectReject('stock KHRDracoMeshCompression on a point cloud', stockIo.read(kd), /Unknown geometry type/);
  const doc = await io.read(kd);
  const [s] = streams(kd);
  const decoded = pointPrimitives(doc)[0].getAttribute('POSITION').getArray();
  check(sameArray(decoded, nativePositions(s.bytes, 'kd')), 'kd-tree point cloud: positions differ from hfdraco_decoder');
  check(sameArray(decoded, hfDecoder.decode(s.bytes).positions), 'kd-tree point cloud: positions differ from the hfdraco WebAssembly decoder');

  // Written by the replacement extension: a Draco mesh and a Draco point cloud in one file.
  const mixed = await io.read(file('mixed.glb'));
  await mixed.transform(hf.dracoPoints());
  const out = file('mixed_draco.glb');
  await io.write(out, mixed);
  await validate('mixed scene (Draco mesh + Draco points)', out);
  const ds = streams(out);
  check(ds.length === 2 && ds.every((x) => x.name === DRACO), `mixed scene with draco(): ${ds.length} Draco streams`);
  const expanded = file('mixed_draco_expanded.glb');
  run('hfdraco_gltf', 'expand', out, expanded);
  const plainBack = await new NodeIO().read(expanded);
  const p = pointPrimitives(plainBack)[0];
  check(p && p.getAttribute('POSITION').getCount() === surfacePositions.length / 3,
    'Draco points written by glTF-Transform: hfdraco_gltf expand gives the input count');
  const back = await io.read(out);
  check(pointPrimitives(back)[0].getAttribute('POSITION').getCount() === surfacePositions.length / 3 &&
        back.getRoot().listMeshes()[0].listPrimitives()[0].getIndices().getCount() === 6,
    'Draco mesh + points read back by glTF-Transform');
  const pts = pointPrimitives(back)[0].getAttribute('POSITION').getArray();
  const ds2 = streams(out).find((x) => x.mesh === 1);
  check(sameArray(pts, nativePositions(ds2.bytes, 'gt_kd')), 'Draco points written by glTF-Transform: positions equal hfdraco_decoder');
}

// --- 4. Malformed extension JSON and bad options. ---
{
  const good = readGlb(file('surface_gt_hf.glb'));
  const variants = [
    ['bufferView out of range', (j) => { j.meshes[0].primitives[0].extensions[HF].bufferView = 99; }, /bufferView: 99 is not a bufferView/],
    ['bufferView not an integer', (j) => { j.meshes[0].primitives[0].extensions[HF].bufferView = '0'; }, /bufferView: must be a bufferView index/],
    ['no POSITION', (j) => { j.meshes[0].primitives[0].extensions[HF].attributes = {}; }, /attributes: POSITION is required/],
    ['attributes not an object', (j) => { j.meshes[0].primitives[0].extensions[HF].attributes = [0]; }, /attributes: must be an object/],
    ['unknown unique id', (j) => { j.meshes[0].primitives[0].extensions[HF].attributes.POSITION = 7; }, /no attribute of unique id 7/],
    ['not POINTS', (j) => { j.meshes[0].primitives[0].mode = 4; }, /mode must be 0 \(POINTS\)/],
    ['wrong count', (j) => { j.accessors[j.meshes[0].primitives[0].attributes.POSITION].count = 5; }, /has count 5, the stream decodes/],
    ['extension not an object', (j) => { j.meshes[0].primitives[0].extensions[HF] = 3; }, /must be an object/],
  ];
  for (const [label, edit, pattern] of variants) {
    const copy = { json: JSON.parse(JSON.stringify(good.json)), bin: good.bin };
    edit(copy.json);
    const name = file(`bad_${label.replace(/\W+/g, '_')}.glb`);
    writeGlb(name, copy);
    await expectReject(`malformed: ${label}`, io.read(name), pattern);
  }
  const corrupt = { json: good.json, bin: Buffer.from(good.bin) };
  const view = good.json.bufferViews[good.json.meshes[0].primitives[0].extensions[HF].bufferView];
  corrupt.bin.fill(0, view.byteOffset || 0, (view.byteOffset || 0) + 8);
  writeGlb(file('bad_stream.glb'), corrupt);
  await expectReject('malformed: damaged stream', io.read(file('bad_stream.glb')), /cannot decode bufferView/);

  const doc = await io.read(file('surface.glb'));
  await doc.transform(hfdraco({ bitsPerPoint: 0 }));
  await expectReject('bad option bitsPerPoint 0', io.write(file('never.glb'), doc), /bitsPerPoint expects a rate in \(0, 1000\]/);
  const doc2 = await io.read(file('surface.glb'));
  await doc2.transform(hfdraco({ bpp: 2 }));
  await expectReject('unknown option', io.write(file('never.glb'), doc2), /unknown option "bpp"/);
  const noEncoder = new NodeIO().registerExtensions([HfdracoPointCloudCompression])
    .registerDependencies({ 'hfdraco.decoder': hfDecoder });
  const doc3 = await noEncoder.read(file('surface.glb'));
  await doc3.transform(hfdraco());
  await expectReject('no encoder installed', noEncoder.write(file('never.glb'), doc3), /Please install extension dependency, "hfdraco.encoder"/);
}

// --- 5. The CLI. ---
const cli = path.join(web, 'node_modules/@gltf-transform/cli/bin/cli.js');
const config = path.join(web, 'gltf-transform/hfdraco.config.mjs');
const gltfTransform = (...cliArgs) => spawnSync(process.execPath, [cli, '--config', config, ...cliArgs],
  { encoding: 'utf8', cwd: tmp, env: { ...process.env, NO_COLOR: '1' } });
{
  const help = gltfTransform('hfdraco', '--help');
  check(help.status === 0 && /--bpp/.test(help.stdout) && /--bytes/.test(help.stdout) && /--psnr/.test(help.stdout) &&
        /HFDRACO_point_cloud_compression/.test(help.stdout), `hfdraco --help: status ${help.status}, ${help.stdout.slice(0, 200)}${help.stderr}`);
  const list = gltfTransform('--help');
  check(list.status === 0 && /hfdraco/.test(list.stdout) && /draco/.test(list.stdout), 'gltf-transform --help lists hfdraco and draco');
  const rates = [['--bpp', '2', '-bpp'], ['--bytes', '3000', '-bytes'], ['--psnr', '55', '-psnr']];
  for (const [flag, value, nativeFlag] of rates) {
    const out = file(`cli${flag.replace(/-/g, '_')}.glb`);
    const r = gltfTransform('hfdraco', file('surface.glb'), out, flag, value);
    if (!check(r.status === 0, `CLI hfdraco ${flag} ${value}: status ${r.status}: ${r.stderr}${r.stdout}`)) continue;
    const native = file(`native${nativeFlag.replace(/-/g, '_')}.glb`);
    run('hfdraco_gltf', 'compress', file('surface.glb'), native, nativeFlag, value);
    const [a] = streams(out);
    const [b] = streams(native);
    check(a && b && sameBytes(a.bytes, b.bytes), `CLI hfdraco ${flag} ${value}: stream differs from hfdraco_gltf ${nativeFlag} ${value}`);
    if (flag === '--bytes') check(a && a.bytes.length <= 3000, `CLI --bytes 3000 wrote ${a && a.bytes.length} bytes`);
    await validate(`CLI hfdraco ${flag} ${value}`, out);
  }
  // The colour and normals options reach the encoder as hfdraco_gltf's flags do.
  const extra = [[['--bpp', '3', '--normals', 'derived'], ['-bpp', '3', '-normals', 'derived']],
                 [['--bpp', '3', '--color-codec', 'draco', '--color-weight', '2'], ['-bpp', '3', '-color_codec', 'draco', '-color_weight', '2']]];
  for (const [flags, nativeFlags] of extra) {
    const out = file(`cli_${flags[2].replace(/-/g, '')}.glb`);
    const r = gltfTransform('hfdraco', file('surface.glb'), out, ...flags);
    if (!check(r.status === 0, `CLI hfdraco ${flags.join(' ')}: status ${r.status}: ${r.stderr}${r.stdout}`)) continue;
    const native = file(`native_${flags[2].replace(/-/g, '')}.glb`);
    run('hfdraco_gltf', 'compress', file('surface.glb'), native, ...nativeFlags);
    const [a] = streams(out);
    const [b] = streams(native);
    check(a && b && sameBytes(a.bytes, b.bytes), `CLI hfdraco ${flags.join(' ')}: stream differs from hfdraco_gltf ${nativeFlags.join(' ')}`);
  }
  const bad = [[['--bpp', '-1'], /bitsPerPoint expects a rate in \(0, 1000\]/], [['--bpp', '2', '--psnr', '50'], /only one of/],
               [['--normals', 'estimated'], /normals/],
               [['--bpp', 'abc'], /--bpp expects a number, got "abc"/]];
  for (const [flags, pattern] of bad) {
    const r = gltfTransform('hfdraco', file('surface.glb'), file('never.glb'), ...flags);
    check(r.status !== 0 && pattern.test(r.stderr + r.stdout) && !fs.existsSync(file('never.glb')),
      `CLI hfdraco ${flags.join(' ')}: status ${r.status}, output: ${(r.stderr + r.stdout).slice(0, 300)}`);
  }
  // Other commands with the same config.
  const inspect = gltfTransform('inspect', file('cli__bpp.glb'));
  check(inspect.status === 0 && /POINTS/i.test(inspect.stdout), `CLI inspect of an hfdraco file: status ${inspect.status} ${inspect.stderr}`);
  const copy = gltfTransform('copy', file('cli__bpp.glb'), file('cli_copy.glb'));
  check(copy.status === 0 && !readGlb(file('cli_copy.glb')).json.extensionsUsed?.includes(HF),
    `CLI copy of an hfdraco file decodes it: status ${copy.status} ${copy.stderr}`);
  const dr = gltfTransform('draco', file('mixed.glb'), file('cli_draco.glb'));
  check(dr.status === 0 && streams(file('cli_draco.glb')).length === 2, `CLI draco on the mixed scene (mesh + points): status ${dr.status} ${dr.stderr}`);
  const kdCopy = gltfTransform('copy', file('surface_kd.glb'), file('cli_kd_copy.glb'));
  check(kdCopy.status === 0 && pointPrimitives(await new NodeIO().read(file('cli_kd_copy.glb')))[0].getAttribute('POSITION').getCount() === surfacePositions.length / 3,
    `CLI copy of a kd-tree point cloud decodes it: status ${kdCopy.status} ${kdCopy.stderr}`);
}

console.log(`${checks} checks, ${failures} failures`);
process.exit(failures ? 1 : 0);

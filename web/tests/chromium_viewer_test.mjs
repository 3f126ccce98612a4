// The viewer (build/web/viewer.html) in headless Chromium (Debian's /usr/bin/chromium, driven by
// playwright-core from build/web/node_modules): build/web is served on 127.0.0.1; the viewer
// opens glb files made by hfdraco_gltf (height-field extension, decoded by the plugin's
// worker pool; KHR_draco through three's DRACOLoader), a .drc and damaged files by ?url=, and
// must report the right point count or the decoder's error in document.body.dataset; a
// screenshot must show the model where it should be and background in the corners.
//
// Usage: node chromium_viewer_test.mjs --web build/web --bin build/bin --tmp DIR [--models DIR]
// Exit code 77 = skipped (no web build, Chromium or playwright-core).
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { createRequire } from 'node:module';
import zlib from 'node:zlib';

const SKIP = 77;
const args = {};
for (let i = 2; i + 1 < process.argv.length; i += 2) args[process.argv[i].replace(/^--/, '')] = process.argv[i + 1];
const web = path.resolve(args.web || 'build/web');
const bin = path.resolve(args.bin || 'build/bin');
const tmp = path.resolve(args.tmp || fs.mkdtempSync('/tmp/hfdraco_viewer_'));
const models = args.models ? path.resolve(args.models) : '';
const chromiumPath = process.env.HFDRACO_CHROMIUM || '/usr/bin/chromium';

function skip(message) {
  console.log(`SKIP: ${message}`);
  process.exit(SKIP);
}
for (const f of ['viewer.html', 'viewer.js', 'hfdraco_decoder.mjs', 'hfdraco_decoder.wasm', 'node_modules/three/package.json']) {
  if (!fs.existsSync(path.join(web, f))) skip(`${path.join(web, f)} missing (run scripts/web.sh)`);
}
if (!fs.existsSync(chromiumPath)) skip(`${chromiumPath} missing (Debian package chromium)`);
let chromium;
try {
  ({ chromium } = createRequire(path.join(web, 'package.json'))('playwright-core'));
} catch (e) {
  skip(`playwright-core not installed in ${web}/node_modules (scripts/web.sh installs it)`);
}
for (const tool of ['hfdraco_gltf', 'hfdraco_encoder', 'hfdraco_make_surface', 'hfdraco_tiles']) {
  if (!fs.existsSync(path.join(bin, tool))) skip(`${tool} not built in ${bin}`);
}
fs.rmSync(tmp, { recursive: true, force: true });
fs.mkdirSync(tmp, { recursive: true });

let failures = 0;
function check(condition, message) {
  if (!condition) {
    ++failures;
    console.log(`FAIL: ${message}`);
  }
  return condition;
}
const run = (tool, ...toolArgs) => execFileSync(path.join(bin, tool), toolArgs, { stdio: ['ignore', 'pipe', 'pipe'] });

// ---- test files ----
const data = path.join(tmp, 'data');
fs.mkdirSync(data);
const surface = path.join(data, 'surface.ply');
run('hfdraco_make_surface', '-o', surface, '-n', '30000');
run('hfdraco_gltf', 'wrap', surface, path.join(data, 'surface.glb'));
run('hfdraco_gltf', 'compress', path.join(data, 'surface.glb'), path.join(data, 'surface_hf.glb'), '-bpp', '2', '-quiet');
run('hfdraco_gltf', 'compress', path.join(data, 'surface.glb'), path.join(data, 'surface_kd.glb'), '-method', 'kd_tree');
run('hfdraco_encoder', '-i', surface, '-o', path.join(data, 'surface_hf.drc'), '-point_cloud', '-method', 'heightfield', '-bpp', '3', '-quiet');
fs.writeFileSync(path.join(data, 'garbage.drc'), Buffer.from('this is not a Draco file at all'));
const hfGlb = fs.readFileSync(path.join(data, 'surface_hf.glb'));
// A glb whose height-field stream is cut off after its Draco header: the plugin must fail with
// the decoder's message.
{
  const json = glbJson(hfGlb);
  const view = json.bufferViews[json.meshes[0].primitives[0].extensions.HFDRACO_point_cloud_compression.bufferView];
  const bin = glbBin(hfGlb);
  const damaged = Buffer.from(bin);
  damaged.fill(0, (view.byteOffset || 0) + 12, (view.byteOffset || 0) + view.byteLength);
  fs.writeFileSync(path.join(data, 'surface_hf_damaged.glb'), makeGlb(json, damaged));
}
// The surface with normals and colours: the plugin must hand them to three as attributes.
{
  const rows = [];
  const pts = run('hfdraco_make_surface', '-o', path.join(data, 'small.ply'), '-n', '20000') && readPlyPositions(fs.readFileSync(path.join(data, 'small.ply')));
  for (let i = 0; i < pts.length; i += 3) {
    const [x, y, z] = [pts[i], pts[i + 1], pts[i + 2]];
    const r = Math.hypot(x, y, z) || 1;
    rows.push(`${x} ${y} ${z} ${x / r} ${y / r} ${z / r} ${(i * 7) % 256} ${(i * 13) % 256} ${(i * 29) % 256}`);
  }
  const header = `ply\nformat ascii 1.0\nelement vertex ${rows.length}\nproperty float x\nproperty float y\nproperty float z\n` +
    'property float nx\nproperty float ny\nproperty float nz\nproperty uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n';
  fs.writeFileSync(path.join(data, 'coloured.ply'), header + rows.join('\n') + '\n');
  run('hfdraco_gltf', 'compress', path.join(data, 'coloured.ply'), path.join(data, 'coloured_hf.glb'), '-bpp', '12', '-quiet');
  const normalsOnly = header.replace(/property uchar red\nproperty uchar green\nproperty uchar blue\n/, '');
  fs.writeFileSync(path.join(data, 'normals.ply'), normalsOnly + rows.map((r) => r.split(' ').slice(0, 6).join(' ')).join('\n') + '\n');
  run('hfdraco_gltf', 'compress', path.join(data, 'normals.ply'), path.join(data, 'normals_hf.glb'), '-bpp', '10', '-quiet');
}
// Positions of a binary little-endian float x y z PLY (hfdraco_make_surface's output).
function readPlyPositions(bytes) {
  const end = bytes.indexOf('end_header\n') + 11;
  const header = bytes.subarray(0, end).toString('latin1');
  if (!header.includes('binary_little_endian') || !/property float x\nproperty float y\nproperty float z\n(?!property)/.test(header)) {
    throw new Error('unexpected PLY layout from hfdraco_make_surface');
  }
  const count = Number(/element vertex (\d+)/.exec(header)[1]);
  const out = [];
  for (let i = 0; i < 3 * count; ++i) out.push(bytes.readFloatLE(end + 4 * i));
  return out;
}
// A 3D Tiles tileset of the surface (hfdraco_tiles), a copy whose root content is missing, and
// a JSON with a root but an unknown version.
run('hfdraco_tiles', surface, path.join(data, 'tiles'), '-bpp', '3', '-tile_points', '6000', '-scale', '1', '-quiet');
{
  const tileset = JSON.parse(fs.readFileSync(path.join(data, 'tiles', 'tileset.json'), 'utf8'));
  tileset.root.content.uri = 'tiles/missing.glb';
  fs.writeFileSync(path.join(data, 'tiles', 'broken_tileset.json'), JSON.stringify(tileset));
  fs.writeFileSync(path.join(data, 'future_tileset.json'), JSON.stringify({ asset: { version: '2.0' }, geometricError: 1, root: { geometricError: 0 } }));
}
let bunny = null;
if (models && fs.existsSync(path.join(models, 'bunny.ply'))) {
  bunny = path.join(data, 'bunny_hf.glb');
  run('hfdraco_gltf', 'compress', path.join(models, 'bunny.ply'), bunny, '-bpp', '2', '-quiet');
} else {
  console.log('note: models absent, the bunny case is skipped');
}

function glbChunks(glb) {
  const chunks = [];
  for (let offset = 12; offset < glb.length;) {
    const length = glb.readUInt32LE(offset);
    chunks.push({ type: glb.readUInt32LE(offset + 4), data: glb.subarray(offset + 8, offset + 8 + length) });
    offset += 8 + length;
  }
  return chunks;
}
function glbJson(glb) {
  return JSON.parse(glbChunks(glb).find((c) => c.type === 0x4e4f534a).data.toString('utf8'));
}
function glbBin(glb) {
  return glbChunks(glb).find((c) => c.type === 0x004e4942).data;
}
function makeGlb(json, bin) {
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const binPadded = Buffer.concat([bin, Buffer.alloc((4 - (bin.length % 4)) % 4)]);
  const header = Buffer.alloc(12);
  header.write('glTF', 0);
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + text.length + 8 + binPadded.length, 8);
  const chunk = (type, body) => {
    const h = Buffer.alloc(8);
    h.writeUInt32LE(body.length, 0);
    h.writeUInt32LE(type, 4);
    return Buffer.concat([h, body]);
  };
  return Buffer.concat([header, chunk(0x4e4f534a, text), chunk(0x004e4942, binPadded)]);
}
// The decoded point count the compressor wrote into the POSITION accessor.
function positionCount(glbFile) {
  const json = glbJson(fs.readFileSync(glbFile));
  return json.accessors[json.meshes[0].primitives[0].attributes.POSITION].count;
}

// ---- PNG (8-bit RGB/RGBA, non-interlaced, as Chromium writes screenshots) ----
function decodePng(png) {
  let offset = 8;
  let width = 0, height = 0, colourType = 0;
  const idat = [];
  while (offset < png.length) {
    const length = png.readUInt32BE(offset);
    const type = png.toString('latin1', offset + 4, offset + 8);
    const body = png.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = body.readUInt32BE(0);
      height = body.readUInt32BE(4);
      if (body[8] !== 8 || body[12] !== 0) throw new Error('unsupported PNG (bit depth or interlace)');
      colourType = body[9];
    } else if (type === 'IDAT') {
      idat.push(body);
    }
    offset += 12 + length;
  }
  const channels = { 2: 3, 6: 4 }[colourType];
  if (!channels) throw new Error(`unsupported PNG colour type ${colourType}`);
  const raw = zlib.inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const pixels = Buffer.alloc(height * stride);
  for (let y = 0; y < height; ++y) {
    const filter = raw[y * (stride + 1)];
    const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    for (let x = 0; x < stride; ++x) {
      const a = x >= channels ? pixels[y * stride + x - channels] : 0;
      const b = y > 0 ? pixels[(y - 1) * stride + x] : 0;
      const c = x >= channels && y > 0 ? pixels[(y - 1) * stride + x - channels] : 0;
      let value = line[x];
      if (filter === 1) value += a;
      else if (filter === 2) value += b;
      else if (filter === 3) value += (a + b) >> 1;
      else if (filter === 4) {
        const p = a + b - c;
        const pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        value += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      pixels[y * stride + x] = value & 0xff;
    }
  }
  return { width, height, channels, pixels };
}
const BACKGROUND = [0x1d, 0x21, 0x26];
// Share of pixels in [x0, x1) x [y0, y1) (fractions of the image) that are not background.
function foreground(img, x0, y0, x1, y1) {
  let count = 0, total = 0;
  for (let y = Math.floor(y0 * img.height); y < Math.floor(y1 * img.height); ++y) {
    for (let x = Math.floor(x0 * img.width); x < Math.floor(x1 * img.width); ++x) {
      const i = (y * img.width + x) * img.channels;
      const d = Math.abs(img.pixels[i] - BACKGROUND[0]) + Math.abs(img.pixels[i + 1] - BACKGROUND[1]) + Math.abs(img.pixels[i + 2] - BACKGROUND[2]);
      if (d > 24) ++count;
      ++total;
    }
  }
  return count / total;
}

// ---- server ----
const TYPES = { '.html': 'text/html', '.js': 'text/javascript', '.mjs': 'text/javascript', '.wasm': 'application/wasm',
  '.json': 'application/json', '.glb': 'model/gltf-binary', '.drc': 'application/octet-stream' };
const server = http.createServer((req, res) => {
  const url = decodeURIComponent(new URL(req.url, 'http://x').pathname);
  const root = url.startsWith('/test-data/') ? data : web;
  const file = path.join(root, path.normalize(url.replace(/^\/test-data\//, '/')).replace(/^(\.\.[/\\])+/, ''));
  if (!file.startsWith(root) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
    res.writeHead(404);
    res.end('not found');
    return;
  }
  res.writeHead(200, { 'Content-Type': TYPES[path.extname(file)] || 'application/octet-stream' });
  fs.createReadStream(file).pipe(res);
});
await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
const base = `http://127.0.0.1:${server.address().port}`;

const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist'],
});
const page = await browser.newPage({ viewport: { width: 800, height: 600 } });
const consoleLines = [];
page.on('console', (m) => consoleLines.push(`${m.type()}: ${m.text()}`));
page.on('pageerror', (e) => consoleLines.push(`pageerror: ${e.message}`));

async function openInViewer(file) {
  await page.goto(`${base}/viewer.html?url=/test-data/${file}`);
  await page.waitForFunction(() => ['ok', 'error'].includes(document.body.dataset.status), null, { timeout: 90000 });
  return page.evaluate(() => ({ ...document.body.dataset }));
}

try {
  const cases = [
    ['surface_hf.glb', positionCount(path.join(data, 'surface_hf.glb')), 'HFDRACO_point_cloud_compression'],
    ['surface_kd.glb', 30000, 'KHR_draco_mesh_compression'],
    ['surface_hf.drc', null, 'heightfield'],
    ['coloured_hf.glb', positionCount(path.join(data, 'coloured_hf.glb')), 'HFDRACO_point_cloud_compression', 'COLOR_0'],
    ['normals_hf.glb', positionCount(path.join(data, 'normals_hf.glb')), 'HFDRACO_point_cloud_compression', 'NORMAL'],
  ];
  if (bunny) cases.push(['bunny_hf.glb', positionCount(bunny), 'HFDRACO_point_cloud_compression']);
  for (const [file, expected, method, colours = 'height (no colour or normal attribute)'] of cases) {
    const state = await openInViewer(file);
    if (!check(state.status === 'ok', `${file}: status ${state.status} (${state.error || ''})`)) continue;
    const count = expected ?? nativeCount(path.join(data, file));
    check(Number(state.points) === count, `${file}: viewer shows ${state.points} points, expected ${count}`);
    check(state.method === method, `${file}: method ${state.method}, expected ${method}`);
    check(Number(state.bytes) === fs.statSync(path.join(data, file)).size, `${file}: file bytes ${state.bytes}`);
    check(state.colours === colours, `${file}: coloured by ${state.colours}, expected ${colours}`);
    if (colours !== 'height (no colour or normal attribute)') await checkAttributes(file);
    const shot = await page.screenshot({ path: path.join(tmp, file + '.png') });
    const img = decodePng(shot);
    const centre = foreground(img, 0.4, 0.4, 0.6, 0.6);
    const corners = Math.max(foreground(img, 0, 0.9, 0.05, 1), foreground(img, 0.95, 0.9, 1, 1));
    check(centre > 0.5, `${file}: only ${(100 * centre).toFixed(1)}% of the model region differs from the background`);
    check(corners < 0.05, `${file}: ${(100 * corners).toFixed(1)}% of the lower corners are not background`);
    console.log(`ok ${file}: ${state.points} points, ${state.bytes} bytes, decode ${state.decodeMs} ms in the worker, ` +
      `file to first frame ${state.firstFrameMs} ms; model region ${(100 * centre).toFixed(0)}% foreground, corners ${(100 * corners).toFixed(1)}%`);
  }
  check(page.workers().length >= 1, `no Web Worker was started (${page.workers().length})`);

  await checkTileset();

  const errors = [
    ['tiles/broken_tileset.json&sse=2000', 'tiles/missing.glb: HTTP 404'],
    ['future_tileset.json', 'tileset: unsupported asset.version 2.0'],
    ['garbage.drc', 'not a Draco file (it does not start with "DRACO")'],
    ['surface_hf_damaged.glb', nativeError(path.join(data, 'surface_hf_damaged.glb'))],
    ['missing.glb', 'HTTP 404 for /test-data/missing.glb'],
  ];
  for (const [file, message] of errors) {
    const state = await openInViewer(file);
    check(state.status === 'error', `${file}: status ${state.status}, expected error`);
    check(state.error === message, `${file}: error "${state.error}", expected "${message}"`);
    if (state.status === 'error') console.log(`ok ${file}: error "${state.error}"`);
  }
  // The viewer still works after errors.
  const state = await openInViewer('surface_hf.glb');
  check(state.status === 'ok', `viewer does not recover after errors: ${state.status}`);
} finally {
  await browser.close();
  server.close();
}

// The attributes three got from the plugin equal those hfdraco_decoder writes for the glb's
// stream (same point order): positions, normals and colours (COLOR_0 as normalized bytes).
async function checkAttributes(file) {
  const glb = fs.readFileSync(path.join(data, file));
  const json = glbJson(glb);
  const view = json.bufferViews[json.meshes[0].primitives[0].extensions.HFDRACO_point_cloud_compression.bufferView];
  const drc = path.join(data, file + '.stream.drc');
  fs.writeFileSync(drc, glbBin(glb).subarray(view.byteOffset || 0, (view.byteOffset || 0) + view.byteLength));
  run('hfdraco_decoder', '-i', drc, '-o', drc + '.ply');
  const ply = fs.readFileSync(drc + '.ply');
  const end = ply.indexOf('end_header\n') + 11;
  const header = ply.subarray(0, end).toString('latin1');
  const hasColour = header.includes('property uchar red');
  const stride = 24 + (hasColour ? 3 : 0);
  const got = await page.evaluate(() => {
    let points = null;
    window.hfdracoViewer.model.traverse((o) => { if (o.isPoints && !points) points = o; });
    const g = points.geometry;
    const pick = (name, n) => (g.attributes[name] ? Array.from(g.attributes[name].array.subarray(0, n)) : null);
    return { count: g.attributes.position.count, position: pick('position', 300), normal: pick('normal', 300),
             color: pick('color', 300), colorNormalized: g.attributes.color ? g.attributes.color.normalized : null };
  });
  let bad = 0;
  for (let i = 0; i < 100; ++i) {
    const o = end + i * stride;
    for (let c = 0; c < 3; ++c) {
      if (got.position[3 * i + c] !== ply.readFloatLE(o + 4 * c)) ++bad;
      if (got.normal[3 * i + c] !== ply.readFloatLE(o + 12 + 4 * c)) ++bad;
      if (hasColour && got.color[3 * i + c] !== ply[o + 24 + c]) ++bad;
    }
  }
  check(bad === 0, `${file}: ${bad} of the first 100 points' attribute values in three differ from hfdraco_decoder's`);
  if (hasColour) check(got.colorNormalized === true, `${file}: COLOR_0 should stay normalized bytes`);
}

// The tileset. With a screen-space error of 2000 pixels allowed, the viewer's first view needs
// the root alone: only it is loaded and shown. From inside the root's box the leaves there are
// loaded and replace it. At the default 16 pixels the picture is there from the first frame.
async function checkTileset() {
  const file = 'tiles/tileset.json';
  const json = JSON.parse(fs.readFileSync(path.join(data, file), 'utf8'));
  let tiles = 0, leaves = 0;
  const walk = (t) => { ++tiles; if (!t.children || !t.children.length) ++leaves; (t.children || []).forEach(walk); };
  walk(json.root);
  const rootPoints = positionCount(path.join(data, 'tiles', json.root.content.uri));
  const state = await openInViewer(file + '&sse=2000');
  if (!check(state.status === 'ok', `${file}: status ${state.status} (${state.error || ''})`)) return;
  check(Number(state.tiles) === tiles, `${file}: viewer has ${state.tiles} tiles, the tileset ${tiles}`);
  check(state.method === `3D Tiles (${tiles} tiles)`, `${file}: method ${state.method}`);
  check(state.tilesVisible === '1' && state.deepestVisible === '0' && state.tilesLoaded === '1',
    `${file}: from afar the root alone should be loaded and shown (${state.tilesVisible} shown, depth ${state.deepestVisible}, ${state.tilesLoaded} loaded)`);
  check(Number(state.points) === rootPoints, `${file}: from afar ${state.points} points shown, the root has ${rootPoints}`);
  const near = await page.evaluate(async () => {
    const v = window.hfdracoViewer;
    const box = v.tileset.worldBox();
    const centre = box.getCenter(box.min.clone());
    const size = box.getSize(box.min.clone());
    v.camera.position.set(centre.x, centre.y, centre.z + 0.45 * size.z);  // inside the root's box
    v.camera.near = size.length() / 1e4;
    v.camera.updateProjectionMatrix();
    await v.refresh();
    return { ...document.body.dataset };
  });
  check(Number(near.deepestVisible) >= 1 && Number(near.tilesLoaded) > 1 && Number(near.tilesLoaded) <= tiles,
    `${file}: close up, depth ${near.deepestVisible} with ${near.tilesLoaded} loaded`);
  check(!near.error, `${file}: close up, error ${near.error}`);
  const full = await openInViewer(file);
  check(full.status === 'ok' && Number(full.points) > 0, `${file} at 16 pixels: status ${full.status}, ${full.points} points`);
  const shot = decodePng(await page.screenshot({ path: path.join(tmp, 'tileset.png') }));
  const centre = foreground(shot, 0.4, 0.4, 0.6, 0.6);
  check(centre > 0.5, `${file}: only ${(100 * centre).toFixed(1)}% of the model region is drawn`);
  console.log(`ok ${file}: ${tiles} tiles (${leaves} leaves); at 2000 px the root alone (${state.points} points), ` +
    `close up ${near.tilesVisible} shown (depth ${near.deepestVisible}, ${near.points} points, ${near.tilesLoaded} loaded); ` +
    `at 16 px ${full.tilesVisible} shown (depth ${full.deepestVisible}), model region ${(100 * centre).toFixed(0)}% foreground`);
}

// The native decoder's message for the stream of a glb (its bufferView written as a .drc).
function nativeError(glbFile) {
  const glb = fs.readFileSync(glbFile);
  const json = glbJson(glb);
  const view = json.bufferViews[json.meshes[0].primitives[0].extensions.HFDRACO_point_cloud_compression.bufferView];
  const drc = glbFile + '.stream.drc';
  fs.writeFileSync(drc, glbBin(glb).subarray(view.byteOffset || 0, (view.byteOffset || 0) + view.byteLength));
  try {
    run('hfdraco_decoder', '-i', drc, '-o', drc + '.ply');
  } catch (e) {
    const line = e.stderr.toString().split('\n')[0];
    return line.slice(`hfdraco_decoder: error: ${drc}: `.length);
  }
  return '(the native decoder accepts it)';
}
// The point count hfdraco_decoder reports for a .drc.
function nativeCount(file) {
  const out = run('hfdraco_decoder', '-i', file, '-o', file + '.ply').toString();
  return Number(/Decoded (\d+) points/.exec(out)[1]);
}

if (failures) console.log('browser console:\n  ' + consoleLines.join('\n  '));
console.log(failures ? `${failures} failures` : 'all viewer checks passed');
process.exit(failures ? 1 : 0);

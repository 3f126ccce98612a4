// The hfdraco viewer (viewer.html): .glb/.gltf through GLTFLoader with GLTFHfdracoExtension (and
// three's DRACOLoader for KHR_draco_mesh_compression), .drc through the decoder pool directly,
// a 3D Tiles tileset.json (hfdraco_tiles) through TilesetView: tiles by screen-space error.
// Scripts drive it through document.body.dataset: status = "loading" | "ok" | "error",
// points, bytes, decodeMs, firstFrameMs, error; for a tileset also tiles, tilesLoaded,
// tilesVisible, deepestVisible (and window.hfdracoViewer.refresh() re-selects the tiles after
// the camera was moved by a script, resolving once their contents have loaded).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
import { DRACOLoader } from 'three/addons/loaders/DRACOLoader.js';
import { GLTFHfdracoExtension, HfdracoDecoderPool } from './GLTFHfdracoExtension.js';
import { TilesetView } from './tileset.js';

const BACKGROUND = 0x1d2126;
const container = document.getElementById('view');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
renderer.setSize(container.clientWidth, container.clientHeight);
renderer.setClearColor(BACKGROUND);
container.appendChild(renderer.domElement);

const scene = new THREE.Scene();
const camera = new THREE.PerspectiveCamera(40, container.clientWidth / container.clientHeight, 0.001, 1000);
camera.position.set(0, 0, 3);
const controls = new OrbitControls(camera, renderer.domElement);
controls.addEventListener('change', render);
let model = null;
let tileset = null;
let tilesetBytes = 0;  // of tileset.json

function render() {
  if (tileset) {
    camera.updateMatrixWorld();
    const stats = tileset.update(camera, renderer.domElement.clientHeight || container.clientHeight);
    showTilesetStats(stats);
  }
  renderer.render(scene, camera);
}
window.addEventListener('resize', () => {
  camera.aspect = container.clientWidth / container.clientHeight;
  camera.updateProjectionMatrix();
  renderer.setSize(container.clientWidth, container.clientHeight);
  render();
});

const pool = new HfdracoDecoderPool().preload(1);
// For scripts and tests: the scene, the camera and the loaded model.
window.hfdracoViewer = { scene, camera, model: null, pool, tileset: null };
// After a script moved the camera: select the tiles again and wait for their contents.
window.hfdracoViewer.refresh = async () => {
  controls.update();
  if (tileset) return settleTileset();
  render();
  return null;
};
const dracoLoader = new DRACOLoader().setDecoderPath('./node_modules/three/examples/jsm/libs/draco/');

const $ = (id) => document.getElementById(id);
function setStatus(status, fields = {}) {
  const data = document.body.dataset;
  data.status = status;
  for (const [key, value] of Object.entries(fields)) data[key] = String(value);
}

// Colour by the colour attribute, else by the normal, else by height; points about as large as
// their spacing on a surface of the model's size.
// heightRange: [low, high] y for the height colouring (a tileset's, so that tiles agree),
// else the geometry's own.
function pointMaterial(geometry, radius, heightRange = null) {
  const count = geometry.getAttribute('position').count;
  const spacing = radius * Math.sqrt((4 * Math.PI) / Math.max(1, count));
  const material = new THREE.PointsMaterial({ size: 1.2 * spacing, sizeAttenuation: true });
  material.vertexColors = true;
  if (geometry.getAttribute('color')) return [material, 'COLOR_0'];
  const normal = geometry.getAttribute('normal');
  const colours = new Float32Array(count * 3);
  if (normal) {
    for (let i = 0; i < count; ++i) {
      colours[3 * i] = 0.5 + 0.5 * normal.getX(i);
      colours[3 * i + 1] = 0.5 + 0.5 * normal.getY(i);
      colours[3 * i + 2] = 0.5 + 0.5 * normal.getZ(i);
    }
  } else {
    geometry.computeBoundingBox();
    const [minY, maxY] = heightRange || [geometry.boundingBox.min.y, geometry.boundingBox.max.y];
    const position = geometry.getAttribute('position');
    const low = new THREE.Color(0x3b6ea8), high = new THREE.Color(0xf2d49b), c = new THREE.Color();
    for (let i = 0; i < count; ++i) {
      c.lerpColors(low, high, Math.min(1, Math.max(0, (position.getY(i) - minY) / Math.max(1e-30, maxY - minY))));
      colours.set([c.r, c.g, c.b], 3 * i);
    }
  }
  geometry.setAttribute('color', new THREE.BufferAttribute(colours, 3));
  return [material, normal ? 'NORMAL' : 'height (no colour or normal attribute)'];
}

function geometryFromDecoded(decoded) {
  const geometry = new THREE.BufferGeometry();
  geometry.setAttribute('position', new THREE.BufferAttribute(decoded.positions, 3));
  const normal = decoded.attributes.NORMAL;
  if (normal && normal.length === 3 * decoded.pointCount) geometry.setAttribute('normal', new THREE.BufferAttribute(normal, 3));
  const colour = decoded.attributeList.find((a) => a.name === 'COLOR_0');
  if (colour && (colour.itemSize === 3 || colour.itemSize === 4)) {
    const normalized = !(colour.array instanceof Float32Array);
    geometry.setAttribute('color', new THREE.BufferAttribute(colour.array, colour.itemSize, normalized));
  }
  if (decoded.indices) geometry.setIndex(new THREE.BufferAttribute(decoded.indices, 1));
  return geometry;
}

async function loadBytes(name, buffer, resourcePath) {
  const lower = name.toLowerCase().replace(/[?#].*$/, '');
  const bytes = new Uint8Array(buffer);
  const isDraco = lower.endsWith('.drc') || (bytes.length >= 5 && String.fromCharCode(...bytes.subarray(0, 5)) === 'DRACO');
  if (isDraco) {
    const decoded = await pool.decode(bytes);
    const group = new THREE.Group();
    const geometry = geometryFromDecoded(decoded);
    group.add(decoded.indices ? new THREE.Mesh(geometry, new THREE.MeshNormalMaterial()) : new THREE.Points(geometry));
    return { object: group, method: decoded.method, decodeMs: decoded.decodeMs };
  }
  const loader = new GLTFLoader().setDRACOLoader(dracoLoader);
  let plugin = null;
  loader.register((parser) => (plugin = new GLTFHfdracoExtension(parser, pool)));
  const gltf = await loader.parseAsync(buffer, resourcePath);
  const used = gltf.parser.json.extensionsUsed || [];
  const method = used.includes('HFDRACO_point_cloud_compression') ? 'HFDRACO_point_cloud_compression'
    : used.includes('KHR_draco_mesh_compression') ? 'KHR_draco_mesh_compression' : 'glTF';
  // KHR_draco streams are decoded by three's DRACOLoader, which reports no time.
  return { object: gltf.scene, method, decodeMs: plugin && plugin.stats.streams ? plugin.stats.decodeMs : null };
}

// A tileset.json, not a glTF JSON (which has no "root") nor a glb.
function isTileset(name, buffer) {
  const bytes = new Uint8Array(buffer, 0, Math.min(64, buffer.byteLength));
  let i = 0;
  while (i < bytes.length && bytes[i] <= 0x20) ++i;
  if (bytes[i] !== 0x7b) return false;  // '{'
  try {
    const json = JSON.parse(new TextDecoder().decode(buffer));
    return !!(json && json.asset && json.root && !json.scenes && !json.meshes);
  } catch (e) {
    return /\.json$/i.test(name.replace(/[?#].*$/, ''));  // then the tileset parser says why
  }
}

// Selects, loads and renders until the tiles the view wants have all loaded (a REPLACE
// parent's children are chosen only once they are there, so deeper levels come in rounds).
async function settleTileset() {
  for (let round = 0; round < 32; ++round) {
    render();
    if (!tileset.stats.pending) break;
    await tileset.settled();
  }
  return tileset.stats;
}

function showTilesetStats(stats) {
  $('s-tiles').textContent = `${stats.tilesVisible} shown, ${stats.tilesLoaded} of ${stats.tiles} loaded (depth ${stats.deepestVisible})`;
  $('s-points').textContent = stats.points.toLocaleString('en');
  let tileBytes = 0;
  for (const t of tileset.tiles) if (t.object) t.object.traverse((o) => { tileBytes += o.userData.bytes || 0; });
  $('s-bytes').textContent = `${tilesetBytes.toLocaleString('en')} + ${tileBytes.toLocaleString('en')} (tileset.json + tiles loaded)`;
  $('s-bpp').textContent = '-';
  const data = document.body.dataset;
  for (const key of ['tiles', 'tilesLoaded', 'tilesVisible', 'deepestVisible', 'points']) data[key] = String(stats[key]);
  if (tileset.errors.length) $('error').textContent = tileset.errors.join('\n');
}

// A tileset's contents: each .glb through loadBytes, coloured as a single file would be.
async function loadTile(uri, url, view) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`HTTP ${response.status}`);
  const buffer = await response.arrayBuffer();
  const { object } = await loadBytes(uri, buffer, new URL('.', url).href);
  const box = new THREE.Box3().setFromObject(object);
  const radius = box.isEmpty() ? 1 : box.getBoundingSphere(new THREE.Sphere()).radius;
  const all = view.worldBox();
  object.traverse((o) => {
    if (o.isPoints) o.material = pointMaterial(o.geometry, radius, [all.min.y, all.max.y])[0];
    else if (o.isMesh) o.material = new THREE.MeshNormalMaterial();
  });
  object.userData.bytes = buffer.byteLength;
  return object;
}

async function open(name, getBuffer, resourcePath = '') {
  const start = performance.now();
  setStatus('loading');
  $('error').textContent = '';
  try {
    const buffer = await getBuffer();
    let object, method, decodeMs = null, view = null;
    if (isTileset(name, buffer)) {
      const base = new URL(name, resourcePath || location.href).href;
      // ?sse=N: the largest screen-space error (pixels) a tile may show, default 16.
      const sse = Number(new URLSearchParams(location.search).get('sse')) || 16;
      view = new TilesetView(base, loadTile, { maximumScreenSpaceError: sse }).parse(new TextDecoder().decode(buffer));
      view.onChange = () => requestAnimationFrame(render);
      object = view.group;
      tilesetBytes = buffer.byteLength;
      method = '3D Tiles (' + view.tiles.length + ' tiles)';
    } else {
      ({ object, method, decodeMs } = await loadBytes(name, buffer, resourcePath));
    }
    if (model) {
      scene.remove(model);
      model.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
    }
    model = object;
    tileset = view;
    scene.add(model);
    window.hfdracoViewer.model = model;
    window.hfdracoViewer.tileset = tileset;
    $('s-tiles-row').hidden = !tileset;

    const box = tileset ? tileset.worldBox() : new THREE.Box3().setFromObject(model);
    if (box.isEmpty()) throw new Error('the file holds no geometry');
    const sphere = box.getBoundingSphere(new THREE.Sphere());
    let points = 0;
    const colourings = new Set();
    if (!tileset) model.traverse((o) => {
      if (o.isPoints) {
        const [material, colouring] = pointMaterial(o.geometry, sphere.radius);
        o.material = material;
        colourings.add(colouring);
        points += o.geometry.getAttribute('position').count;
      } else if (o.isMesh) {
        points += o.geometry.getAttribute('position').count;
        if (!o.material || !o.material.isMeshNormalMaterial) o.material = new THREE.MeshNormalMaterial();
        colourings.add('mesh normals');
      }
    });
    controls.target.copy(sphere.center);
    camera.near = sphere.radius / 100;
    camera.far = sphere.radius * 100;
    const size = box.getSize(new THREE.Vector3());
    const halfFov = THREE.MathUtils.degToRad(camera.fov / 2);
    const distance = 1.1 * Math.max(size.y, size.x / camera.aspect) / 2 / Math.tan(halfFov) + size.z / 2;
    camera.position.copy(sphere.center).add(new THREE.Vector3(0, 0, distance));
    camera.updateProjectionMatrix();
    controls.update();
    render();
    if (tileset) {
      // The first selection's contents (the root at this distance), then the frame with them.
      await settleTileset();
      if (tileset.errors.length && !tileset.stats.tilesVisible) throw new Error(tileset.errors[0]);
    }
    // The frame is on screen once the browser has run the next animation frame.
    await new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
    const firstFrameMs = performance.now() - start;

    const bytes = buffer.byteLength;
    $('stats').hidden = false;
    $('s-name').textContent = name;
    $('s-method').textContent = method;
    if (tileset) {
      points = tileset.stats.points;
      colourings.add('per tile: colour, else normal, else height');
    }
    $('s-points').textContent = points.toLocaleString('en');
    $('s-bytes').textContent = bytes.toLocaleString('en');
    $('s-bpp').textContent = points ? (8 * bytes / points).toFixed(3) : '-';
    $('s-decode').textContent = decodeMs === null ? '- (not by hfdraco)' : decodeMs.toFixed(1) + ' ms (in a worker)';
    $('s-frame').textContent = firstFrameMs.toFixed(0) + ' ms';
    $('s-colour').textContent = [...colourings].join(', ') || '-';
    setStatus('ok', { points, bytes, method, colours: [...colourings].join(','), decodeMs: decodeMs === null ? '' : decodeMs.toFixed(2), firstFrameMs: firstFrameMs.toFixed(1) });
    if (tileset) showTilesetStats(tileset.stats);
    delete document.body.dataset.error;
  } catch (e) {
    const message = e && e.message ? e.message : String(e);
    $('error').textContent = `${name}: ${message}`;
    setStatus('error', { error: message });
  }
}

$('file').addEventListener('change', (event) => {
  const file = event.target.files[0];
  if (file) open(file.name, () => file.arrayBuffer());
});
window.addEventListener('dragover', (event) => {
  event.preventDefault();
  document.body.classList.add('dragging');
});
window.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
window.addEventListener('drop', (event) => {
  event.preventDefault();
  document.body.classList.remove('dragging');
  const file = event.dataTransfer.files[0];
  if (file) open(file.name, () => file.arrayBuffer());
});

const url = new URLSearchParams(location.search).get('url');
if (url) {
  open(url.split('/').pop(), async () => {
    const response = await fetch(url);
    if (!response.ok) throw new Error(`HTTP ${response.status} for ${url}`);
    return response.arrayBuffer();
  }, new URL('.', new URL(url, location.href)).href);
}
render();

// A 3D Tiles 1.1 tileset in the viewer (the output of hfdraco_tiles, docs/tiles.md): the tile
// tree of tileset.json, and each frame the tiles whose screen-space error is small enough,
// their contents (.glb) loaded on demand by the caller's loader. What this supports is what
// hfdraco_tiles writes and a little more: box bounding volumes (sphere and region are read as
// no culling), refine REPLACE and ADD, tile transforms, content.uri (or the 1.0 content.url).
// External tilesets, implicit tiling and metadata are refused with a message.
//
// Frames: 3D Tiles is z-up, glTF (and three) y-up. Tile contents are glTF, turned z-up by the
// spec's +90 degrees about x; the tileset group turns the whole back by -90 degrees, so a
// content shows as its glb holds it. The root transform's translation (hfdraco_tiles puts the
// LAS origin there, ~1e6 m) is left out: float32 would lose the points' precision there.
import * as THREE from 'three';

const Z_UP_TO_Y_UP = new THREE.Matrix4().makeRotationX(-Math.PI / 2);
const Y_UP_TO_Z_UP = new THREE.Matrix4().makeRotationX(Math.PI / 2);

function fail(message) {
  throw new Error(`tileset: ${message}`);
}

// The axis-aligned box (in the tile's frame) around a 3D Tiles box: centre and three half-axes.
function boxOf(volume) {
  if (!volume || !Array.isArray(volume.box)) return null;
  const b = volume.box;
  if (b.length !== 12 || !b.every(Number.isFinite)) fail('a boundingVolume.box needs 12 numbers');
  const centre = new THREE.Vector3(b[0], b[1], b[2]);
  const half = new THREE.Vector3(
    Math.abs(b[3]) + Math.abs(b[6]) + Math.abs(b[9]),
    Math.abs(b[4]) + Math.abs(b[7]) + Math.abs(b[10]),
    Math.abs(b[5]) + Math.abs(b[8]) + Math.abs(b[11]));
  return new THREE.Box3(centre.clone().sub(half), centre.clone().add(half));
}

class Tile {
  constructor(json, parent, parentMatrix, isRoot) {
    if (!json || typeof json !== 'object') fail('a tile must be an object');
    if (json.implicitTiling) fail('implicit tiling is not supported');
    this.parent = parent;
    this.geometricError = Number(json.geometricError);
    if (!(this.geometricError >= 0)) fail('every tile needs a geometricError >= 0');
    this.refine = (json.refine || (parent ? parent.refine : 'REPLACE')).toUpperCase();
    if (this.refine !== 'REPLACE' && this.refine !== 'ADD') fail(`unknown refine ${json.refine}`);
    // Tile frame -> tileset frame (z-up), the root's translation left out.
    const local = new THREE.Matrix4();
    if (json.transform) {
      if (!Array.isArray(json.transform) || json.transform.length !== 16) fail('a transform needs 16 numbers');
      local.fromArray(json.transform);  // column-major, as three's fromArray
      if (isRoot) local.setPosition(0, 0, 0);
    }
    this.matrix = parentMatrix.clone().multiply(local);
    const box = boxOf(json.boundingVolume);
    this.box = box ? box.applyMatrix4(this.matrix) : null;
    const content = json.content || null;
    if (json.contents) fail('multiple contents are not supported');
    this.uri = content ? content.uri || content.url || null : null;
    if (this.uri && /\.json($|[?#])/i.test(this.uri)) fail('external tilesets are not supported');
    this.object = null;   // the loaded content, placed in the tileset frame
    this.loading = null;  // its promise while loading
    this.failed = null;   // the error message of a failed load
    this.children = (json.children || []).map((c) => new Tile(c, this, this.matrix, false));
  }
  get ready() {
    return this.uri === null || this.object !== null || this.failed !== null;
  }
}

export class TilesetView {
  // url: of tileset.json (contents resolve against it); loadContent(uri, url, view) -> Promise
  // of an Object3D (the glb's scene); options.maximumScreenSpaceError in pixels (default 16).
  constructor(url, loadContent, options = {}) {
    this.url = url;
    this.loadContent = loadContent;
    this.maximumScreenSpaceError = options.maximumScreenSpaceError || 16;
    this.maxConcurrentLoads = options.maxConcurrentLoads || 2;
    this.group = new THREE.Group();
    this.group.matrixAutoUpdate = false;
    this.group.matrix.copy(Z_UP_TO_Y_UP);
    this.group.matrixWorldNeedsUpdate = true;
    this.onChange = null;  // called when a content has loaded (the view should update again)
    this.active = 0;
    this.queue = [];
    this.errors = [];
  }

  // Parses tileset.json (text or object).
  parse(json) {
    const tileset = typeof json === 'string' ? JSON.parse(json) : json;
    if (!tileset || !tileset.asset || !tileset.root) fail('not a 3D Tiles tileset (asset and root needed)');
    const version = String(tileset.asset.version || '');
    if (version !== '1.0' && version !== '1.1') fail(`unsupported asset.version ${version}`);
    this.root = new Tile(tileset.root, null, new THREE.Matrix4(), true);
    this.tiles = [];
    const walk = (t) => {
      this.tiles.push(t);
      t.children.forEach(walk);
    };
    walk(this.root);
    if (!this.root.box) fail('the root needs a box bounding volume');
    return this;
  }

  // The root's box in three's (y-up) world.
  worldBox() {
    return this.root.box.clone().applyMatrix4(this.group.matrix);
  }

  request(tile) {
    if (tile.ready || tile.loading) return;
    tile.loading = new Promise((resolve) => this.queue.push({ tile, resolve }));
    this.pump();
  }

  pump() {
    while (this.active < this.maxConcurrentLoads && this.queue.length) {
      const { tile, resolve } = this.queue.shift();
      ++this.active;
      const url = new URL(tile.uri, this.url).href;
      this.loadContent(tile.uri, url, this).then((object) => {
        const holder = new THREE.Group();
        holder.matrixAutoUpdate = false;
        holder.matrix.copy(tile.matrix).multiply(Y_UP_TO_Z_UP);
        holder.matrixWorldNeedsUpdate = true;
        holder.add(object);
        holder.visible = false;
        this.group.add(holder);
        tile.object = holder;
      }, (e) => {
        tile.failed = e && e.message ? e.message : String(e);
        this.errors.push(`${tile.uri}: ${tile.failed}`);
      }).finally(() => {
        --this.active;
        tile.loading = null;
        resolve();
        this.pump();
        if (this.onChange) this.onChange();
      });
    }
  }

  // Chooses the tiles to show for `camera` on a viewport `height` pixels high, requests the
  // contents they need, shows what is loaded. A REPLACE tile stays on screen until every child
  // that should replace it has loaded.
  update(camera, height) {
    const frustum = new THREE.Frustum().setFromProjectionMatrix(
      new THREE.Matrix4().multiplyMatrices(camera.projectionMatrix, camera.matrixWorldInverse));
    const toWorld = this.group.matrix;
    const eye = camera.position;
    const sseFactor = height / (2 * Math.tan(THREE.MathUtils.degToRad(camera.fov) / 2));
    const shown = new Set();
    // Each visited tile's box in world space, made once per update for both tests below.
    const worldBoxes = new Map();
    const worldBox = (tile) => {
      let box = worldBoxes.get(tile);
      if (!box) worldBoxes.set(tile, box = tile.box.clone().applyMatrix4(toWorld));
      return box;
    };
    const inView = (tile) => !tile.box || frustum.intersectsBox(worldBox(tile));
    const screenError = (tile) => {
      if (!tile.box) return Infinity;
      const distance = worldBox(tile).distanceToPoint(eye);
      return distance > 0 ? tile.geometricError * sseFactor / distance : Infinity;
    };
    const select = (tile) => {
      if (!inView(tile)) return;
      const refine = tile.children.length > 0 && screenError(tile) > this.maximumScreenSpaceError;
      if (!refine) {
        this.request(tile);
        if (tile.object) shown.add(tile);
        return;
      }
      if (tile.refine === 'ADD') {
        this.request(tile);
        if (tile.object) shown.add(tile);
        tile.children.forEach(select);
        return;
      }
      const wanted = tile.children.filter(inView);
      wanted.forEach((c) => this.request(c));
      if (wanted.every((c) => c.ready)) {
        wanted.forEach(select);
      } else {
        this.request(tile);
        if (tile.object) shown.add(tile);
      }
    };
    select(this.root);
    let points = 0;
    for (const tile of this.tiles) {
      if (!tile.object) continue;
      tile.object.visible = shown.has(tile);
      if (tile.object.visible) {
        tile.object.traverse((o) => {
          if (o.isPoints || o.isMesh) points += o.geometry.getAttribute('position').count;
        });
      }
    }
    this.stats = {
      tiles: this.tiles.length,
      tilesLoaded: this.tiles.filter((t) => t.object).length,
      tilesVisible: shown.size,
      deepestVisible: Math.max(0, ...[...shown].map((t) => { let d = 0; for (let p = t.parent; p; p = p.parent) ++d; return d; })),
      points,
      pending: this.active + this.queue.length,
    };
    return this.stats;
  }

  // Resolves when no content is loading or queued.
  async settled() {
    while (this.active + this.queue.length > 0) {
      await Promise.all(this.tiles.filter((t) => t.loading).map((t) => t.loading));
    }
  }

  dispose() {
    this.group.traverse((o) => { if (o.geometry) o.geometry.dispose(); });
  }
}

// three.js GLTFLoader plugin for HFDRACO_point_cloud_compression (docs/gltf_extension.md), and the
// worker pool that decodes its streams with the WebAssembly decoder (hfdraco_decoder.mjs):
//
//   import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';
//   import { GLTFHfdracoExtension } from './GLTFHfdracoExtension.js';
//   const loader = new GLTFLoader().register((parser) => new GLTFHfdracoExtension(parser));
//   const gltf = await loader.loadAsync('scan.glb');   // POINTS primitives -> THREE.Points
//
// KHR_draco_mesh_compression stays with three's own DRACOLoader (loader.setDRACOLoader).
// The plugin decodes every compressed primitive before the scene is built (beforeRoot) and
// hands the decoded arrays to GLTFLoader as the primitive's accessors, so materials, vertex
// colours, bounds and everything else follow GLTFLoader's usual path.
import { BufferAttribute } from 'three';

export const EXTENSION_NAME = 'HFDRACO_point_cloud_compression';

const COMPONENT_TYPES = {
  5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array, 5125: Uint32Array, 5126: Float32Array,
};
const TYPE_SIZES = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4, MAT2: 4, MAT3: 9, MAT4: 16 };

// Decodes Draco containers (height-field or stock Draco) in Web Workers, as DRACOLoader does:
// up to `workerLimit` module workers, each with its own WebAssembly instance; a task goes to the
// worker with the fewest pending tasks. decode(bytes) resolves to the object of
// hfdraco_decoder.mjs' decode() plus `decodeMs` (time inside the worker), or rejects with
// the decoder's error message.
export class HfdracoDecoderPool {
  constructor(options = {}) {
    this.workerUrl = options.workerUrl || new URL('./hfdraco_worker.js', import.meta.url);
    const cores = (typeof navigator !== 'undefined' && navigator.hardwareConcurrency) || 2;
    this.workerLimit = options.workerLimit || Math.max(1, Math.min(4, cores - 1));
    this.workers = [];
    this.nextTask = 1;
  }

  setWorkerLimit(limit) {
    this.workerLimit = Math.max(1, limit);
    return this;
  }

  // Starts `count` workers now, so that the decoder module is fetched and compiled before the
  // first file arrives.
  preload(count = 1) {
    while (this.workers.length < Math.min(count, this.workerLimit)) this._spawn();
    return this;
  }

  _worker() {
    // A new worker while every worker is busy and the limit allows; else the least loaded.
    const idle = this.workers.find((entry) => entry.pending.size === 0);
    if (idle) return idle;
    if (this.workers.length < this.workerLimit) return this._spawn();
    return this.workers.reduce((a, b) => (b.pending.size < a.pending.size ? b : a));
  }

  _spawn() {
    const worker = new Worker(this.workerUrl, { type: 'module' });
    const entry = { worker, pending: new Map() };
    worker.onmessage = (event) => {
      const { id, error, result } = event.data;
      const task = entry.pending.get(id);
      if (!task) return;
      entry.pending.delete(id);
      if (error !== undefined) task.reject(new Error(error));
      else task.resolve(result);
    };
    worker.onerror = (event) => {
      // The worker script itself failed (e.g. the decoder module did not load).
      event.preventDefault();
      const message = 'hfdraco decoder worker failed: ' + (event.message || 'could not start the worker');
      for (const task of entry.pending.values()) task.reject(new Error(message));
      entry.pending.clear();
      this.workers.splice(this.workers.indexOf(entry), 1);
      worker.terminate();
    };
    this.workers.push(entry);
    return entry;
  }

  // `bytes`: Uint8Array or ArrayBuffer. The bytes are copied; the caller keeps its buffer.
  decode(bytes) {
    const view = bytes instanceof ArrayBuffer ? new Uint8Array(bytes) : new Uint8Array(bytes.buffer, bytes.byteOffset, bytes.byteLength);
    const copy = view.slice();
    const entry = this._worker();
    const id = this.nextTask++;
    return new Promise((resolve, reject) => {
      entry.pending.set(id, { resolve, reject });
      entry.worker.postMessage({ id, bytes: copy }, [copy.buffer]);
    });
  }

  dispose() {
    for (const entry of this.workers) {
      entry.worker.terminate();
      for (const task of entry.pending.values()) task.reject(new Error('hfdraco decoder pool disposed'));
    }
    this.workers = [];
  }
}

let defaultPool = null;
// The pool plugins share when none is given.
export function getDefaultDecoderPool() {
  if (!defaultPool) defaultPool = new HfdracoDecoderPool();
  return defaultPool;
}

export class GLTFHfdracoExtension {
  constructor(parser, pool) {
    this.name = EXTENSION_NAME;
    this.parser = parser;
    this.pool = pool || getDefaultDecoderPool();
    // Statistics of the last load, for viewers: bytes of compressed streams, decoded points,
    // summed decode time in the workers.
    this.stats = { streams: 0, streamBytes: 0, points: 0, decodeMs: 0 };
  }

  beforeRoot() {
    const parser = this.parser;
    const json = parser.json;
    if (!(json.extensionsUsed || []).includes(EXTENSION_NAME)) return null;
    const pending = [];
    for (const mesh of json.meshes || []) {
      for (const primitive of mesh.primitives || []) {
        const ext = primitive.extensions && primitive.extensions[EXTENSION_NAME];
        if (ext) pending.push(this._decodePrimitive(primitive, ext));
      }
    }
    return Promise.all(pending);
  }

  async _decodePrimitive(primitive, ext) {
    const parser = this.parser;
    const json = parser.json;
    if (primitive.mode !== undefined && primitive.mode !== 0) {
      throw new Error(`${EXTENSION_NAME}: primitive mode ${primitive.mode}, only POINTS (0) is allowed`);
    }
    if (ext.bufferView === undefined || !ext.attributes || ext.attributes.POSITION === undefined) {
      throw new Error(`${EXTENSION_NAME}: the extension needs a bufferView and attributes.POSITION`);
    }
    const buffer = await parser.getDependency('bufferView', ext.bufferView);
    const decoded = await this.pool.decode(buffer);
    this.stats.streams += 1;
    this.stats.streamBytes += buffer.byteLength;
    this.stats.points += decoded.pointCount;
    this.stats.decodeMs += decoded.decodeMs || 0;

    const byId = new Map(decoded.attributeList.map((a) => [a.uniqueId, a]));
    for (const [semantic, uniqueId] of Object.entries(ext.attributes)) {
      const accessorIndex = primitive.attributes[semantic];
      if (accessorIndex === undefined) {
        throw new Error(`${EXTENSION_NAME}: attribute ${semantic} is not an attribute of the primitive`);
      }
      const source = byId.get(uniqueId);
      if (!source) throw new Error(`${EXTENSION_NAME}: the stream has no attribute with unique id ${uniqueId} (${semantic})`);
      const accessor = json.accessors[accessorIndex];
      const itemSize = TYPE_SIZES[accessor.type];
      const ArrayType = COMPONENT_TYPES[accessor.componentType];
      if (!itemSize || !ArrayType) throw new Error(`${EXTENSION_NAME}: accessor ${accessorIndex} has an unsupported type`);
      if (source.itemSize !== itemSize || decoded.pointCount !== accessor.count) {
        throw new Error(`${EXTENSION_NAME}: ${semantic}: the stream decodes ${decoded.pointCount} x ${source.itemSize} ` +
          `values, accessor ${accessorIndex} declares ${accessor.count} x ${itemSize}`);
      }
      const array = source.array instanceof ArrayType ? source.array : ArrayType.from(source.array);
      const attribute = new BufferAttribute(array, itemSize, accessor.normalized === true);
      // GLTFLoader looks accessors up in its dependency cache first: the decoded data stands in
      // for the accessor, which by the extension's definition has no bufferView of its own.
      parser.cache.add('accessor:' + accessorIndex, Promise.resolve(attribute));
    }
  }
}

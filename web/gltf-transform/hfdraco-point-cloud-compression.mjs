// glTF-Transform extension for HFDRACO_point_cloud_compression (docs/gltf_extension.md).
//
// Reading decodes every compressed POINTS primitive into plain accessors (the hfdraco WebAssembly
// decoder, dependency 'hfdraco.decoder'). Writing compresses every POINTS primitive with the
// options set by setEncoderOptions (the WebAssembly encoder, dependency 'hfdraco.encoder', plus
// the decoder: the accessors describe the decoded points, as hfdraco_gltf writes them). The JSON
// is that of `hfdraco_gltf compress -method heightfield`: {bufferView, attributes: semantic ->
// unique id}, the accessors without data, POSITION min/max of the decoded positions, the
// extension in extensionsUsed and (if required, as hfdraco() sets it) extensionsRequired.
//
//   import { NodeIO } from '@gltf-transform/core';
//   import { HfdracoPointCloudCompression, hfdraco, hfdracoDependencies } from './index.mjs';
//   const io = new NodeIO().registerExtensions([HfdracoPointCloudCompression])
//       .registerDependencies(await hfdracoDependencies());
//   const document = await io.read('scan.glb');
//   await document.transform(hfdraco({ bitsPerPoint: 2 }));
//   await io.write('scan_hf.glb', document);
import { BufferUtils, Extension, GLB_BUFFER, Primitive, PropertyType } from '@gltf-transform/core';

export const HFDRACO_POINT_CLOUD_COMPRESSION = 'HFDRACO_point_cloud_compression';
const NAME = HFDRACO_POINT_CLOUD_COMPRESSION;

// glTF componentType -> typed array.
const COMPONENT_ARRAYS = {
  5120: Int8Array, 5121: Uint8Array, 5122: Int16Array, 5123: Uint16Array,
  5125: Uint32Array, 5126: Float32Array,
};
const TYPE_SIZES = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };

function isIndex(value) {
  return Number.isInteger(value) && value >= 0;
}

// Reads `bufferView` of the JSON document as bytes.
function readBufferView(jsonDoc, index, where) {
  const views = jsonDoc.json.bufferViews || [];
  const view = views[index];
  if (!view) throw new Error(`[${NAME}] ${where}/bufferView: ${index} is not a bufferView of the asset`);
  const bufferDef = (jsonDoc.json.buffers || [])[view.buffer];
  if (!bufferDef) throw new Error(`[${NAME}] ${where}: bufferView ${index} has no buffer`);
  const resource = bufferDef.uri ? jsonDoc.resources[bufferDef.uri] : jsonDoc.resources[GLB_BUFFER];
  const byteOffset = view.byteOffset || 0;
  if (!resource || byteOffset + view.byteLength > resource.byteLength) {
    throw new Error(`[${NAME}] ${where}: bufferView ${index} lies outside its buffer`);
  }
  return BufferUtils.toView(resource, byteOffset, view.byteLength);
}

// Converts `array` to the typed array of `componentType` (values kept, no normalization).
function asComponentType(array, componentType) {
  const Type = COMPONENT_ARRAYS[componentType];
  if (!Type) throw new Error(`unsupported componentType ${componentType}`);
  return array instanceof Type ? array : Type.from(array);
}

// The options of HfdracoPointCloudCompression.setEncoderOptions are those of the WebAssembly
// encoder's encode() (web/wasm/encoder_api.js), checked by it at write time and by the CLI
// before reading its input.
export class HfdracoPointCloudCompression extends Extension {
  static EXTENSION_NAME = NAME;
  extensionName = NAME;
  prereadTypes = [PropertyType.PRIMITIVE];
  prewriteTypes = [PropertyType.ACCESSOR];
  readDependencies = ['hfdraco.decoder'];
  writeDependencies = ['hfdraco.encoder', 'hfdraco.decoder'];

  _decoder = null;
  _encoder = null;
  _encoderOptions = {};
  /** After a write: one entry per compressed primitive ({mesh, primitive, inputPoints, outputPoints, bytes, report}). */
  lastReport = [];

  install(key, dependency) {
    if (key === 'hfdraco.decoder' && dependency) this._decoder = dependency;
    if (key === 'hfdraco.encoder' && dependency) this._encoder = dependency;
    return this;
  }

  setEncoderOptions(options = {}) {
    if (options === null || typeof options !== 'object' || Array.isArray(options)) {
      throw new TypeError(`[${NAME}] encoder options must be an object`);
    }
    this._encoderOptions = { ...options };
    return this;
  }

  getEncoderOptions() {
    return { ...this._encoderOptions };
  }

  preread(context) {
    if (!this._decoder) {
      throw new Error(`[${NAME}] Please install extension dependency, "hfdraco.decoder".`);
    }
    const json = context.jsonDoc.json;
    const decoded = new Map(); // bufferView -> decode() result
    (json.meshes || []).forEach((meshDef, m) => {
      (meshDef.primitives || []).forEach((primDef, p) => {
        const ext = primDef.extensions && primDef.extensions[NAME];
        if (ext === undefined) return;
        const where = `/meshes/${m}/primitives/${p}/extensions/${NAME}`;
        if (ext === null || typeof ext !== 'object' || Array.isArray(ext)) {
          throw new Error(`[${NAME}] ${where}: must be an object`);
        }
        if ((primDef.mode === undefined ? 4 : primDef.mode) !== Primitive.Mode.POINTS) {
          throw new Error(`[${NAME}] ${where}: the primitive's mode must be 0 (POINTS)`);
        }
        if (primDef.indices !== undefined) {
          throw new Error(`[${NAME}] ${where}: a compressed primitive has no indices`);
        }
        if (!isIndex(ext.bufferView)) {
          throw new Error(`[${NAME}] ${where}/bufferView: must be a bufferView index, got ${JSON.stringify(ext.bufferView)}`);
        }
        const ids = ext.attributes;
        if (ids === null || typeof ids !== 'object' || Array.isArray(ids)) {
          throw new Error(`[${NAME}] ${where}/attributes: must be an object (semantic -> unique id)`);
        }
        if (!('POSITION' in ids)) throw new Error(`[${NAME}] ${where}/attributes: POSITION is required`);
        for (const semantic of Object.keys(ids)) {
          if (!isIndex(ids[semantic])) {
            throw new Error(`[${NAME}] ${where}/attributes/${semantic}: must be a unique id (an integer >= 0), got ${JSON.stringify(ids[semantic])}`);
          }
          if (!primDef.attributes || primDef.attributes[semantic] === undefined) {
            throw new Error(`[${NAME}] ${where}/attributes/${semantic}: not an attribute of the primitive`);
          }
        }
        let result = decoded.get(ext.bufferView);
        if (!result) {
          const bytes = readBufferView(context.jsonDoc, ext.bufferView, where);
          try {
            result = this._decoder.decode(bytes);
          } catch (error) {
            throw new Error(`[${NAME}] ${where}: cannot decode bufferView ${ext.bufferView}: ${error.message}`);
          }
          decoded.set(ext.bufferView, result);
        }
        for (const semantic of Object.keys(ids)) {
          const accessorIndex = primDef.attributes[semantic];
          const accessorDef = (json.accessors || [])[accessorIndex];
          if (!accessorDef) throw new Error(`[${NAME}] ${where}/attributes/${semantic}: accessor ${accessorIndex} does not exist`);
          const attribute = result.attributeList.find((a) => a.uniqueId === ids[semantic]);
          if (!attribute) {
            throw new Error(`[${NAME}] ${where}/attributes/${semantic}: the stream has no attribute of unique id ${ids[semantic]}`);
          }
          if (accessorDef.count !== result.pointCount) {
            throw new Error(`[${NAME}] ${where}/attributes/${semantic}: accessor ${accessorIndex} has count ${accessorDef.count}, the stream decodes ${result.pointCount} points`);
          }
          if (TYPE_SIZES[accessorDef.type] !== attribute.itemSize) {
            throw new Error(`[${NAME}] ${where}/attributes/${semantic}: accessor ${accessorIndex} is ${accessorDef.type}, the stream has ${attribute.itemSize} components`);
          }
          let array;
          try {
            array = asComponentType(attribute.array, accessorDef.componentType);
          } catch (error) {
            throw new Error(`[${NAME}] ${where}/attributes/${semantic}: ${error.message}`);
          }
          context.accessors[accessorIndex].setArray(array);
        }
      });
    });
    return this;
  }

  read(_context) {
    return this;
  }

  prewrite(context, _propertyType) {
    const logger = this.document.getLogger();
    if (!this._encoder) throw new Error(`[${NAME}] Please install extension dependency, "hfdraco.encoder".`);
    if (!this._decoder) throw new Error(`[${NAME}] Please install extension dependency, "hfdraco.decoder".`);
    this._encoder.validateOptions(this._encoderOptions);
    const root = this.document.getRoot();
    const candidates = [];
    root.listMeshes().forEach((mesh, m) => {
      mesh.listPrimitives().forEach((prim, p) => {
        if (prim.getMode() !== Primitive.Mode.POINTS) return;
        if (!prim.getAttribute('POSITION')) {
          logger.warn(`[${NAME}] /meshes/${m}/primitives/${p}: no POSITION attribute; left uncompressed.`);
        } else if (prim.listTargets().length > 0) {
          logger.warn(`[${NAME}] /meshes/${m}/primitives/${p}: has morph targets, which compression would invalidate; left uncompressed.`);
        } else {
          candidates.push({ prim, mesh: m, primitive: p });
        }
      });
    });
    // An accessor a compressed primitive reads is replaced by one without data: a copy goes to
    // every other user (another primitive, an animation, ...), unless that user is a point
    // primitive with the same accessors, which then shares the compressed stream.
    const keyOf = (prim) => [prim.getIndices(), ...prim.listAttributes()]
      .filter(Boolean).map((a) => root.listAccessors().indexOf(a)).sort((a, b) => a - b).join('|');
    const included = new Set(candidates.map((c) => c.prim));
    const firstKeys = new Map(candidates.map((c) => [c.prim, keyOf(c.prim)]));
    for (const { prim } of candidates) {
      for (const accessor of [prim.getIndices(), ...prim.listAttributes()].filter(Boolean)) {
        const others = accessor.listParents().filter((parent) => parent.propertyType !== PropertyType.ROOT && parent !== prim);
        if (others.some((parent) => !included.has(parent) || firstKeys.get(parent) !== firstKeys.get(prim))) {
          prim.swap(accessor, accessor.clone());
        }
      }
    }
    const encodings = new Map(); // key -> {data, ids, count}
    const primitiveKeys = new Map();
    const totalPoints = candidates.reduce((n, c) => n + (c.prim.getIndices() || c.prim.getAttribute('POSITION')).getCount(), 0);
    const totalBytes = this._encoderOptions.bytes;
    this.lastReport = [];
    const accessorDefs = context.jsonDoc.json.accessors;
    for (const c of candidates) {
      const { prim } = c;
      const key = keyOf(prim);
      primitiveKeys.set(prim, key);
      if (encodings.has(key)) continue;
      const where = `/meshes/${c.mesh}/primitives/${c.primitive}`;
      const indices = prim.getIndices() ? prim.getIndices().getArray() : null;
      // hfdraco_gltf adds the attributes in the order of the primitive's JSON (unique id =
      // index); glTF-Transform keeps that order when it reads and writes.
      const semantics = prim.listSemantics();
      const attributes = semantics.map((semantic) => {
        const accessor = prim.getAttribute(semantic);
        const size = accessor.getElementSize();
        let array = accessor.getArray();
        if (!array) throw new Error(`[${NAME}] ${where}/attributes/${semantic}: the accessor has no data`);
        if (indices) {
          const gathered = new array.constructor(indices.length * size);
          for (let i = 0; i < indices.length; ++i) {
            const v = indices[i];
            if (v >= accessor.getCount()) throw new Error(`[${NAME}] ${where}/indices: index ${v} is out of range`);
            for (let k = 0; k < size; ++k) gathered[i * size + k] = array[v * size + k];
          }
          array = gathered;
        }
        return { semantic, array, itemSize: size, normalized: accessor.getNormalized() };
      });
      const position = attributes.find((a) => a.semantic === 'POSITION');
      if (!(position.array instanceof Float32Array) || position.itemSize !== 3) {
        throw new Error(`[${NAME}] ${where}/attributes/POSITION: the height-field method needs float VEC3 positions (quantized positions are not supported)`);
      }
      const options = { ...this._encoderOptions };
      const points = position.array.length / 3;
      if (totalBytes !== undefined) options.bytes = Math.max(1, Math.floor(totalBytes * points / totalPoints));
      let stream;
      try {
        stream = this._encoder.encode({ attributes }, options);
      } catch (error) {
        throw new Error(`[${NAME}] ${where}: ${error.message}`);
      }
      if (!stream.report.targetMet) {
        logger.warn(`[${NAME}] ${where}: rate target not met; the smallest stream the height-field method could make with these attributes has ${stream.length} bytes`);
      }
      const decoded = this._decoder.decode(stream);
      if (decoded.pointCount === 0) throw new Error(`[${NAME}] ${where}: the encoder produced no points`);
      const ids = {};
      semantics.forEach((semantic, id) => {
        const accessor = prim.getAttribute(semantic);
        const values = decoded.attributeList.find((a) => a.uniqueId === id);
        if (!values) throw new Error(`[${NAME}] ${where}/attributes/${semantic}: the encoder dropped this attribute`);
        const def = context.createAccessorDef(accessor);
        def.count = decoded.pointCount;
        delete def.min;
        delete def.max;
        if (semantic === 'POSITION') {
          const min = [Infinity, Infinity, Infinity];
          const max = [-Infinity, -Infinity, -Infinity];
          const a = values.array;
          for (let i = 0; i < a.length; i += 3) {
            for (let k = 0; k < 3; ++k) {
              if (a[i + k] < min[k]) min[k] = a[i + k];
              if (a[i + k] > max[k]) max[k] = a[i + k];
            }
          }
          def.min = min;
          def.max = max;
          def.componentType = 5126;
        }
        context.accessorIndexMap.set(accessor, accessorDefs.length);
        accessorDefs.push(def);
        ids[semantic] = id;
      });
      const buffer = prim.getAttribute('POSITION').getBuffer() || root.listBuffers()[0];
      if (!buffer) throw new Error(`[${NAME}] a buffer is required for the compressed streams`);
      if (!context.otherBufferViews.has(buffer)) context.otherBufferViews.set(buffer, []);
      context.otherBufferViews.get(buffer).push(stream);
      encodings.set(key, { data: stream, ids, indexed: !!indices });
      this.lastReport.push({ mesh: c.mesh, primitive: c.primitive, inputPoints: points,
                             outputPoints: decoded.pointCount, bytes: stream.length, report: stream.report });
    }
    context.extensionData[NAME] = { primitiveKeys, encodings };
    return this;
  }

  write(context) {
    const data = context.extensionData[NAME] || { primitiveKeys: new Map(), encodings: new Map() };
    for (const mesh of this.document.getRoot().listMeshes()) {
      const meshDef = context.jsonDoc.json.meshes[context.meshIndexMap.get(mesh)];
      mesh.listPrimitives().forEach((prim, i) => {
        const key = data.primitiveKeys.get(prim);
        if (key === undefined) return;
        const encoding = data.encodings.get(key);
        const primDef = meshDef.primitives[i];
        if (encoding.indexed) delete primDef.indices;
        primDef.extensions = primDef.extensions || {};
        primDef.extensions[NAME] = {
          bufferView: context.otherBufferViewsIndexMap.get(encoding.data),
          attributes: encoding.ids,
        };
      });
    }
    if (data.primitiveKeys.size === 0) {
      const json = context.jsonDoc.json;
      json.extensionsUsed = (json.extensionsUsed || []).filter((name) => name !== NAME);
      json.extensionsRequired = (json.extensionsRequired || []).filter((name) => name !== NAME);
    }
    return this;
  }
}

// KHR_draco_mesh_compression with POINTS primitives: glTF-Transform's KHRDracoMeshCompression
// (meshes read and written exactly as by it) that also reads and writes Draco point clouds on
// mode 0 primitives, the files `hfdraco_gltf compress -method kd_tree|sequential` writes and
// three.js' DRACOLoader reads (docs/gltf_extension.md, "Stock Draco methods in glTF": outside
// the letter of the KHR extension, which allows only triangles). Register it in place of
// KHRDracoMeshCompression (same extension name), with its dependencies ('draco3d.decoder',
// 'draco3d.encoder') and 'hfdraco.decoder' for reading point clouds.
//
// Points are written with Draco's own choice of method through the ExpertEncoder (kd-tree when
// every attribute is quantized or integer and the encode speed is below 10, else sequential),
// quantized with the extension's quantizationBits (glTF-Transform's defaults: POSITION 14,
// NORMAL 10, COLOR 8, TEX_COORD 12, GENERIC 12); the point order changes.
import { BufferUtils, GLB_BUFFER, Primitive, PropertyType } from '@gltf-transform/core';
import { KHRDracoMeshCompression } from '@gltf-transform/extensions';
import { createTransform, draco } from '@gltf-transform/functions';

const NAME = 'KHR_draco_mesh_compression';
const POINTS_DATA = 'KHR_draco_mesh_compression/points';
const DEFAULT_BITS = { POSITION: 14, NORMAL: 10, COLOR: 8, TEX_COORD: 12, GENERIC: 12 };
const TYPE_SIZES = { SCALAR: 1, VEC2: 2, VEC3: 3, VEC4: 4 };

function attributeEnum(semantic) {
  if (semantic === 'POSITION') return 'POSITION';
  if (semantic === 'NORMAL') return 'NORMAL';
  if (semantic.startsWith('COLOR_')) return 'COLOR';
  if (semantic.startsWith('TEXCOORD_')) return 'TEX_COORD';
  return 'GENERIC';
}

function isPointsDef(primDef) {
  return primDef.mode === Primitive.Mode.POINTS;
}

export class KHRDracoPointsCompression extends KHRDracoMeshCompression {
  static EXTENSION_NAME = NAME;
  readDependencies = ['draco3d.decoder', 'hfdraco.decoder'];
  _pointsDecoder = null;

  preread(context) {
    if (!this._decoderModule) {
      throw new Error(`[${NAME}] Please install extension dependency, "draco3d.decoder".`);
    }
    const json = context.jsonDoc.json;
    const hidden = [];
    try {
      (json.meshes || []).forEach((meshDef, m) => {
        (meshDef.primitives || []).forEach((primDef, p) => {
          const ext = primDef.extensions && primDef.extensions[NAME];
          if (!ext || !isPointsDef(primDef)) return;
          this._readPoints(context, primDef, ext, `/meshes/${m}/primitives/${p}/extensions/${NAME}`);
          // Hidden from KHRDracoMeshCompression.preread, which decodes meshes only.
          hidden.push([primDef, ext]);
          delete primDef.extensions[NAME];
        });
      });
      super.preread(context);
    } finally {
      for (const [primDef, ext] of hidden) primDef.extensions[NAME] = ext;
    }
    return this;
  }

  install(key, dependency) {
    if (key === 'hfdraco.decoder') this._pointsDecoder = dependency;
    return super.install(key, dependency);
  }

  // draco3dgltf's decoder is built without point clouds ("Unsupported geometry type."): the
  // points are decoded by the hfdraco WebAssembly decoder, which decodes Draco's point-cloud
  // methods through the same entry point as hfdraco_decoder.
  _readPoints(context, primDef, ext, where) {
    if (!this._pointsDecoder) {
      throw new Error(`[${NAME}] Please install extension dependency, "hfdraco.decoder" (Draco point clouds).`);
    }
    if (ext === null || typeof ext !== 'object' || !Number.isInteger(ext.bufferView) || ext.bufferView < 0 ||
        !ext.attributes || typeof ext.attributes !== 'object') {
      throw new Error(`[${NAME}] ${where}: needs a bufferView index and an attributes object`);
    }
    const json = context.jsonDoc.json;
    const view = (json.bufferViews || [])[ext.bufferView];
    if (!view) throw new Error(`[${NAME}] ${where}/bufferView: ${ext.bufferView} is not a bufferView of the asset`);
    const bufferDef = json.buffers[view.buffer];
    const resource = bufferDef.uri ? context.jsonDoc.resources[bufferDef.uri] : context.jsonDoc.resources[GLB_BUFFER];
    const bytes = BufferUtils.toView(resource, view.byteOffset || 0, view.byteLength);
    let result;
    try {
      result = this._pointsDecoder.decode(bytes);
    } catch (error) {
      throw new Error(`[${NAME}] ${where}: cannot decode bufferView ${ext.bufferView}: ${error.message}`);
    }
    if (result.faceCount) throw new Error(`[${NAME}] ${where}: a POINTS primitive must hold a Draco point cloud, not a mesh`);
    const types = { 5126: Float32Array, 5125: Uint32Array, 5123: Uint16Array, 5121: Uint8Array, 5122: Int16Array, 5120: Int8Array };
    for (const semantic of Object.keys(ext.attributes)) {
      const accessorIndex = primDef.attributes[semantic];
      const accessorDef = json.accessors[accessorIndex];
      if (!accessorDef) throw new Error(`[${NAME}] ${where}/attributes/${semantic}: not an attribute of the primitive`);
      const attribute = result.attributeList.find((a) => a.uniqueId === ext.attributes[semantic]);
      if (!attribute) {
        throw new Error(`[${NAME}] ${where}/attributes/${semantic}: the stream has no attribute of unique id ${ext.attributes[semantic]}`);
      }
      if (accessorDef.count !== result.pointCount || TYPE_SIZES[accessorDef.type] !== attribute.itemSize) {
        throw new Error(`[${NAME}] ${where}/attributes/${semantic}: accessor ${accessorIndex} (${accessorDef.count} x ${accessorDef.type}) does not match the stream (${result.pointCount} x ${attribute.itemSize})`);
      }
      const Type = types[accessorDef.componentType];
      if (!Type) throw new Error(`[${NAME}] ${where}/attributes/${semantic}: unsupported componentType`);
      context.accessors[accessorIndex].setArray(attribute.array instanceof Type ? attribute.array : Type.from(attribute.array));
    }
  }

  prewrite(context, propertyType) {
    if (!this._encoderModule) {
      throw new Error(`[${NAME}] Please install extension dependency, "draco3d.encoder".`);
    }
    const root = this.document.getRoot();
    const points = [];
    for (const mesh of root.listMeshes()) {
      for (const prim of mesh.listPrimitives()) {
        if (prim.getMode() === Primitive.Mode.POINTS && prim.getAttribute('POSITION') &&
            prim.listTargets().length === 0 && !prim.getIndices()) {
          points.push(prim);
        }
      }
    }
    // Accessors of a compressed point cloud are its own (a copy goes to any other user).
    for (const prim of points) {
      for (const accessor of prim.listAttributes()) {
        if (accessor.listParents().some((parent) => parent.propertyType !== PropertyType.ROOT && parent !== prim)) {
          prim.swap(accessor, accessor.clone());
        }
      }
    }
    // KHRDracoMeshCompression counts the point clouds among the "non-indexed primitives" it
    // skips: they are compressed here, so its warning counts only the others.
    const logger = this.document.getLogger();
    const warn = logger.warn;
    logger.warn = function (text, ...rest) {
      const m = /Skipping Draco compression of (\d+) non-indexed primitives/.exec(text);
      if (m) {
        const others = Number(m[1]) - points.length;
        if (others <= 0) return;
        text = text.replace(m[0], `Skipping Draco compression of ${others} non-indexed primitives`);
      }
      return warn.call(this, text, ...rest);
    };
    try {
      super.prewrite(context, propertyType);
    } finally {
      if (Object.prototype.hasOwnProperty.call(logger, 'warn')) delete logger.warn;
      if (logger.warn !== warn) logger.warn = warn;
    }
    const encoded = new Map();
    const accessorDefs = context.jsonDoc.json.accessors;
    for (const prim of points) {
      const result = this._encodePoints(prim);
      for (const semantic of prim.listSemantics()) {
        const accessor = prim.getAttribute(semantic);
        const def = context.createAccessorDef(accessor);
        def.count = result.count;
        context.accessorIndexMap.set(accessor, accessorDefs.length);
        accessorDefs.push(def);
      }
      const buffer = prim.getAttribute('POSITION').getBuffer() || root.listBuffers()[0];
      if (!context.otherBufferViews.has(buffer)) context.otherBufferViews.set(buffer, []);
      context.otherBufferViews.get(buffer).push(result.data);
      encoded.set(prim, result);
    }
    context.extensionData[POINTS_DATA] = encoded;
    return this;
  }

  _encodePoints(prim) {
    const em = this._encoderModule;
    const options = this._encoderOptions || {};
    const bits = { ...DEFAULT_BITS, ...(options.quantizationBits || {}) };
    const count = prim.getAttribute('POSITION').getCount();
    const builder = new em.PointCloudBuilder();
    const cloud = new em.PointCloud();
    const encoder = new em.ExpertEncoder(cloud);
    const buffer = new em.DracoInt8Array();
    try {
      const ids = {};
      for (const semantic of prim.listSemantics()) {
        const accessor = prim.getAttribute(semantic);
        const array = accessor.getArray();
        const type = em[attributeEnum(semantic)];
        const size = accessor.getElementSize();
        let id;
        if (array instanceof Float32Array) id = builder.AddFloatAttribute(cloud, type, count, size, array);
        else if (array instanceof Uint8Array) id = builder.AddUInt8Attribute(cloud, type, count, size, array);
        else if (array instanceof Int8Array) id = builder.AddInt8Attribute(cloud, type, count, size, array);
        else if (array instanceof Uint16Array) id = builder.AddUInt16Attribute(cloud, type, count, size, array);
        else if (array instanceof Int16Array) id = builder.AddInt16Attribute(cloud, type, count, size, array);
        else if (array instanceof Uint32Array) id = builder.AddUInt32Attribute(cloud, type, count, size, array);
        else throw new Error(`[${NAME}] ${semantic}: unsupported array type`);
        if (id < 0) throw new Error(`[${NAME}] error compressing the "${semantic}" attribute of a point cloud`);
        if (accessor.getNormalized()) builder.SetNormalizedFlagForAttribute(cloud, id, true);
        // Floats are quantized; integer attributes are coded as they are.
        if (array instanceof Float32Array) encoder.SetAttributeQuantization(id, bits[attributeEnum(semantic)]);
        ids[semantic] = id;
      }
      encoder.SetSpeedOptions(options.encodeSpeed ?? 5, options.decodeSpeed ?? 5);
      encoder.SetTrackEncodedProperties(true);
      const byteLength = encoder.EncodeToDracoBuffer(false, buffer);
      if (byteLength <= 0) throw new Error(`[${NAME}] Draco could not compress a point cloud`);
      const data = new Uint8Array(byteLength);
      for (let i = 0; i < byteLength; ++i) data[i] = buffer.GetValue(i);
      return { data, ids, count: encoder.GetNumberOfEncodedPoints() };
    } finally {
      em.destroy(buffer);
      em.destroy(encoder);
      em.destroy(cloud);
      em.destroy(builder);
    }
  }

  write(context) {
    super.write(context);
    const encoded = context.extensionData[POINTS_DATA] || new Map();
    if (encoded.size === 0) return this;
    for (const mesh of this.document.getRoot().listMeshes()) {
      const meshDef = context.jsonDoc.json.meshes[context.meshIndexMap.get(mesh)];
      mesh.listPrimitives().forEach((prim, i) => {
        const result = encoded.get(prim);
        if (!result) return;
        const primDef = meshDef.primitives[i];
        primDef.extensions = primDef.extensions || {};
        primDef.extensions[NAME] = {
          bufferView: context.otherBufferViewsIndexMap.get(result.data),
          attributes: result.ids,
        };
      });
    }
    // KHRDracoMeshCompression.write drops the extension when it compressed no mesh.
    const json = context.jsonDoc.json;
    json.extensionsUsed = json.extensionsUsed || [];
    if (!json.extensionsUsed.includes(NAME)) json.extensionsUsed.push(NAME);
    if (this.isRequired()) {
      json.extensionsRequired = json.extensionsRequired || [];
      if (!json.extensionsRequired.includes(NAME)) json.extensionsRequired.push(NAME);
    }
    return this;
  }
}

// glTF-Transform's draco() creates the stock KHRDracoMeshCompression (unless the document has
// this one already, from reading a Draco file): this transform swaps it for
// KHRDracoPointsCompression with the same options, so that the point clouds are compressed too.
export function useDracoPoints() {
  return createTransform('draco-points', (document) => {
    const ext = document.getRoot().listExtensionsUsed().find((e) => e.extensionName === NAME);
    if (!ext || ext instanceof KHRDracoPointsCompression) return;
    const required = ext.isRequired();
    const options = ext._encoderOptions;
    ext.dispose();
    document.createExtension(KHRDracoPointsCompression).setRequired(required).setEncoderOptions(options);
  });
}

// draco() of @gltf-transform/functions (meshes: the same) that also compresses POINTS primitives.
export function dracoPoints(options = {}) {
  return createTransform('draco-points', async (document) => {
    await document.transform(draco(options), useDracoPoints());
  });
}

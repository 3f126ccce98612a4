// The hfdraco glTF-Transform package (build/web/gltf-transform/, next to the WebAssembly modules
// of build/web): the HFDRACO_point_cloud_compression extension, a KHR_draco_mesh_compression
// extension that also takes POINTS primitives, the hfdraco() transform and the dependencies.
import { createTransform } from '@gltf-transform/functions';
import { HfdracoPointCloudCompression } from './hfdraco-point-cloud-compression.mjs';

export { HfdracoPointCloudCompression, HFDRACO_POINT_CLOUD_COMPRESSION } from './hfdraco-point-cloud-compression.mjs';
export { KHRDracoPointsCompression, dracoPoints, useDracoPoints } from './draco-points-compression.mjs';

// {'hfdraco.decoder', 'hfdraco.encoder'} for io.registerDependencies(): the WebAssembly modules
// of the parent folder (hfdraco_decoder.mjs + .wasm, hfdraco_encoder.mjs + .wasm).
export async function hfdracoDependencies({ encoder = true } = {}) {
  const { default: HfdracoDecoderModule } = await import('../hfdraco_decoder.mjs');
  const dependencies = { 'hfdraco.decoder': await HfdracoDecoderModule() };
  if (encoder) {
    const { default: HfdracoEncoderModule } = await import('../hfdraco_encoder.mjs');
    dependencies['hfdraco.encoder'] = await HfdracoEncoderModule();
  }
  return dependencies;
}

// Compresses every POINTS primitive with the height-field method when the document is written
// (as draco() does for meshes): `options` are those of the WebAssembly encoder's encode()
// (bitsPerPoint | bytes | psnr | allBitplanes, splitAngle, ..., compressionLevel). The extension
// is required: files are written without an uncompressed fallback.
export function hfdraco(options = {}) {
  return createTransform('hfdraco', async (document) => {
    document.createExtension(HfdracoPointCloudCompression).setRequired(true).setEncoderOptions(options);
  });
}

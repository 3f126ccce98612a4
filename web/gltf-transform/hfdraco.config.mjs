// glTF-Transform CLI configuration: every extension of the CLI, KHR_draco_mesh_compression
// replaced by the one that also takes POINTS primitives, HFDRACO_point_cloud_compression, and
// the `hfdraco` command.
//   npx gltf-transform --config build/web/gltf-transform/hfdraco.config.mjs \
//       hfdraco in.glb out.glb --bpp 2
// As the CLI does for Draco and Meshopt, every command decodes HFDRACO_point_cloud_compression
// on input (with a warning) instead of compressing again on output; `hfdraco` compresses, and
// `draco` compresses point clouds too (KHR_draco_mesh_compression on POINTS primitives).
import { ALL_EXTENSIONS } from '@gltf-transform/extensions';
import { HfdracoPointCloudCompression, KHRDracoPointsCompression, hfdraco, hfdracoDependencies, useDracoPoints } from './index.mjs';

const NAME = HfdracoPointCloudCompression.EXTENSION_NAME;

export default {
  extensions: [
    ...ALL_EXTENSIONS.filter((e) => e.EXTENSION_NAME !== KHRDracoPointsCompression.EXTENSION_NAME),
    KHRDracoPointsCompression,
    HfdracoPointCloudCompression,
  ],
  onProgramReady: async ({ program, io, Session }) => {
    // The CLI (caporal) takes the first argument as the command name: `gltf-transform --config
    // FILE hfdraco ...` would fail with "Unknown command --config". The global option is moved
    // behind the command before the CLI parses process.argv (after this hook).
    if (process.argv[2] === '--config' && process.argv.length > 4) {
      process.argv.push(...process.argv.splice(2, 2));
    }
    const dependencies = await hfdracoDependencies();
    io.registerDependencies(dependencies);
    const transform = Session.prototype.transform;
    Session.prototype.transform = async function (...transforms) {
      const read = this._io.read;
      const logger = this._logger;
      // Decode once, as the CLI does for KHR_draco_mesh_compression.
      this._io.read = async function (...args) {
        const document = await read.apply(this, args);
        if (document.getRoot().listExtensionsUsed().some((e) => e.extensionName === NAME)) {
          document.disposeExtension(NAME);
          logger.warn(`Decoded ${NAME}. Further compression will be lossy.`);
        }
        return document;
      };
      try {
        // `draco` (and `optimize --compress draco`) create the stock Draco extension: swapped
        // for the one that also compresses POINTS primitives.
        return await transform.apply(this, [...transforms, useDracoPoints()]);
      } finally {
        this._io.read = read;
      }
    };

    const number = (name) => (value) => {
      const n = Number(value);
      if (value === '' || value === true || !Number.isFinite(n)) throw new Error(`--${name} expects a number, got "${value}"`);
      return n;
    };
    program
      .command('hfdraco', 'Compress point clouds with the hfdraco height-field method')
      .help(`
Compresses every POINTS primitive with hfdraco's height-field codec into the vendor extension
HFDRACO_point_cloud_compression (listed in extensionsRequired; loaders need the hfdraco decoder,
e.g. its three.js plugin). Meshes, materials, textures and everything else are kept as they are.

The codec is lossy: the decoded points are new samples of the same surface (another count and
order). Give one rate target: --bpp (default 2 bits per input point, each stream), --bytes (all
streams together, shared in proportion to their points) or --psnr (a quality in dB). The
output is that of \`hfdraco_gltf compress -method heightfield\` with the same flags.

Documentation: docs/gltf_extension.md of the hfdraco project.
`.trim())
      .argument('<input>', 'Path to read glTF 2.0 (.glb, .gltf) model')
      .argument('<output>', 'Path to write output')
      .option('--bpp <bits>', 'Target size in bits per input point, each stream (default 2).', { validator: number('bpp') })
      .option('--bytes <n>', 'Target size in bytes of all point-cloud streams together.', { validator: number('bytes') })
      .option('--psnr <dB>', 'Target quality instead of a size (PSNR in dB, docs/metrics.md).', { validator: number('psnr') })
      .option('--all-bitplanes', 'Code every bit plane (finest quality, largest size).', { default: false })
      .option('--quality-metric <metric>', 'What --psnr targets: points (default) or mls.', { validator: ['points', 'mls'] })
      .option('--max-patches <n>', 'Cap on the number of patches.', { validator: number('max-patches') })
      .option('--scale <s>', 'Resampled points per input point, or auto (default: chosen by the rate).', { validator: (v) => (v === 'auto' ? v : number('scale')(v)) })
      .option('--quantize-normal <bits>', 'Quantization bits for normals (default 8).', { validator: number('quantize-normal') })
      .option('--quantize-texcoord <bits>', 'Quantization bits for texture coordinates (default 10).', { validator: number('quantize-texcoord') })
      .option('--quantize-generic <bits>', 'Quantization bits for other attributes (default 8).', { validator: number('quantize-generic') })
      .option('--compression-level <level>', 'Draco compression level of the other attributes, 0-10 (default 7).', { validator: number('compression-level') })
      .option('--color-codec <codec>', 'RGB colours: heightfield (default: on the patch grids, sharing the rate) or draco.', { validator: ['heightfield', 'draco'] })
      .option('--color-weight <w>', 'Weight of colour against geometry in the split of the rate (default 1).', { validator: number('color-weight') })
      .option('--color-bpp <bits>', 'Pins the colour share of the rate, bits per input point.', { validator: number('color-bpp') })
      .option('--normals <mode>', 'coded (default: the input normals by Draco) or derived (zero bits, from the decoded heights).', { validator: ['coded', 'derived'] })
      .action(async ({ args, options, logger }) => {
        const encoderOptions = {
          bitsPerPoint: options.bpp, bytes: options.bytes, psnr: options.psnr,
          allBitplanes: options.allBitplanes ? true : undefined,
          qualityMetric: options.qualityMetric, maxPatches: options.maxPatches, scale: options.scale,
          quantizeNormal: options.quantizeNormal, quantizeTexcoord: options.quantizeTexcoord,
          quantizeGeneric: options.quantizeGeneric, compressionLevel: options.compressionLevel,
          colorCodec: options.colorCodec, colorWeight: options.colorWeight, colorBpp: options.colorBpp,
          normals: options.normals,
        };
        for (const key of Object.keys(encoderOptions)) if (encoderOptions[key] === undefined) delete encoderOptions[key];
        // Bad options fail before the input is read.
        dependencies['hfdraco.encoder'].validateOptions(encoderOptions);
        let extension = null;
        const capture = createCapture((e) => { extension = e; });
        await Session.create(io, logger, args.input, args.output).transform(hfdraco(encoderOptions), capture);
        for (const entry of extension ? extension.lastReport : []) {
          const r = entry.report;
          logger.info(`hfdraco: /meshes/${entry.mesh}/primitives/${entry.primitive}: ${entry.inputPoints} -> ` +
            `${entry.outputPoints} points, ${entry.bytes} bytes (${(8 * entry.bytes / entry.inputPoints).toFixed(3)} bpp), ` +
            `${r.patches} patches`);
        }
        if (extension && extension.lastReport.length === 0) logger.warn('hfdraco: no POINTS primitive was compressed.');
      });
  },
};

// A transform that only finds the extension hfdraco() created (its report is filled on write).
function createCapture(found) {
  const capture = async (document) => {
    const extension = document.getRoot().listExtensionsUsed().find((e) => e.extensionName === NAME);
    found(extension || null);
  };
  Object.defineProperty(capture, 'name', { value: 'hfdraco-report' });
  return capture;
}

// The C interface of the WebAssembly encoder (build/web/hfdraco_encoder.wasm): the height-field
// encoder of hfdraco_encoder (hfdraco::EncodeHeightField), single-threaded. encoder_api.js
// builds a point cloud attribute by attribute (hfe_new, hfe_add_attribute), optionally the
// faces of the surface the points sample (hfe_set_faces: the reference of the points metric,
// as hfdraco_encoder reads a mesh file's faces), then calls hfe_encode with the options and
// reads the stream and the report through the getters; hfe_free releases everything.
#include <emscripten/emscripten.h>
#include <malloc.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "draco/attributes/geometry_attribute.h"
#include "draco/attributes/point_attribute.h"
#include "draco/core/draco_types.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/mesh.h"
#include "draco/point_cloud/point_cloud.h"
#include "hfdraco/hfdraco.h"

namespace {

struct EncodeJob {
  std::unique_ptr<draco::PointCloud> cloud;
  std::unique_ptr<draco::Mesh> reference;  // positions + faces, when given
  std::string error;
  std::vector<uint8_t> stream;
  hfdraco::HeightFieldEncodeReport report;
};

// Option slots of hfe_encode (encoder_api.js writes the same order). NaN = not given.
enum Option {
  kBitsPerPoint, kBytes, kPsnr, kAllBitplanes, kSplitAngle, kMergeAngle, kMaxPatches,
  kSamplingScale, kQualityMetric, kTrimBorders, kPrecompensate, kZeroPadding, kLevels,
  kNormalBits, kTexCoordBits, kGenericBits, kCompressionLevel, kColorCodec, kColorWeight,
  kColorBitsPerPoint, kNormals, kNumOptions
};

bool Given(const double *o, int i) { return o[i] == o[i]; }

}  // namespace

extern "C" {

EMSCRIPTEN_KEEPALIVE EncodeJob *hfe_new(uint32_t num_points) {
  auto *job = new (std::nothrow) EncodeJob;
  if (job == nullptr) return nullptr;
  try {
    job->cloud = std::make_unique<draco::PointCloud>();
    job->cloud->set_num_points(num_points);
  } catch (const std::bad_alloc &) {
    delete job;
    return nullptr;
  }
  return job;
}

EMSCRIPTEN_KEEPALIVE void hfe_free(EncodeJob *job) { delete job; }

// Adds an attribute of `num_points` values, `components` of draco::DataType `data_type` each,
// tightly packed at `data`. The unique id is the attribute's index (as hfdraco_gltf assigns
// them). Returns the id, or -1.
EMSCRIPTEN_KEEPALIVE int hfe_add_attribute(EncodeJob *job, int type, int data_type,
                                           int components, int normalized, const uint8_t *data,
                                           uint32_t byte_length) {
  try {
    draco::PointCloud &pc = *job->cloud;
    const int64_t element =
        static_cast<int64_t>(components) *
        draco::DataTypeLength(static_cast<draco::DataType>(data_type));
    if (components < 1 || components > 4 || element <= 0 ||
        static_cast<uint64_t>(element) * pc.num_points() != byte_length) {
      job->error = "attribute data of the wrong size";
      return -1;
    }
    draco::GeometryAttribute ga;
    ga.Init(static_cast<draco::GeometryAttribute::Type>(type), nullptr,
            static_cast<int8_t>(components), static_cast<draco::DataType>(data_type),
            normalized != 0, element, 0);
    const int id = pc.AddAttribute(ga, true, pc.num_points());
    if (id < 0) {
      job->error = "cannot create the attribute";
      return -1;
    }
    draco::PointAttribute *attribute = pc.attribute(id);
    attribute->set_unique_id(static_cast<uint32_t>(id));
    if (byte_length) attribute->buffer()->Write(0, data, byte_length);
    return id;
  } catch (const std::bad_alloc &) {
    job->error = "out of memory while copying the attributes";
    return -1;
  }
}

// The faces (3 indices each into the points) of the surface the points sample.
EMSCRIPTEN_KEEPALIVE int hfe_set_faces(EncodeJob *job, const uint32_t *indices,
                                       uint32_t num_faces) {
  try {
    const draco::PointCloud &pc = *job->cloud;
    const draco::PointAttribute *position =
        pc.GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (position == nullptr) {
      job->error = "faces need the positions first";
      return -1;
    }
    auto mesh = std::make_unique<draco::Mesh>();
    mesh->set_num_points(pc.num_points());
    auto copy = std::make_unique<draco::PointAttribute>();
    copy->CopyFrom(*position);
    mesh->AddAttribute(std::move(copy));
    for (uint32_t f = 0; f < num_faces; ++f) {
      draco::Mesh::Face face;
      for (int c = 0; c < 3; ++c) {
        const uint32_t v = indices[3 * f + c];
        if (v >= pc.num_points()) {
          job->error = "face index " + std::to_string(v) + " is out of range (" +
                       std::to_string(pc.num_points()) + " points)";
          return -1;
        }
        face[c] = draco::PointIndex(v);
      }
      mesh->AddFace(face);
    }
    job->reference = std::move(mesh);
    return 0;
  } catch (const std::bad_alloc &) {
    job->error = "out of memory while copying the faces";
    return -1;
  }
}

// Encodes with the options `o` (kNumOptions doubles, NaN = default). Returns 0 or -1 (see
// hfe_error).
EMSCRIPTEN_KEEPALIVE int hfe_encode(EncodeJob *job, const double *o) {
  using Metric = hfdraco::HeightFieldEncoderOptions::QualityMetric;
  using ColourCodec = hfdraco::HeightFieldEncoderOptions::ColourCodec;
  hfdraco::HeightFieldEncoderOptions options;
  options.threads = 1;
  if (Given(o, kBitsPerPoint)) options.bits_per_point = o[kBitsPerPoint];
  if (Given(o, kBytes)) options.target_bytes = static_cast<int64_t>(o[kBytes]);
  if (Given(o, kPsnr)) options.target_psnr = o[kPsnr];
  if (Given(o, kAllBitplanes)) options.all_bitplanes = o[kAllBitplanes] != 0;
  if (Given(o, kSplitAngle)) options.split_angle_degrees = o[kSplitAngle];
  if (Given(o, kMergeAngle)) options.merge_angle_degrees = o[kMergeAngle];
  if (Given(o, kMaxPatches)) options.max_patches = static_cast<size_t>(o[kMaxPatches]);
  if (Given(o, kSamplingScale)) options.sampling_scale = o[kSamplingScale];
  if (Given(o, kQualityMetric)) options.quality_metric = o[kQualityMetric] != 0 ? Metric::kMls : Metric::kPoints;
  if (Given(o, kTrimBorders)) options.trim_borders = static_cast<int>(o[kTrimBorders]);
  if (Given(o, kPrecompensate)) options.precompensation_iterations = static_cast<int>(o[kPrecompensate]);
  if (Given(o, kZeroPadding)) options.zero_padding = o[kZeroPadding] != 0;
  if (Given(o, kLevels)) options.wavelet_levels = static_cast<int>(o[kLevels]);
  if (Given(o, kNormalBits)) options.normal_quantization_bits = static_cast<int>(o[kNormalBits]);
  if (Given(o, kTexCoordBits)) options.tex_coord_quantization_bits = static_cast<int>(o[kTexCoordBits]);
  if (Given(o, kGenericBits)) options.generic_quantization_bits = static_cast<int>(o[kGenericBits]);
  if (Given(o, kCompressionLevel)) options.compression_level = static_cast<int>(o[kCompressionLevel]);
  // kColorCodec: 0 = on the patch grids, 1 = Draco's attribute coder.
  if (Given(o, kColorCodec)) options.colour_codec = o[kColorCodec] != 0 ? ColourCodec::kDraco : ColourCodec::kHeightField;
  if (Given(o, kColorWeight)) options.colour_weight = o[kColorWeight];
  if (Given(o, kColorBitsPerPoint)) options.colour_bits_per_point = o[kColorBitsPerPoint];
  // kNormals: 0 = the input's normals coded by Draco's coder, 1 = derived by the decoder.
  if (Given(o, kNormals)) {
    options.normals = o[kNormals] != 0 ? hfdraco::HeightFieldEncoderOptions::NormalsMode::kDerived
                                       : hfdraco::HeightFieldEncoderOptions::NormalsMode::kCoded;
  }
  if (options.quality_metric == Metric::kPoints && job->reference &&
      job->reference->num_faces() > 0) {
    options.reference_mesh = job->reference.get();
  }
  try {
    draco::EncoderBuffer buffer;
    const draco::Status status = hfdraco::EncodeHeightField(*job->cloud, options, &buffer,
                                                            &job->report);
    if (!status.ok()) {
      job->error = status.error_msg_string();
      return -1;
    }
    job->stream.assign(buffer.data(), buffer.data() + buffer.size());
  } catch (const std::bad_alloc &) {
    job->error = "out of memory while encoding";
    return -1;
  } catch (const std::length_error &) {
    job->error = "out of memory while encoding";
    return -1;
  }
  return 0;
}

EMSCRIPTEN_KEEPALIVE const char *hfe_error(const EncodeJob *job) {
  return job->error.empty() ? nullptr : job->error.c_str();
}
EMSCRIPTEN_KEEPALIVE const uint8_t *hfe_stream(const EncodeJob *job) { return job->stream.data(); }
EMSCRIPTEN_KEEPALIVE uint32_t hfe_stream_size(const EncodeJob *job) {
  return static_cast<uint32_t>(job->stream.size());
}

// Report fields as doubles: 0 input points, 1 output points, 2 patches, 3 file bytes,
// 4 container bits, 5 stream header bits, 6 patch header bits, 7 mask bits, 8 wavelet header
// bits, 9 wavelet bits, 10 target bpp, 11 target met, 12 measured E_rms units, 13 measured
// points units, 14 points against mesh, 15 psnr metric units, 16 estimated height rms units,
// 17 bbox diagonal, 18 sampling scale used, 19 rate saturated, 20 point layer bits, 21 point
// layer points, 22 uncovered input points, 23 of those left out, 24 patches left to the layer,
// 25 colours coded on the grid, 26 colour bits (not in the container bits then), 27 of those
// the point layer's, 28 colour coding mse, 29 colour resampling mse, 30 normals derived.
EMSCRIPTEN_KEEPALIVE double hfe_report(const EncodeJob *job, int field) {
  const hfdraco::HeightFieldEncodeReport &r = job->report;
  switch (field) {
    case 0: return static_cast<double>(r.input_points);
    case 1: return static_cast<double>(r.output_points);
    case 2: return static_cast<double>(r.patches);
    case 3: return static_cast<double>(r.file_bytes);
    case 4: return static_cast<double>(r.container_bits);
    case 5: return static_cast<double>(r.stream_header_bits);
    case 6: return static_cast<double>(r.patch_header_bits);
    case 7: return static_cast<double>(r.mask_bits);
    case 8: return static_cast<double>(r.wavelet_header_bits);
    case 9: return static_cast<double>(r.wavelet_bits);
    case 10: return r.target_bits_per_point;
    case 11: return r.target_met ? 1 : 0;
    case 12: return r.measured_e_rms_units;
    case 13: return r.measured_points_units;
    case 14: return r.points_against_mesh ? 1 : 0;
    case 15: return r.psnr_metric_units;
    case 16: return r.estimated_height_rms_units;
    case 17: return r.bbox_diagonal;
    case 18: return r.sampling_scale;
    case 19: return r.rate_saturated ? 1 : 0;
    case 20: return static_cast<double>(r.layer_bits);
    case 21: return static_cast<double>(r.layer_points);
    case 22: return static_cast<double>(r.uncovered_points);
    case 23: return static_cast<double>(r.left_out_points);
    case 24: return static_cast<double>(r.dropped_patches);
    case 25: return r.colour_coded ? 1 : 0;
    case 26: return static_cast<double>(r.colour_bits);
    case 27: return static_cast<double>(r.colour_layer_bits);
    case 28: return r.colour_coding_mse;
    case 29: return r.colour_resampling_mse;
    case 30: return r.normals_derived ? 1 : 0;
  }
  return 0;
}
EMSCRIPTEN_KEEPALIVE const char *hfe_geometry_report(const EncodeJob *job) {
  return job->report.geometry_report.c_str();
}
EMSCRIPTEN_KEEPALIVE uint32_t hfe_heap_in_use() {
  return static_cast<uint32_t>(mallinfo().uordblks);
}

}  // extern "C"

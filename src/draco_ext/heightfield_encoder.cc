// EncodeHeightField (include/hfdraco/hfdraco.h): hfcore's encoder inside a Draco container.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <mutex>

#include "draco/compression/config/encoder_options.h"
#include "draco/metadata/geometry_metadata.h"
#include "draco_ext/encode_progress.h"
#include "draco_ext/heightfield_point_cloud_encoder.h"
#include "draco_ext/point_conversion.h"
#include "draco_ext/status_convert.h"
#include "hfcore/colour_decoder.h"
#include "hfcore/colour_encoder.h"
#include "hfcore/colour_space.h"
#include "hfcore/decoder.h"
#include "hfcore/coding/rate_allocation.h"
#include "hfcore/geometry/colour_resampling.h"
#include "hfcore/geometry/derived_normals.h"
#include "hfcore/encoder.h"
#include "hfcore/geometry/mls.h"
#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/unique_points.h"
#include "hfcore/coding/point_layer_encoder.h"
#include "hfcore/mesh_distance.h"
#include "hfcore/point_layer.h"
#include "hfcore/metrics.h"
#include "hfcore/parallel.h"
#include "hfdraco/hfdraco.h"

namespace hfdraco {

class ReferenceSurface {
 public:
  std::shared_ptr<const hf::TriangleMeshDistance> distance;
  double open_border_fraction = 0.0;  // edges used by one face only, over all edges
};

namespace {

// Draco's header and metadata in a height-field file: the container's bits that are not per
// point (HeightFieldEncodeReport::other_attribute_bits).
constexpr size_t kContainerOverheadBits = 1024;

draco::Status Error(const std::string &message) {
  return draco::Status(draco::Status::DRACO_ERROR, message);
}

draco::Status InvalidParameter(const std::string &message) {
  return draco::Status(draco::Status::INVALID_PARAMETER, message);
}

// The rate target in bits per input point (-bpp, or -bytes over the distinct input points).
double TargetBitsPerPoint(const HeightFieldEncoderOptions &o, size_t input_points) {
  return o.target_bytes > 0
             ? 8.0 * static_cast<double>(o.target_bytes) / static_cast<double>(input_points)
             : o.bits_per_point;
}

draco::Status ValidateOptions(const HeightFieldEncoderOptions &o) {
  int targets = (o.target_bytes > 0) + (o.target_psnr > 0) + o.all_bitplanes;
  if (targets > 1) return InvalidParameter("give only one of a size, a PSNR or all bit planes");
  if (targets == 0 && !(o.bits_per_point > 0 && std::isfinite(o.bits_per_point)))
    return InvalidParameter("bits per point must be a positive number");
  if (o.target_bytes < 0) return InvalidParameter("target size must be positive");
  if (o.target_psnr < 0 || !std::isfinite(o.target_psnr))
    return InvalidParameter("target PSNR must be a positive number of dB");
  if (o.split_angle_degrees < 0 || o.split_angle_degrees >= 90 || o.merge_angle_degrees < 0 ||
      o.merge_angle_degrees >= 90)
    return InvalidParameter("cone angles must be in (0, 90) degrees");
  if (!(o.sampling_scale == 0 || (o.sampling_scale >= 0.005 && o.sampling_scale <= 16)))
    return InvalidParameter("sampling scale must be in [0.005, 16] (or 0: chosen by the rate)");
  if (o.wavelet_levels < 0 || o.wavelet_levels > hf::kMaxWaveletLevels)
    return InvalidParameter("wavelet levels must be in 0..8");
  if (o.precompensation_iterations < -1 || o.precompensation_iterations > 8)
    return InvalidParameter("precompensation iterations must be in 0..8 (or -1: automatic)");
  if (!(o.colour_weight >= 0 && std::isfinite(o.colour_weight)))
    return InvalidParameter("colour weight must be a number >= 0");
  if (!(o.colour_bits_per_point >= 0 && std::isfinite(o.colour_bits_per_point)))
    return InvalidParameter("colour bits per point must be a number >= 0");
  if (o.colour_bits_per_point > 0 && o.target_bytes <= 0 && o.target_psnr <= 0 &&
      !o.all_bitplanes && o.colour_bits_per_point >= o.bits_per_point)
    return InvalidParameter("colour bits per point must be below the file's bits per point");
  if (o.compression_level < 0 || o.compression_level > 10)
    return InvalidParameter("compression level must be in 0..10");
  return draco::OkStatus();
}

hf::CodecOptions ToCodecOptions(const HeightFieldEncoderOptions &o) {
  hf::CodecOptions c;
  if (o.split_angle_degrees > 0) c.geometry.partition.split_angle_degrees = o.split_angle_degrees;
  if (o.merge_angle_degrees > 0) {
    c.geometry.partition.merge_angle_degrees = o.merge_angle_degrees;
    // The cap-driven widening starts from the requested cone.
    c.geometry.partition.max_merge_angle_degrees =
        std::max(c.geometry.partition.max_merge_angle_degrees, o.merge_angle_degrees);
  }
  if (o.max_patches > 0) c.geometry.partition.max_patches = o.max_patches;
  c.geometry.parameterization.sampling_scale = o.sampling_scale > 0 ? o.sampling_scale : 1.0;
  c.geometry.threads = o.threads;
  c.wavelet = o.zero_padding ? hf::WaveletMode::kZeroPadding : hf::WaveletMode::kShapeAdaptive;
  c.wavelet_levels = o.wavelet_levels;
  // Automatic: decided in PrepareInput from the reference mesh's borders.
  c.geometry.parameterization.trim_support = o.trim_borders > 0;
  c.precompensation_iterations =
      o.precompensation_iterations >= 0
          ? o.precompensation_iterations
          : (o.quality_metric == HeightFieldEncoderOptions::QualityMetric::kMls ? 1 : 0);
  return c;
}

// The decoded cloud: positions (filled later) and every other attribute of `input`, taken
// from the input point nearest to each resampled point.
draco::Status BuildOutputCloud(const draco::PointCloud &input, const hf::PointList &input_points,
                               const std::vector<uint32_t> &input_index,
                               const hf::PointList &patch_points,
                               const hf::PointList &layer_points, int threads,
                               draco::PointCloud *out, const std::vector<int> &skip = {}) {
  auto skipped = [&](int a) { return std::find(skip.begin(), skip.end(), a) != skip.end(); };
  // The decoded points: the patches' then the layer's (two lists, not a copy of both: at the
  // encoder's peak in its trials that copy was 34 bytes per input point, 8 M-point sphere).
  const size_t n = patch_points.size() + layer_points.size();
  auto point = [&](size_t i) -> const hf::Vec3 & {
    return i < patch_points.size() ? patch_points[i] : layer_points[i - patch_points.size()];
  };
  out->set_num_points(static_cast<draco::PointIndex::ValueType>(n));
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  const int pos_id = out->AddAttribute(position, true, static_cast<uint32_t>(n));
  if (pos_id < 0) return Error("cannot create the position attribute");
  // Geometry and attribute metadata travel with the file (e.g. a LAS file's origin).
  if (input.GetMetadata() != nullptr)
    out->AddMetadata(std::make_unique<draco::GeometryMetadata>(*input.GetMetadata()));
  const draco::PointAttribute *in_pos = input.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  out->attribute(pos_id)->set_unique_id(in_pos->unique_id());

  bool has_others = false;
  for (int a = 0; a < input.num_attributes(); ++a)
    has_others |= input.attribute(a)->attribute_type() != draco::GeometryAttribute::POSITION &&
                  !skipped(a);
  if (!has_others) return draco::OkStatus();

  hf::KdTree3 tree(input_points);
  std::vector<uint32_t> nearest(n);
  hf::ParallelFor(n, threads, [&](size_t i) { nearest[i] = tree.Nearest(point(i)).index; });
  for (int a = 0; a < input.num_attributes(); ++a) {
    const draco::PointAttribute *src = input.attribute(a);
    if (src->attribute_type() == draco::GeometryAttribute::POSITION || skipped(a)) continue;
    draco::GeometryAttribute ga;
    ga.Init(src->attribute_type(), nullptr, src->num_components(), src->data_type(),
            src->normalized(), src->byte_stride(), 0);
    const int id = out->AddAttribute(ga, true, static_cast<uint32_t>(n));
    if (id < 0) return Error("cannot create an attribute of the output");
    draco::PointAttribute *dst = out->attribute(id);
    dst->set_unique_id(src->unique_id());
    std::vector<uint8_t> value(src->byte_stride());
    for (size_t i = 0; i < n; ++i) {
      src->GetValue(src->mapped_index(draco::PointIndex(input_index[nearest[i]])), value.data());
      dst->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), value.data());
    }
  }
  return draco::OkStatus();
}

draco::EncoderOptions MakeDracoOptions(const HeightFieldEncoderOptions &o,
                                       const draco::PointCloud &pc) {
  draco::EncoderOptions options = draco::EncoderOptions::CreateDefaultOptions();
  const int speed = 10 - o.compression_level;
  options.SetSpeed(speed, speed);
  for (int a = 0; a < pc.num_attributes(); ++a) {
    int bits = 0;
    switch (pc.attribute(a)->attribute_type()) {
      case draco::GeometryAttribute::NORMAL: bits = o.normal_quantization_bits; break;
      case draco::GeometryAttribute::TEX_COORD: bits = o.tex_coord_quantization_bits; break;
      case draco::GeometryAttribute::GENERIC: bits = o.generic_quantization_bits; break;
      default: break;
    }
    if (bits > 0) options.SetAttributeInt(a, "quantization_bits", bits);
  }
  return options;
}

draco::Status EncodeContainer(const draco::PointCloud &pc, const draco::EncoderOptions &options,
                              const std::vector<uint8_t> &geometry_section,
                              const std::vector<uint8_t> &position_section,
                              draco::EncoderBuffer *out,
                              const std::vector<uint8_t> *colour_section = nullptr,
                              int colour_attribute = -1, int derived_normal_attribute = -1) {
  out->Clear();
  HeightFieldPointCloudEncoder encoder(&geometry_section, &position_section, colour_section,
                                       colour_attribute, derived_normal_attribute);
  encoder.SetPointCloud(pc);
  return encoder.Encode(options, out);
}

// Positions and, where usable, normals of the input, and the codec options.
struct EncoderInput {
  hf::PointList points;   // distinct positions (hfcore/geometry/unique_points.h)
  hf::PointList normals;  // empty if the input has none (or unusable ones)
  std::vector<uint32_t> input_index;  // index in the input of each of `points`
  size_t input_points = 0;            // all of them, duplicates included
  hf::CodecOptions codec;
  // The reference surface (input faces) for QualityMetric::kPoints; null without faces. Held
  // by pointer so that codec.geometry.reference_mesh stays valid when this struct moves.
  std::shared_ptr<const hf::TriangleMeshDistance> mesh;
  EncodeProgressTracker *progress = nullptr;  // options.progress, fed by the encode; not owned
  // Colours coded on the grid (ColourCodec::kHeightField and an input with colours): the
  // input's attribute, its R'G'B' per distinct point, and the bytes the geometry's cuts leave
  // for the colour section (the split, ChooseColourBytes, settles it in the last cut).
  int colour_attribute = -1;
  hf::PointList colours;
  double colour_reserve_bytes = 0;
  // The report's figures the encode does not need are measured (measure_all_errors and a
  // report to carry them).
  bool all_errors = true;
};

// The faces of `options.reference_surface`, else of `options.reference_mesh`, else of `input`
// if it is a mesh, as a distance structure; null if there are none or the metric does not use
// them.
draco::StatusOr<std::shared_ptr<const hf::TriangleMeshDistance>> ReferenceMesh(
    const draco::PointCloud &input, const HeightFieldEncoderOptions &options,
    double *open_border_fraction) {
  *open_border_fraction = 0.0;
  std::shared_ptr<const hf::TriangleMeshDistance> none;
  if (options.quality_metric != HeightFieldEncoderOptions::QualityMetric::kPoints) return none;
  std::shared_ptr<const ReferenceSurface> surface = options.reference_surface;
  if (surface == nullptr) {
    const draco::Mesh *mesh = options.reference_mesh;
    if (mesh == nullptr) mesh = dynamic_cast<const draco::Mesh *>(&input);
    if (mesh == nullptr || mesh->num_faces() == 0) return none;
    DRACO_ASSIGN_OR_RETURN(surface, MakeReferenceSurface(*mesh, options.threads));
  }
  *open_border_fraction = surface->open_border_fraction;
  return surface->distance;
}

draco::StatusOr<EncoderInput> PrepareInput(const draco::PointCloud &input,
                                           const HeightFieldEncoderOptions &options) {
  DRACO_RETURN_IF_ERROR(ValidateOptions(options));
  if (input.num_points() == 0) return InvalidParameter("the point cloud is empty");
  EncoderInput in;
  DRACO_ASSIGN_OR_RETURN(in.points, ExtractPositions(input));
  in.normals = ExtractVec3Attribute(input, draco::GeometryAttribute::NORMAL);
  for (const hf::Vec3 &n : in.normals) {
    if (!n.allFinite() || n.squaredNorm() == 0) {
      in.normals.clear();
      break;
    }
  }
  for (const hf::Vec3 &p : in.points)
    if (!p.allFinite()) return InvalidParameter("the point cloud has non-finite coordinates");
  // Exact duplicates go (the first of each stays): they break the neighbour-based estimates.
  in.input_points = in.points.size();
  in.input_index = hf::UniquePointIndices(in.points);
  if (in.input_index.size() < in.points.size()) {
    if (in.input_index.size() == 1)
      return InvalidParameter("all " + std::to_string(in.input_points) +
                              " points are at the same position: there is no surface to code");
    in.points = hf::SelectPoints(in.points, in.input_index);
    if (!in.normals.empty()) in.normals = hf::SelectPoints(in.normals, in.input_index);
  }
  if (options.colour_codec == HeightFieldEncoderOptions::ColourCodec::kHeightField) {
    // RGB only: an alpha channel stays with Draco's coder, which keeps it.
    in.colour_attribute = ColourAttributeId(input);
    if (in.colour_attribute >= 0 && input.attribute(in.colour_attribute)->num_components() != 3)
      in.colour_attribute = -1;
    if (in.colour_attribute >= 0) {
      in.colours = ExtractColours(input);
      for (const hf::Vec3 &c : in.colours)
        if (!c.allFinite()) return InvalidParameter("the point cloud has non-finite colours");
      if (in.input_index.size() < in.input_points)
        in.colours = hf::SelectPoints(in.colours, in.input_index);
    }
  }
  in.codec = ToCodecOptions(options);
  double open_borders = 0.0;
  DRACO_ASSIGN_OR_RETURN(in.mesh, ReferenceMesh(input, options, &open_borders));
  // Heights on the mesh pay from 1.5 bits per point. Below, the coding error exceeds the
  // mesh's detail under the MLS kernel, and the rougher heights only cost wavelet bits: igea
  // at 1 bpp, e_mesh_sym 1.195 on the mesh against 1.160 on the MLS surface; at 1.5 bpp they
  // are even (0.818 / 0.815; dragon 1.674 / 1.695). The mesh still serves the measurements.
  const bool rate_target = options.target_psnr <= 0 && !options.all_bitplanes;
  if (!(rate_target && TargetBitsPerPoint(options, in.input_points) < 1.5))
    in.codec.geometry.reference_mesh = in.mesh.get();
  // -trim_borders auto: on where the faces show open borders (at least 0.1 % of the edges, as
  // bunny's holes: 0.2 %); on closed surfaces the trim finds no border to stop at but still
  // cuts at thin parts (dragon at 3 bpp: e_mesh_sym 0.55 -> 2.3), so it stays off there.
  // Without faces there is no telling: on, for the scans with holes and edges it is for.
  if (options.trim_borders < 0)
    in.codec.geometry.parameterization.trim_support = in.mesh == nullptr || open_borders >= 1e-3;
  // Precompensation against a mesh: the points then sit off the faces by up to half a cell,
  // but the decoded points' MLS surface passes closer to the vertices, which e_mesh_sym's
  // reverse term measures; the max of the two falls (dragon at 1/2/3 bpp: 3.61/0.96/0.66 ->
  // 3.62/0.99/0.59, igea 1.18/0.84/0.60 -> 1.20/0.72/0.55, bunny 8 bpp 1.49 -> 1.46). Without
  // faces the points figure measures the points themselves against the MLS surface: off.
  if (options.precompensation_iterations < 0 &&
      options.quality_metric == HeightFieldEncoderOptions::QualityMetric::kPoints)
    in.codec.precompensation_iterations = in.mesh != nullptr ? 1 : 0;
  if (options.log) {
    in.codec.geometry.on_stage = [log = options.log](const hf::StageTiming &t) {
      char line[128];
      std::snprintf(line, sizeof(line), "  %-18s %8.2f s", t.stage.c_str(), t.seconds);
      log(line);
    };
  }
  return in;
}

}  // namespace

draco::StatusOr<ResampledHeightFields> ResampleHeightFields(
    const draco::PointCloud &input, const HeightFieldEncoderOptions &options) {
  DRACO_ASSIGN_OR_RETURN(EncoderInput in, PrepareInput(input, options));
  auto prepared_or = hf::PrepareHeightField(in.points, in.normals.empty() ? nullptr : &in.normals,
                                            in.codec);
  if (!prepared_or.ok()) return ToDracoStatus(prepared_or.status());
  const hf::PreparedHeightField &prepared = prepared_or.value();
  std::vector<uint32_t> patch_of_point;
  const hf::PointList points = hf::ReconstructPoints(prepared.patches, &patch_of_point);

  ResampledHeightFields out;
  out.points = std::make_unique<draco::PointCloud>();
  draco::PointCloud *pc = out.points.get();
  pc->set_num_points(static_cast<draco::PointIndex::ValueType>(points.size()));
  draco::GeometryAttribute position, colour;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
  colour.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, true, 3, 0);
  draco::PointAttribute *pos = pc->attribute(pc->AddAttribute(position, true, points.size()));
  draco::PointAttribute *col = pc->attribute(pc->AddAttribute(colour, true, points.size()));
  for (size_t i = 0; i < points.size(); ++i) {
    const float xyz[3] = {static_cast<float>(points[i].x()), static_cast<float>(points[i].y()),
                          static_cast<float>(points[i].z())};
    pos->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), xyz);
    const std::array<uint8_t, 3> rgb = hf::PatchColour(patch_of_point[i]);
    col->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), rgb.data());
  }
  char line[160];
  std::snprintf(line, sizeof(line), "%6s %10s %13s %10s %9s\n", "patch", "points", "grid",
                "masked", "cone(deg)");
  out.patch_table = line;
  const auto &patches = prepared.patches.patches;
  for (size_t i = 0; i < patches.size(); ++i) {
    const hf::Patch &p = patches[i];
    const std::string grid = std::to_string(p.frame.width) + "x" + std::to_string(p.frame.height);
    std::snprintf(line, sizeof(line), "%6zu %10u %13s %10zu %9.1f\n", i, p.source_points,
                  grid.c_str(), p.MaskedCount(), p.cone_angle_degrees);
    out.patch_table += line;
  }
  std::snprintf(line, sizeof(line), "%6s %10zu %13s %10zu\n", "total", prepared.input_points, "",
                prepared.resampled_points);
  out.patch_table += line;
  out.geometry_report = hf::FormatReport(prepared.geometry_report);
  return out;
}

namespace {

struct QualitySearchResult {
  hf::PositionSection section;
  hf::PointList points;
};

// Both quality figures of a decoded candidate, on subsamples (docs/metrics.md): the paper's
// E_rms (MLS surface against MLS surface) and the points figure (the decoded points against
// the reference mesh, or against the input's MLS surface without one). The reverse term is
// d(S, S^) of surface samples, except against a mesh: the vertices themselves (e_mesh_sym).
struct QualityFigures {
  double mls = 0, points = 0;
};

class QualityMeter {
 public:
  // `surface` (optional): the original's MLS surface made already (the encoder's analysis),
  // used if it was made with the metric's options, instead of a second one (dragon: 16 MB).
  QualityMeter(const hf::PointList &original, const hf::TriangleMeshDistance *mesh, int threads,
               const hf::MlsSurface *surface = nullptr)
      : mls_(hf::MetricsOptions().mls), mesh_(mesh), threads_(threads) {
    if (surface != nullptr && &surface->points() == &original &&
        hf::SameMlsSurface(surface->options(), mls_)) {
      original_ = surface;
    } else {
      own_original_ = std::make_unique<hf::MlsSurface>(original, mls_);
      original_ = own_original_.get();
    }
  }
  // Only the figures asked for are measured (the others are left -1): each is two surface
  // distances on the subsamples, most of an encode's time (bunny at 2 bpp: two thirds with
  // both figures for every grid candidate).
  QualityFigures Measure(const hf::PointList &decoded, bool want_mls = true,
                         bool want_points = true) const {
    QualityFigures f{-1.0, -1.0};
    if (!want_mls && !want_points) return f;
    // The decoded points' distance to the mesh needs no surface of them: measured beside the
    // surface's making, whose k-d tree is built on one thread.
    const bool mesh_points = want_points && mesh_ != nullptr;
    double forward_mesh = 0;
    std::unique_ptr<hf::MlsSurface> decoded_surface_made;
    hf::RunSideBySide(
        threads_,
        [&] {
          if (mesh_points)
            forward_mesh = hf::MeasurePointsToMesh(*mesh_, decoded, threads_, nullptr, kSamples).rms;
        },
        [&] { decoded_surface_made = std::make_unique<hf::MlsSurface>(decoded, mls_); });
    const hf::MlsSurface &decoded_surface = *decoded_surface_made;
    double reverse = -1;  // d(S, S^) of the original's surface samples, shared
    if (want_mls || (want_points && mesh_ == nullptr))
      reverse = hf::RmsSampleDistance(OriginalSamples(hf::MlsSampling::kSurfaceSamples),
                                      decoded_surface, threads_);
    if (want_mls) {
      const double forward_mls = hf::RmsSurfaceDistance(
          decoded_surface, *original_, hf::MlsSampling::kSurfaceSamples, threads_, nullptr,
          kSamples);
      f.mls = std::max(forward_mls, reverse);
    }
    if (!want_points) return f;
    if (mesh_ == nullptr) {
      const double forward_points = hf::RmsSurfaceDistance(
          decoded_surface, *original_, hf::MlsSampling::kRawPoints, threads_, nullptr, kSamples);
      f.points = std::max(forward_points, reverse);
      return f;
    }
    // e_mesh_sym: the vertices lie on the mesh, so they are measured themselves.
    const double reverse_vertices =
        hf::RmsSampleDistance(OriginalSamples(hf::MlsSampling::kRawPoints), decoded_surface,
                              threads_);
    f.points = std::max(forward_mesh, reverse_vertices);
    return f;
  }

 private:
  static constexpr size_t kSamples = 40000;  // per direction; an estimate of the full count
  // Without a mesh, the original's side: far more, as its error is heavy-tailed where no
  // surface fits (airborne LiDAR's vegetation: 1 % of the samples carry 84 % of it at 8 bpp),
  // so that a subsample ranks the trials' cuts differently from the full count (autzen_lidar,
  // all 110,000 samples: E_rms 1.062 where 40,000 said 1.024).
  static constexpr size_t kReverseSamples = size_t{1} << 17;
  hf::MlsOptions mls_;
  std::unique_ptr<hf::MlsSurface> own_original_;
  const hf::MlsSurface *original_ = nullptr;
  const hf::TriangleMeshDistance *mesh_;
  int threads_;
  // The original's side of each distance is the same for every candidate: sampled once, when
  // first needed.
  const hf::SurfaceSampleSet &OriginalSamples(hf::MlsSampling sampling) const {
    const int k = sampling == hf::MlsSampling::kSurfaceSamples ? 0 : 1;
    std::call_once(sampled_[k], [&] {
      samples_[k] = hf::SampleSurface(*original_, sampling, threads_,
                                      mesh_ == nullptr ? kReverseSamples : kSamples);
    });
    return samples_[k];
  }
  mutable std::once_flag sampled_[2];
  mutable hf::SurfaceSampleSet samples_[2];
};

// -psnr: the quality target is measured (not modelled) in the chosen metric: candidates cut
// for a mean squared height error m are decoded and scored on a subsample, and m is adjusted
// by a secant step in log-log space. The smallest candidate that meets the target wins; if
// none does, the best one found is kept (target_met = false).
draco::StatusOr<QualitySearchResult> SearchForQuality(const hf::PreparedHeightField &prepared,
                                                      const hf::PointList &original,
                                                      const hf::TriangleMeshDistance *mesh,
                                                      hf::GeometrySection *geometry,
                                                      const HeightFieldEncoderOptions &options,
                                                      bool all_errors,
                                                      HeightFieldEncodeReport *report) {
  constexpr int kMaxEvaluations = 7;
  const double diagonal = prepared.bbox_diagonal;
  const double unit = 1e-4 * diagonal;
  const double e_target = diagonal / std::pow(10.0, options.target_psnr / 20.0);
  const bool points_metric =
      options.quality_metric == HeightFieldEncoderOptions::QualityMetric::kPoints;
  const QualityMeter meter(original, mesh, options.threads);

  struct Candidate {
    double mse = 0, e = 0;
    size_t bytes = 0;
  };
  std::vector<Candidate> tried;
  QualitySearchResult best;
  bool have_best = false, best_meets = false;
  double best_e = 0;
  QualityFigures best_figures;
  double mse = e_target * e_target;
  for (int evaluation = 0; evaluation < kMaxEvaluations; ++evaluation) {
    hf::RateTarget target;
    target.kind = hf::RateTarget::Kind::kMeanSquaredError;
    target.value = mse;
    auto section_or = hf::AllocatePositions(prepared, target);
    if (!section_or.ok()) return ToDracoStatus(section_or.status());
    hf::PositionSection section = std::move(section_or).value();
    size_t consumed = 0;
    auto points_or = hf::DecodePositionSection(geometry, section.bytes.data(),
                                               section.bytes.size(), &consumed, nullptr,
                                               options.threads);
    if (!points_or.ok()) return ToDracoStatus(points_or.status());
    // The targeted figure; the other one is measured for the chosen cut only.
    const QualityFigures figures = meter.Measure(points_or.value(), !points_metric, points_metric);
    const double e = points_metric ? figures.points : figures.mls;
    if (options.log) {
      char line[200];
      std::snprintf(line, sizeof(line), "  quality search: %zu bytes -> %s %.3f (target %.3f)",
                    section.bytes.size(), points_metric ? "points" : "E_rms", e / unit,
                    e_target / unit);
      options.log(line);
    }
    tried.push_back({mse, e, section.bytes.size()});
    // 1% margin for the subsample's estimate error.
    const bool meets = e <= 0.99 * e_target;
    const bool better = !have_best || (meets && (!best_meets || section.bytes.size() < best.section.bytes.size())) ||
                        (!meets && !best_meets && e < best_e);
    if (better) {
      best.section = std::move(section);
      best.points = std::move(points_or).value();
      best_e = e;
      best_figures = figures;
      best_meets = meets;
      have_best = true;
    }
    if (meets && e >= 0.96 * e_target) break;  // close enough from below
    // Next m from the last two candidates (E ~ m^slope); 1/2 until two are known.
    double slope = 0.5;
    if (tried.size() >= 2) {
      const Candidate &a = tried[tried.size() - 2], &b = tried.back();
      if (a.mse != b.mse && a.e > 0 && b.e > 0)
        slope = std::log(b.e / a.e) / std::log(b.mse / a.mse);
    }
    if (!(slope > 0.02)) {
      if (!meets) break;  // E no longer falls with m: the resampling floor
      slope = 0.5;
    }
    const double factor = std::exp(std::log(0.975 * e_target / e) / slope);
    mse *= std::max(1.0 / 64, std::min(64.0, factor));
  }
  if (have_best && all_errors) {
    const QualityFigures other = meter.Measure(best.points, points_metric, !points_metric);
    if (points_metric)
      best_figures.mls = other.mls;
    else
      best_figures.points = other.points;
  }
  report->target_met = best_meets;
  report->measured_e_rms_units = std::max(0.0, best_figures.mls) / unit;
  report->measured_points_units = std::max(0.0, best_figures.points) / unit;
  report->points_against_mesh = mesh != nullptr;
  report->psnr_metric_units = best_e / unit;
  return best;
}

// Error of the decoded points near patch borders (within 2 cells of a cell outside the mask)
// and inside, against the reference mesh: where seams and borders would show. `decoded`: the
// patches' points first (ReconstructPoints order), then any others (the layer's), which are
// measured but not counted (a copy without them stood at a grid candidate's peak).
void MeasureBorderError(const hf::PatchSet &patches, const hf::PointList &decoded,
                        const hf::TriangleMeshDistance &mesh, int threads, double unit,
                        HeightFieldEncodeReport *rep) {
  std::vector<uint8_t> near_border;
  near_border.reserve(decoded.size());
  for (const hf::Patch &p : patches.patches) {
    const int w = p.frame.width, h = p.frame.height;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        if (!p.mask[p.frame.CellIndex(i, j)]) continue;
        bool border = false;
        for (int dj = -2; dj <= 2 && !border; ++dj)
          for (int di = -2; di <= 2 && !border; ++di) {
            const int a = i + di, b = j + dj;
            border = a < 0 || b < 0 || a >= w || b >= h || !p.mask[p.frame.CellIndex(a, b)];
          }
        near_border.push_back(border);
      }
    }
  }
  if (near_border.size() > decoded.size()) return;
  std::vector<double> distance;
  hf::MeasurePointsToMesh(mesh, decoded, threads, &distance);
  double sum[2] = {0, 0};
  size_t count[2] = {0, 0};
  for (size_t k = 0; k < near_border.size(); ++k) {
    sum[near_border[k]] += distance[k] * distance[k];
    ++count[near_border[k]];
  }
  rep->border_points = count[1];
  rep->border_rms_units = count[1] ? std::sqrt(sum[1] / count[1]) / unit : 0.0;
  rep->interior_rms_units = count[0] ? std::sqrt(sum[0] / count[0]) / unit : 0.0;
}

// Grid density and frame precision go together: on a grid sparser than a cell per input point
// the bits are few and the frames are coded coarser (26 bits each fewer: 10-bit origins, 9-bit
// quaternion components, cell sizes within 3 %). The resampling runs on the coarse frame, so
// its tilt and offset only move the heights, which the wavelet's lowest band takes (dragon at
// 0.5 bpp: e_mesh_sym 3.85 -> 3.41, at 1 bpp 1.57 -> 1.51); on a cell per point they would
// cost more than they save (bunny at 2 bpp: 2.79 -> 2.82).
// The same holds for the patches: unless a merge cone is asked for, sparse grids merge within
// 85 instead of 75 degrees, which takes 8-14 % of the patches away (dragon at 0.5 bpp: 364 ->
// 336, e_mesh_sym 3.56 -> 3.42; at 1 bpp 1.54 -> 1.49; armadillo_50k at 0.5 bpp 24.0 -> 22.0).
void SetSamplingScale(double scale, const HeightFieldEncoderOptions &options,
                      hf::CodecOptions *codec) {
  codec->geometry.parameterization.sampling_scale = scale;
  const hf::CodecOptions defaults;
  const bool sparse = scale < 1.0;
  codec->origin_bits = sparse ? 10 : defaults.origin_bits;
  codec->rotation_bits = sparse ? 9 : defaults.rotation_bits;
  codec->cell_mantissa_bits = sparse ? 4 : defaults.cell_mantissa_bits;
  if (options.merge_angle_degrees <= 0) {
    const hf::PartitionOptions partition_defaults;
    const double merge = sparse ? 85.0 : partition_defaults.merge_angle_degrees;
    codec->geometry.partition.merge_angle_degrees = merge;
    codec->geometry.partition.max_merge_angle_degrees =
        std::max(partition_defaults.max_merge_angle_degrees, merge);
  }
}

// An alternative cut is better if it meets the target where the other does not, or, both
// meeting it or both missing it, has the smaller error.
bool Improves(bool met, double error, bool other_met, double other_error) {
  return (met && !other_met) || (met == other_met && error < other_error);
}

// One encode at the sampling scale of `in.codec`; `decoded_points` receives the positions the
// decoder will produce.
// How EncodeWithInput runs: the grid search encodes its candidates without the trials (small
// patches to the layer, finer layer cells, wavelet levels per patch) and keeps the prepared
// field of each, then runs them once, on the chosen density's.
// The colours of the decoded points, ready to code on the grid, and what they cost before
// any coding: the resampled colours against the input's (MPEG's colour error, both ways,
// the worse, (6 Y + Cb + Cr) / 8 weighted, on up to 2^16 points per direction).
struct GridColours {
  hf::PreparedColours prepared;
  double resampling_mse = 0;
  size_t points = 0;
};

draco::StatusOr<GridColours> PrepareGridColours(const EncoderInput &in,
                                                const hf::GeometrySection &geometry,
                                                const hf::PointList &grid,
                                                const hf::PointList &layer, int threads) {
  hf::PointList targets = grid;
  targets.insert(targets.end(), layer.begin(), layer.end());
  GridColours out;
  out.points = targets.size();
  if (targets.empty()) return out;
  // The nearest-point means, not a Gaussian of the k nearest (ResampleColours): autzen_trim at
  // 5 bpp, Y-PSNR 36.77 against 34.69 dB (the Gaussian blurs the colours the metric compares
  // point by point).
  auto ycbcr_or = hf::ResampleColoursByNearest(in.points, in.colours, targets, threads);
  if (!ycbcr_or.ok()) return ToDracoStatus(ycbcr_or.status());
  const hf::PointList &ycbcr = ycbcr_or.value();
  const hf::PointList grid_ycbcr(ycbcr.begin(), ycbcr.begin() + static_cast<std::ptrdiff_t>(grid.size()));
  const hf::PointList layer_ycbcr(ycbcr.begin() + static_cast<std::ptrdiff_t>(grid.size()),
                                  ycbcr.end());
  auto prepared_or = hf::PrepareColours(geometry.patches, geometry.layouts, grid_ycbcr, layer_ycbcr,
                                        geometry.mask_bytes, threads);
  if (!prepared_or.ok()) return ToDracoStatus(prepared_or.status());
  out.prepared = std::move(prepared_or).value();
  auto weighted = [](const hf::Vec3 &a, const hf::Vec3 &b) {
    double sum = 0;
    for (int c = 0; c < 3; ++c) sum += hf::kColourChannelWeights[c] * (a[c] - b[c]) * (a[c] - b[c]);
    return sum;
  };
  constexpr size_t kSamples = 1 << 16;
  auto direction = [&](const hf::PointList &from, const hf::PointList &to,
                       const std::function<hf::Vec3(size_t)> &from_colour,
                       const std::function<hf::Vec3(size_t)> &to_colour) {
    const hf::KdTree3 tree(to);
    const size_t stride = std::max<size_t>(1, from.size() / kSamples);
    double sum = 0;
    size_t count = 0;
    for (size_t i = 0; i < from.size(); i += stride, ++count)
      sum += weighted(from_colour(i), to_colour(tree.Nearest(from[i]).index));
    return count ? sum / static_cast<double>(count) : 0.0;
  };
  auto input_colour = [&](size_t i) { return hf::Bt709YCbCr(in.colours[i]); };
  auto cell_colour = [&](size_t i) { return ycbcr[i]; };
  out.resampling_mse = std::max(direction(in.points, targets, input_colour, cell_colour),
                                direction(targets, in.points, cell_colour, input_colour));
  return out;
}

// Bytes for the colour section, with the geometry's wavelets taking the rest of what
// `shared_bytes` (both together) gives: the split that maximises geometry PSNR + weight x
// colour PSNR, i.e. minimises log D_g + weight log D_c. Each error is what the file measured
// or estimated for the resampled points (not made smaller by any rate) plus the coding error
// at the split, read off the rate-distortion points of both embedded streams; docs/colour.md.
double ChooseColourBytes(const hf::PreparedHeightField &geometry, double geometry_mse,
                         double geometry_bytes_now, const GridColours &colours,
                         double shared_bytes, double weight) {
  std::vector<hf::PatchRateDistortion> curves(geometry.encodings.size());
  for (size_t i = 0; i < curves.size(); ++i)
    for (const hf::TarpTruncationPoint &p : geometry.encodings[i].points)
      curves[i].points.push_back(hf::RatePoint{p.passes ? p.bytes : 0, p.distortion});
  const double grid_points = std::max<double>(1.0, static_cast<double>(geometry.resampled_points));
  auto geometry_coding = [&](double bytes) {
    auto a = hf::AllocateForRate(curves, 8.0 * std::max(0.0, bytes));
    return a.ok() ? a.value().total_distortion / grid_points : 0.0;
  };
  const double colour_points = std::max<double>(1.0, static_cast<double>(colours.points));
  // What the measured error holds beyond the coding: at least a tenth of it (the two are
  // not exactly additive).
  const double geometry_floor =
      std::max(0.1 * geometry_mse, geometry_mse - geometry_coding(geometry_bytes_now));
  const double colour_floor = std::max(colours.resampling_mse, 1e-3);
  // The layer's colours and the header cost about this much whatever the planes get.
  const double colour_fixed = 4.0 + 0.25 * static_cast<double>(colours.prepared.encodings.size()) +
                              0.5 * static_cast<double>(colours.prepared.layer_ycbcr.size());
  constexpr int kSteps = 96;
  double best_bytes = 0, best_cost = INFINITY;
  for (int k = 0; k <= kSteps; ++k) {
    const double colour_bytes = shared_bytes * 0.8 * k / kSteps;
    const double planes = std::max(0.0, colour_bytes - colour_fixed);
    const double dg = geometry_floor + geometry_coding(shared_bytes - colour_bytes);
    const double dc =
        colour_floor + hf::ColourPlanesDistortion(colours.prepared, planes) / colour_points;
    const double cost = std::log(dg) + weight * std::log(dc);
    if (cost < best_cost) {
      best_cost = cost;
      best_bytes = colour_bytes;
    }
  }
  return best_bytes;
}

// What a pass learnt of a prepared field that another pass over the same field can use: the
// input points its patches leave uncovered, and its cuts (position budget -> section).
struct FieldMemo {
  bool have_uncovered = false;
  hf::UncoveredPoints uncovered;
  std::vector<std::pair<double, hf::PositionSection>> cuts;
  // The grid search's figure of the decoded points it measured (-1: none), with their count
  // and digest: a later pass that measures the same points (the finalist's cut before its
  // trials) takes the figure instead of measuring again.
  double measured_points = -1, measured_mls = -1;
  size_t measured_count = 0;
  uint64_t measured_digest = 0;
};

// FNV-1a of the coordinates' bytes: which decoded points a figure was measured on.
uint64_t PointsDigest(const hf::PointList &points) {
  uint64_t h = 14695981039346656037ull;
  for (const hf::Vec3 &p : points) {
    for (int k = 0; k < 3; ++k) {
      uint64_t bits;
      const double c = p[k];
      std::memcpy(&bits, &c, sizeof(bits));
      for (int b = 0; b < 8; ++b) {
        h ^= (bits >> (8 * b)) & 0xff;
        h *= 1099511628211ull;
      }
    }
  }
  return h;
}

// How much of the grid search and the trials an encode runs, by Draco's compression level
// (-cl: less is faster). From 7 (the default) all of it; 4 to 6 the trials on the chosen
// density only, not on a runner-up within 5 %; 1 to 3 no trials; 0 no search either (the
// ladder's first step is the grid). Measured in the README's effort table.
struct SearchEffort {
  bool walk = true, trials = true, runner_up = true;
};

SearchEffort SearchEffortOf(int compression_level) {
  SearchEffort e;  // runner_up implies trials
  e.runner_up = compression_level >= 7;
  e.trials = compression_level >= 4;
  e.walk = compression_level >= 1;
  return e;
}

struct EncodePass {
  const hf::PreparedHeightField *prepared = nullptr;  // made here if null
  bool trials = true;
  // Colours coded on the grid (in.colour_attribute >= 0) in this pass; else only their
  // reserve is left free (the grid search's candidates).
  bool colours = true;
  std::unique_ptr<hf::PreparedHeightField> *prepared_out = nullptr;  // the one made here
  // What the pass that made `prepared` learnt of it, and where to keep what this pass learns
  // of the field made here.
  const FieldMemo *memo = nullptr;
  FieldMemo *memo_out = nullptr;
  // The report's error near patch borders against the mesh (a grid candidate's report
  // serves the search only).
  bool border_error = true;
};

draco::Status EncodeWithInput(const draco::PointCloud &input, const EncoderInput &in,
                              const HeightFieldEncoderOptions &options, draco::EncoderBuffer *out,
                              HeightFieldEncodeReport *report, hf::PointList *decoded_out,
                              const QualityMeter *meter, const EncodePass &pass = EncodePass()) {
  const bool points_metric =
      options.quality_metric == HeightFieldEncoderOptions::QualityMetric::kPoints;
  HeightFieldEncodeReport &rep = *report;
  rep = HeightFieldEncodeReport();
  const hf::PointList &points = in.points;
  std::unique_ptr<hf::PreparedHeightField> own_full;
  if (pass.prepared == nullptr) {
    auto prepared_or = hf::PrepareHeightField(points, in.normals.empty() ? nullptr : &in.normals,
                                              in.codec);
    if (!prepared_or.ok()) return ToDracoStatus(prepared_or.status());
    own_full = std::make_unique<hf::PreparedHeightField>(std::move(prepared_or).value());
    if (in.progress) in.progress->StageDone("coding");
    if (options.log) {
      char line[160];
      std::snprintf(line, sizeof(line), "  %-18s %8.2f s\n  %-18s %8.2f s\n  %-18s %8.2f s",
                    "masks", own_full->mask_seconds, "wavelet (cpu)", own_full->wavelet_seconds,
                    "tarp (cpu)", own_full->tarp_seconds);
      options.log(line);
    }
  }
  const hf::PreparedHeightField &full = own_full ? *own_full : *pass.prepared;
  const double n_in = static_cast<double>(in.input_points);  // bits per *input* point
  const double diagonal = full.bbox_diagonal;
  const bool lossless = options.all_bitplanes;
  const bool quality_target = options.target_psnr > 0;

  // The patches coded: all of `full`, or fewer (DropPatches). The encoder decodes its own
  // geometry section, so that the positions it reports (and maps attributes onto) are
  // exactly the decoder's.
  const hf::PreparedHeightField *prepared = &full;
  hf::PreparedHeightField reduced[2];  // patch sets with small patches dropped (trials)
  hf::PreparedHeightField leveled;  // `prepared` with wavelet levels chosen per patch
  hf::GeometrySection geometry;
  std::vector<uint32_t> patch_of_point;
  hf::PointList resampled;
  size_t consumed = 0;
  // The uncovered points depend on the patches only: found once per patch set, when it comes
  // into use, before a cut decodes the points beside the surface they are found on (dragon at
  // 2 bpp: that was a grid candidate's peak).
  struct UncoveredMemo {
    const hf::PreparedHeightField *prepared;
    hf::UncoveredPoints uncovered;
  };
  std::vector<UncoveredMemo> uncovered_memos;  // of the fields in use (each assigned once)
  if (pass.prepared != nullptr && pass.memo != nullptr && pass.memo->have_uncovered)
    uncovered_memos.push_back({pass.prepared, pass.memo->uncovered});
  // The trials' patch sets without small patches: `full`'s patches but those flagged (the set
  // in `dropped_from_full[k].first`).
  std::vector<std::pair<const hf::PreparedHeightField *, std::vector<uint8_t>>> dropped_from_full;
  // Small patches (up to this many source points) may go to the point layer in the trials.
  constexpr uint32_t kMaxDroppedPatchPoints = 256;
  auto uncovered_of = [&](const hf::PreparedHeightField *p)
      -> draco::StatusOr<const hf::UncoveredPoints *> {
    for (const UncoveredMemo &m : uncovered_memos)
      if (m.prepared == p) return &m.uncovered;
    // A set without some of full's small patches: only the input points nearest to those
    // are searched again (of dragon's 437,645 at 2 bpp, a few thousand).
    if (p != &full)
      for (const auto &[set, drop] : dropped_from_full) {
        if (set != p) continue;
        const hf::UncoveredPoints *all = nullptr;
        for (const UncoveredMemo &m : uncovered_memos)
          if (m.prepared == &full) all = &m.uncovered;
        if (all == nullptr) break;
        auto found_or = hf::FindUncoveredPointsWithout(points, full.patches, *all, drop,
                                                       p->patches, resampled, patch_of_point,
                                                       options.threads);
        if (!found_or.ok()) return ToDracoStatus(found_or.status());
        uncovered_memos.push_back({p, std::move(found_or).value()});
        return &uncovered_memos.back().uncovered;
      }
    uncovered_memos.push_back(
        {p, hf::FindUncoveredPoints(points, p->patches, resampled, patch_of_point, options.threads,
                                    p == &full ? kMaxDroppedPatchPoints : 0)});
    return &uncovered_memos.back().uncovered;
  };
  auto use_patches = [&](const hf::PreparedHeightField *p) -> draco::Status {
    prepared = p;
    auto geometry_or = hf::ParseGeometrySection(p->geometry_section.data(),
                                                p->geometry_section.size(), &consumed,
                                                options.threads);
    if (!geometry_or.ok()) return ToDracoStatus(geometry_or.status());
    geometry = std::move(geometry_or).value();
    resampled = hf::ReconstructPoints(p->patches, &patch_of_point);
    return uncovered_of(p).status();
  };
  DRACO_RETURN_IF_ERROR(use_patches(&full));

  hf::PointLayerChoice no_layer;
  {
    auto empty_layer = hf::EncodePointLayer(full.stream, {}, 0);
    if (!empty_layer.ok()) return ToDracoStatus(empty_layer.status());
    no_layer.section = std::move(empty_layer).value();
  }
  hf::PointLayerChoice layer = no_layer;
  const bool grid_colours = in.colour_attribute >= 0;
  const bool derived_normals =
      options.normals == HeightFieldEncoderOptions::NormalsMode::kDerived;
  // Input attributes the decoded cloud does not carry from the nearest input point: colours
  // coded on the grid, normals the decoder derives.
  std::vector<int> not_carried;
  if (grid_colours) not_carried.push_back(in.colour_attribute);
  for (int a = 0; derived_normals && a < input.num_attributes(); ++a)
    if (input.attribute(a)->attribute_type() == draco::GeometryAttribute::NORMAL)
      not_carried.push_back(a);
  double colour_reserve = grid_colours ? in.colour_reserve_bytes : 0.0;
  // The colour coder's (or derived normals') type byte and attribute descriptor.
  constexpr double kColourDescriptorBytes = 8;
  std::unique_ptr<draco::PointCloud> decoded_cloud;
  draco::EncoderOptions draco_options = draco::EncoderOptions::CreateDefaultOptions();
  std::vector<uint8_t> geometry_bytes;
  hf::PositionSection section;
  hf::PointList decoded_points;
  bool searched = false;
  double position_budget = 0;  // bytes the last rate cut had for the position section
  // One cut of the wavelet streams for the patches and layer in use, in what the rest of the
  // file leaves of the budget. A quality target is searched once (on all patches); the
  // layer only adds points the patches miss.
  struct AllocationMemo {
    const hf::PreparedHeightField *prepared;
    double budget;
    hf::PositionSection section;
  };
  std::vector<AllocationMemo> allocations;  // of the fields in use (each assigned once)
  if (pass.prepared != nullptr && pass.memo != nullptr)
    for (const auto &[budget, section] : pass.memo->cuts)
      allocations.push_back({pass.prepared, budget, section});
  // A field slot about to be assigned again: what was remembered of it is forgotten.
  auto forget = [&](const hf::PreparedHeightField *slot) {
    allocations.erase(std::remove_if(allocations.begin(), allocations.end(),
                                     [&](const AllocationMemo &m) { return m.prepared == slot; }),
                      allocations.end());
    uncovered_memos.erase(
        std::remove_if(uncovered_memos.begin(), uncovered_memos.end(),
                       [&](const UncoveredMemo &m) { return m.prepared == slot; }),
        uncovered_memos.end());
  };
  auto cut = [&]() -> draco::Status {
    // The last cut's points go first (a quality target keeps the ones its search found): not
    // beside the output cloud, the allocation's coder state (the peak of a grid-search
    // candidate, dragon at 2 bpp) or the new points.
    if (!quality_target) hf::PointList().swap(decoded_points);
    geometry_bytes = prepared->geometry_section;
    geometry_bytes.insert(geometry_bytes.end(), layer.section.begin(), layer.section.end());
    decoded_cloud = std::make_unique<draco::PointCloud>();
    DRACO_RETURN_IF_ERROR(BuildOutputCloud(input, points, in.input_index, resampled,
                                           layer.decoded, options.threads, decoded_cloud.get(),
                                           not_carried));
    draco_options = MakeDracoOptions(options, *decoded_cloud);
    // Everything but the wavelet data: measure it with an empty position section.
    auto empty_or = hf::AssemblePositionSection(
        *prepared, std::vector<size_t>(prepared->encodings.size(), 0));
    if (!empty_or.ok()) return ToDracoStatus(empty_or.status());
    const hf::PositionSection &empty = empty_or.value();
    DRACO_RETURN_IF_ERROR(
        EncodeContainer(*decoded_cloud, draco_options, geometry_bytes, empty.bytes, out));
    // The colour section, coded last, gets its reserve (and its descriptor a few bytes).
    const double overhead_bytes = static_cast<double>(out->size() - empty.bytes.size()) +
                                  (grid_colours ? colour_reserve + kColourDescriptorBytes : 0.0) +
                                  (derived_normals ? kColourDescriptorBytes : 0.0);
    if (quality_target) {
      if (!searched) {
        DRACO_ASSIGN_OR_RETURN(QualitySearchResult found,
                               SearchForQuality(*prepared, points, in.mesh.get(), &geometry,
                                                options, in.all_errors, &rep));
        section = std::move(found.section);
        decoded_points = std::move(found.points);
        searched = true;
      }
      return draco::OkStatus();
    }
    hf::RateTarget target;
    if (lossless) {
      target.kind = hf::RateTarget::Kind::kLossless;
    } else {
      const double file_bytes = options.target_bytes > 0
                                    ? static_cast<double>(options.target_bytes)
                                    : options.bits_per_point * n_in / 8.0;
      rep.target_bits_per_point = 8.0 * file_bytes / n_in;
      target.kind = hf::RateTarget::Kind::kSectionBytes;
      target.value = std::floor(std::max(0.0, file_bytes - overhead_bytes));
      position_budget = target.value;
    }
    // The trials return to cuts made before (the patches without a layer, in the same
    // budget): their sections are remembered, as the allocation is the cut's costliest part.
    const AllocationMemo *memo = nullptr;
    for (const AllocationMemo &m : allocations) {
      if (m.prepared != prepared) continue;
      if (m.budget == target.value) memo = &m;
      target.overhead_hint = m.section.overhead_bytes;  // the last cut's
    }
    if (memo != nullptr) {
      section = memo->section;
    } else {
      auto section_or = hf::AllocatePositions(*prepared, target);
      if (!section_or.ok()) return ToDracoStatus(section_or.status());
      section = std::move(section_or).value();
      allocations.push_back({prepared, target.value, section});
    }
    // The decoder's points, from the coefficients the section's passes give (the stream's
    // decoding, in order, was a tenth of dragon's encode at 2 bpp).
    auto decoded_or =
        hf::ReconstructPositionSection(*prepared, section, &geometry, &consumed, options.threads);
    if (!decoded_or.ok()) return ToDracoStatus(decoded_or.status());
    decoded_points = std::move(decoded_or).value();
    return draco::OkStatus();
  };
  auto choose_layer = [&](int step_offset) -> draco::StatusOr<hf::PointLayerChoice> {
    // At most half of what the wavelets had: beyond, the price of their bits would rise.
    const size_t max_bytes = lossless || quality_target
                                 ? SIZE_MAX
                                 : static_cast<size_t>(0.5 * position_budget);
    DRACO_ASSIGN_OR_RETURN(const hf::UncoveredPoints *uncovered, uncovered_of(prepared));
    auto layer_or = hf::ChoosePointLayer(prepared->stream, points, *uncovered,
                                         lossless ? 0.0 : section.lambda, max_bytes, step_offset);
    if (!layer_or.ok()) return ToDracoStatus(layer_or.status());
    return std::move(layer_or).value();
  };

  // What a cut produced, to compare two and keep one.
  struct Outcome {
    const hf::PreparedHeightField *prepared = nullptr;
    hf::PointLayerChoice layer;
    hf::PositionSection section;
    hf::PointList decoded_points;
    std::unique_ptr<draco::PointCloud> cloud;
    draco::EncoderOptions draco_options = draco::EncoderOptions::CreateDefaultOptions();
    std::vector<uint8_t> geometry_bytes;
  };
  // Every keep() (the trials) is followed by a cut(), which decodes the points again: they are
  // moved, not copied, out of the way (a copy stood beside the surface that FindUncoveredPoints
  // builds for a trial's patches, at the encoder's peak: 24 bytes per decoded point).
  auto keep = [&]() {
    Outcome o;
    o.prepared = prepared;
    o.layer = layer;
    o.section = section;
    o.decoded_points = std::move(decoded_points);
    decoded_points = hf::PointList();
    o.cloud = std::move(decoded_cloud);
    o.draco_options = draco_options;
    o.geometry_bytes = geometry_bytes;
    return o;
  };
  auto restore = [&](Outcome *o) -> draco::Status {
    DRACO_RETURN_IF_ERROR(use_patches(o->prepared));
    layer = std::move(o->layer);
    section = std::move(o->section);
    decoded_points = std::move(o->decoded_points);
    decoded_cloud = std::move(o->cloud);
    draco_options = o->draco_options;
    geometry_bytes = std::move(o->geometry_bytes);
    return draco::OkStatus();
  };
  // The cut with a layer chosen at its price; without the layer if that misses a target the
  // cut alone met (the layer cost the wavelets more than the price said).
  auto cut_with_layer = [&](int step_offset) -> draco::Status {
    const bool met_alone = section.target_met;
    if (!lossless && !(section.lambda > 0)) return draco::OkStatus();
    DRACO_ASSIGN_OR_RETURN(hf::PointLayerChoice candidate, choose_layer(step_offset));
    if (candidate.decoded.empty()) {
      layer.uncovered = candidate.uncovered;
      return draco::OkStatus();
    }
    const size_t uncovered = candidate.uncovered;
    layer = std::move(candidate);
    DRACO_RETURN_IF_ERROR(cut());
    if (!quality_target && !section.target_met && met_alone) {
      layer = no_layer;
      layer.uncovered = uncovered;
      DRACO_RETURN_IF_ERROR(cut());
    }
    return draco::OkStatus();
  };

  // First the wavelet streams alone: their cut gives the price of a bit (lambda), by which
  // the point layer is chosen (hfcore/point_layer.h); then the streams are cut again in what
  // the layer leaves of the budget.
  DRACO_RETURN_IF_ERROR(cut());
  const double lambda = section.lambda;
  const std::vector<hf::WaveletStreamHeader> first_streams = section.streams;
  DRACO_RETURN_IF_ERROR(cut_with_layer(0));
  // Choices the price of a bit only estimates are measured (the grid search's meter, or
  // one of our own): against a mesh the points figure (e_mesh_sym); else E_rms, surface
  // against surface: without faces the points figure measures decoded points against the
  // input's MLS surface, which input points off any surface (the layer's) miss by their own
  // noise.
  std::unique_ptr<QualityMeter> own_meter;
  // The grid search's figure serves the first measure only (the finalist's first cut): later
  // ones measure other points, and their digest would be made for nothing.
  bool memo_offered = false;
  auto measure = [&]() {
    if (meter == nullptr) {
      own_meter = std::make_unique<QualityMeter>(points, in.mesh.get(), options.threads);
      meter = own_meter.get();
    }
    // The layer's points are appended for the measure and taken off again: a copy of all the
    // decoded points would stand beside the meter's surface of them at the encoder's peak
    // (24 bytes per decoded point).
    const size_t patch_points = decoded_points.size();
    decoded_points.reserve(patch_points + layer.decoded.size());  // exactly, not doubled
    decoded_points.insert(decoded_points.end(), layer.decoded.begin(), layer.decoded.end());
    const bool mesh_points = points_metric && in.mesh != nullptr;
    // The grid search's figure where it measured these very points (the finalist's first cut).
    const double memo_figure = pass.memo == nullptr || memo_offered ? -1
                               : mesh_points ? pass.memo->measured_points
                                             : pass.memo->measured_mls;
    memo_offered = true;
    if (memo_figure >= 0 && pass.memo->measured_count == decoded_points.size() &&
        pass.memo->measured_digest == PointsDigest(decoded_points)) {
      decoded_points.resize(patch_points);
      return memo_figure;
    }
    const QualityFigures f = meter->Measure(decoded_points, !mesh_points, mesh_points);
    decoded_points.resize(patch_points);
    return mesh_points ? f.points : f.mls;
  };
  const char *measure_name = points_metric && in.mesh != nullptr ? "points" : "E_rms";
  double error = -1;  // of the current outcome, once measured
  if (pass.trials && !lossless && !quality_target && lambda > 0) {
    // Patches of a few points that cost more, frame, mask and heights, than their points
    // would in the layer (at its measured bits per point, or a guess) can go. Up to 256
    // points: autzen_lidar at 8 bpp, E_rms 1.15 with 64, 0.96 with 256 (the same with 1024).
    // The price of a bit only estimates what a patch's surface is worth, and the file's error
    // turns on how many go (autzen_lidar at 4 bpp: 2.30 with all, 1.86 with 621 dropped,
    // 1.47 with 815), so the sets are measured: those whose layer cost is below their patch
    // cost (ratio 1); then, if that was better than all patches, those below 1.3 times it,
    // 1.3^2 times, ... while each is better, else below 0.7 times, 0.7^2, ... (autzen_lidar
    // at 1 bpp is best at 1.3^4: E_rms 9.49 with all, 7.50 with 400 dropped).
    constexpr int kMaxDropAttempts = 7;
    const double step = std::ldexp(1.0, hf::LayerStepExponent(lambda, full.stream));
    const double layer_bits_per_point =
        layer.decoded.empty() ? hf::kLayerBitsPerPointGuess : layer.bits_per_point;
    // Layer cost over patch cost per patch (infinite: never dropped).
    std::vector<double> cost_ratio(full.patches.patches.size(), INFINITY);
    for (size_t i = 0; i < cost_ratio.size(); ++i) {
      const hf::Patch &patch = full.patches.patches[i];
      if (patch.source_points > kMaxDroppedPatchPoints) continue;
      double wavelet_bits = 0, distortion = 0;
      for (const hf::TarpTruncationPoint &t : full.encodings[i].points)
        if (static_cast<uint32_t>(t.passes) == first_streams[i].passes) {
          wavelet_bits = t.passes ? 8.0 * static_cast<double>(t.bytes) : 0.0;
          distortion = t.distortion;
          break;
        }
      const double n = std::max<double>(1.0, patch.source_points);
      const double per_point = n / std::max<double>(1.0, static_cast<double>(patch.MaskedCount()));
      const double patch_cost =
          hf::PatchSideBits(full, i) + wavelet_bits + lambda * distortion * per_point;
      const double layer_cost = n * (layer_bits_per_point + lambda * 0.25 * step * step);
      cost_ratio[i] = layer_cost / patch_cost;
    }
    auto drop_set = [&](double threshold, size_t *count) {
      std::vector<uint8_t> drop(cost_ratio.size(), 0);
      *count = 0;
      for (size_t i = 0; i < drop.size(); ++i) {
        drop[i] = cost_ratio[i] < threshold;
        *count += drop[i];
      }
      return drop;
    };
    // Two fields for the sets tried: the best so far and the one being tried.
    hf::PreparedHeightField *best_reduced = nullptr;
    std::vector<uint8_t> tried;  // the last set measured
    double threshold = 1.0, factor = 1.0;  // factor: 1.3 (more go) or 0.7 (fewer), once set
    for (int attempt = 0; attempt < kMaxDropAttempts; ++attempt) {
      if (attempt > 0) threshold *= factor;
      size_t dropped = 0;
      const std::vector<uint8_t> drop = drop_set(threshold, &dropped);
      if (dropped == 0 || dropped == drop.size()) break;
      if (drop == tried) continue;
      tried = drop;
      const bool current_met = section.target_met;
      if (error < 0) error = measure();
      const double current_error = error;
      Outcome current = keep();
      // A kept smaller set waits without its transforms while the next one is tried: else
      // three fields stand at once, and the tried one goes before the kept one is restored
      // (dragon at 2 bpp: the encoder's peak 153,356 -> 147,164 KiB).
      if (best_reduced != nullptr) hf::ReleaseTransforms(best_reduced);
      hf::PreparedHeightField *slot = best_reduced == &reduced[0] ? &reduced[1] : &reduced[0];
      // The slot's earlier field is gone: so are the cuts remembered for it.
      forget(slot);
      auto reduced_or = hf::DropPatches(full, drop);
      if (!reduced_or.ok()) return ToDracoStatus(reduced_or.status());
      *slot = std::move(reduced_or).value();
      dropped_from_full.erase(
          std::remove_if(dropped_from_full.begin(), dropped_from_full.end(),
                         [&](const auto &d) { return d.first == slot; }),
          dropped_from_full.end());
      dropped_from_full.push_back({slot, drop});
      DRACO_RETURN_IF_ERROR(use_patches(slot));
      layer = no_layer;
      DRACO_RETURN_IF_ERROR(cut());
      DRACO_RETURN_IF_ERROR(cut_with_layer(0));
      const double reduced_error = measure();
      const bool better = Improves(section.target_met, reduced_error, current_met, current_error);
      if (attempt == 0) factor = better ? 1.3 : 0.7;
      if (options.log) {
        char line[200];
        std::snprintf(line, sizeof(line),
                      "  point layer: %zu small patches dropped -> %s %.3f units (before %.3f; "
                      "layer %zu of %zu uncovered points): %s",
                      dropped, measure_name, reduced_error / (1e-4 * diagonal),
                      current_error / (1e-4 * diagonal), layer.chosen, layer.uncovered,
                      better ? "dropped" : "kept");
        options.log(line);
      }
      if (better) {
        best_reduced = slot;
        error = reduced_error;
      } else {
        // The set tried goes before the kept one gets its transforms back.
        forget(slot);
        *slot = hf::PreparedHeightField();
        if (best_reduced != nullptr)
          DRACO_RETURN_IF_ERROR(
              ToDracoStatus(hf::RestoreTransforms(best_reduced, options.threads)));
        DRACO_RETURN_IF_ERROR(restore(&current));
        if (attempt > 0) break;
      }
    }
    // The set not kept is freed for the trials below (autzen_lidar at 8 bpp: peak 389 -> 368 MB).
    for (hf::PreparedHeightField &r : reduced) {
      if (&r == prepared) continue;
      forget(&r);
      r = hf::PreparedHeightField();
    }
  }
  if (pass.trials && !lossless && !quality_target && !layer.decoded.empty()) {
    // The layer's cell side, an octave at a time from the price's: finer while that measures
    // better (the MLS kernel's averaging, which the price counts on, weighs less where the
    // layer's points are dense: autzen_lidar at 3 bpp, cells 2 -> 1, E_rms 2.41 -> 2.16),
    // else coarser while that does. Each step is a cut in the same budget, measured.
    if (error < 0) error = measure();
    int offset = 0;
    for (int direction : {-1, 1}) {
      for (int step = 1; step <= 3; ++step) {
        if (direction > 0 && offset != 0) break;  // finer won: no coarser trial
        const bool met = section.target_met;
        Outcome kept = keep();
        DRACO_RETURN_IF_ERROR(use_patches(kept.prepared));
        layer = no_layer;
        DRACO_RETURN_IF_ERROR(cut());
        DRACO_RETURN_IF_ERROR(cut_with_layer(offset + direction));
        // Over the layer's cap the cells grow back (ChoosePointLayer): the same layer again.
        if (layer.section == kept.layer.section) {
          DRACO_RETURN_IF_ERROR(restore(&kept));
          break;
        }
        const double trial_error = layer.decoded.empty() ? INFINITY : measure();
        const bool better = Improves(section.target_met, trial_error, met, error);
        if (options.log) {
          char line[200];
          std::snprintf(line, sizeof(line),
                        "  point layer: cells %.3g -> %s %.3f units, %.3g -> %.3f: %s",
                        std::ldexp(1.0, kept.layer.step_exponent), measure_name,
                        error / (1e-4 * diagonal),
                        layer.decoded.empty() ? 0.0 : std::ldexp(1.0, layer.step_exponent),
                        trial_error / (1e-4 * diagonal),
                        better ? (direction < 0 ? "finer" : "coarser") : "kept");
          options.log(line);
        }
        if (!better) {
          DRACO_RETURN_IF_ERROR(restore(&kept));
          break;
        }
        offset += direction;
        error = trial_error;
      }
    }
  }
  if (pass.trials && !lossless && !quality_target && section.lambda > 0) {
    // Last, with patches and layer settled: wavelet levels per patch at the cut's price of a
    // bit (small grids at low rates code better with fewer: armadillo_50k at 0.5 bpp,
    // e_mesh_sym 20.77 with 4 levels everywhere, 19.90 chosen). Before the small patches are
    // weighed against the layer it would keep patches that are better dropped (autzen_lidar
    // at 8 bpp: E_rms 0.90 -> 1.25). Kept if the cut in the same budget measures better:
    // against a mesh, closer to the resampled heights (their squared error); else by the
    // file's error (below).
    size_t changed = 0;
    auto levels_or = hf::ChooseWaveletLevels(*prepared, section.lambda, options.threads, &changed);
    if (!levels_or.ok()) return ToDracoStatus(levels_or.status());
    auto height_error = [&]() {
      double sum = 0;
      for (size_t i = 0; i < decoded_points.size() && i < resampled.size(); ++i)
        sum += (decoded_points[i] - resampled[i]).squaredNorm();
      return sum;
    };
    if (changed > 0) {
      // Without a mesh the layer's points weigh in, which the heights' error does not see:
      // the file's error decides (autzen_lidar at 8 bpp: E_rms 1.077 per patch, 1.063 kept).
      const bool by_measure = !(points_metric && in.mesh != nullptr);
      if (by_measure && error < 0) error = measure();
      const double all_levels_error = by_measure ? error : height_error();
      const bool met = section.target_met;
      Outcome all_levels = keep();
      leveled = std::move(levels_or).value();
      // The same patches (only their levels differ): the same uncovered points.
      DRACO_ASSIGN_OR_RETURN(const hf::UncoveredPoints *same_uncovered, uncovered_of(prepared));
      hf::UncoveredPoints copy;  // copied before the memos may move; no drops follow
      copy.points = same_uncovered->points;
      uncovered_memos.push_back({&leveled, std::move(copy)});
      DRACO_RETURN_IF_ERROR(use_patches(&leveled));
      DRACO_RETURN_IF_ERROR(cut());
      const double fewer_error = by_measure ? measure() : height_error();
      const bool better = Improves(section.target_met, fewer_error, met, all_levels_error);
      if (options.log) {
        char line[200];
        const double unit = by_measure ? 1e-4 * diagonal : 1.0;
        std::snprintf(line, sizeof(line),
                      "  wavelet levels: %zu of %zu patches with fewer -> %s %.4g%s "
                      "(all %d levels %.4g): %s",
                      changed, leveled.patches.patches.size(),
                      by_measure ? measure_name : "height error", fewer_error / unit,
                      by_measure ? " units" : "", static_cast<int>(leveled.stream.wavelet_levels),
                      all_levels_error / unit, better ? "per patch" : "kept");
        options.log(line);
      }
      if (better) {
        rep.fewer_level_patches = changed;
      } else {
        DRACO_RETURN_IF_ERROR(restore(&all_levels));
      }
    }
  }
  if (in.progress) in.progress->StageDone("trials");
  // Colours on the grid: the decoded points' colours, the split of the bits (the geometry is
  // cut again in its share), the colour section, and the colours the decoder will give.
  hf::ColourSection colour_section;
  std::vector<uint8_t> decoded_rgb;
  const bool code_colours = grid_colours && pass.colours;
  if (code_colours) {
    DRACO_ASSIGN_OR_RETURN(GridColours colours, PrepareGridColours(in, geometry, resampled,
                                                                   layer.decoded, options.threads));
    hf::ColourTarget colour_target;
    if (lossless) {
      colour_target.kind = hf::ColourTarget::Kind::kLossless;
    } else if (quality_target && options.colour_bits_per_point > 0) {
      colour_target.kind = hf::ColourTarget::Kind::kSectionBytes;
      colour_target.value = std::floor(options.colour_bits_per_point * n_in / 8.0);
    } else if (quality_target) {
      // A quality target is the geometry's: colours a tenth (10 dB) below what the
      // resampling costs them, which leaves that visible error unchanged.
      colour_target.kind = hf::ColourTarget::Kind::kMeanSquaredError;
      colour_target.value = std::max(0.25, 0.1 * colours.resampling_mse);
    } else {
      if (options.colour_bits_per_point <= 0) {
        if (error < 0) error = measure();
        const double shared = position_budget + colour_reserve;
        const double chosen = ChooseColourBytes(*prepared, error * error, position_budget, colours,
                                                shared, options.colour_weight);
        if (options.log) {
          char line[200];
          std::snprintf(line, sizeof(line),
                        "  colour share: %.0f bytes of %.0f (reserved %.0f; resampled colours' "
                        "error %.2f)",
                        chosen, shared, colour_reserve, colours.resampling_mse);
          options.log(line);
        }
        if (std::abs(chosen - colour_reserve) > std::max(16.0, 0.002 * shared)) {
          colour_reserve = chosen;
          DRACO_RETURN_IF_ERROR(cut());
        }
      }
      colour_target.kind = hf::ColourTarget::Kind::kSectionBytes;
      colour_target.value = std::floor(colour_reserve);
    }
    // The colours the metric compares are those of the decoded positions, which the coding
    // moves off the resampled ones: made again there (autzen_trim, Y-PSNR at 3 bpp 33.93 ->
    // 34.05 dB, at 5 bpp 38.81 -> 38.96).
    DRACO_ASSIGN_OR_RETURN(colours, PrepareGridColours(in, geometry, decoded_points, layer.decoded,
                                                       options.threads));
    auto colour_or = hf::EncodeColourSection(colours.prepared, colour_target);
    if (!colour_or.ok()) return ToDracoStatus(colour_or.status());
    colour_section = std::move(colour_or).value();
    // Even the smallest colour section (plane headers, the layer at its coarsest step) can be
    // more than the share: the geometry then gives up the difference.
    if (colour_target.kind == hf::ColourTarget::Kind::kSectionBytes &&
        static_cast<double>(colour_section.bytes.size()) > colour_reserve) {
      colour_reserve = static_cast<double>(colour_section.bytes.size());
      DRACO_RETURN_IF_ERROR(cut());
    }
    decoded_rgb.resize(3 * colours.points);
    size_t used = 0;
    const hf::Status colour_decoded =
        hf::DecodeColourSection(geometry, layer.decoded.size(), colour_section.bytes.data(),
                                colour_section.bytes.size(), &used, decoded_rgb.data(), nullptr,
                                options.threads);
    if (!colour_decoded.ok()) return ToDracoStatus(colour_decoded);
    rep.colour_coded = true;
    rep.colour_bits = 8 * colour_section.bytes.size();
    rep.colour_layer_bits = 8 * colour_section.layer_bytes;
    rep.colour_coding_mse =
        colour_section.distortion / std::max<double>(1.0, static_cast<double>(colours.points));
    rep.colour_resampling_mse = colours.resampling_mse;
  }
  // The uncoded patches' points are done with (uncovered points, colours), and the layer's
  // are appended exactly, not doubled: the three lists were the peak of a grid-search
  // candidate (dragon at 2 bpp).
  hf::PointList().swap(resampled);
  std::vector<uint32_t>().swap(patch_of_point);
  decoded_points.reserve(decoded_points.size() + layer.decoded.size());
  decoded_points.insert(decoded_points.end(), layer.decoded.begin(), layer.decoded.end());
  draco::PointCloud &decoded = *decoded_cloud;
  draco::PointAttribute *pos =
      decoded.attribute(decoded.GetNamedAttributeId(draco::GeometryAttribute::POSITION));
  for (size_t i = 0; i < decoded_points.size(); ++i) {
    const hf::Vec3 &p = decoded_points[i];
    const float xyz[3] = {static_cast<float>(p.x()), static_cast<float>(p.y()),
                          static_cast<float>(p.z())};
    pos->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), xyz);
  }
  int colour_id = -1;
  if (code_colours) {
    if (decoded_rgb.size() != 3 * decoded_points.size())
      return Error("internal: colours and points differ in number");
    draco::GeometryAttribute colour;
    colour.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, true, 3, 0);
    colour_id = decoded.AddAttribute(colour, true, static_cast<uint32_t>(decoded_points.size()));
    if (colour_id < 0) return Error("cannot create the colour attribute");
    draco::PointAttribute *att = decoded.attribute(colour_id);
    att->set_unique_id(input.attribute(in.colour_attribute)->unique_id());
    for (size_t i = 0; i < decoded_points.size(); ++i)
      att->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)),
                             &decoded_rgb[3 * i]);
  }
  int normal_id = -1;
  if (derived_normals) {
    // What the decoder derives, from its own heights: the section is decoded once more here
    // (the trials may have restored a cut whose heights the geometry no longer holds).
    auto heights_or = hf::DecodePositionSection(&geometry, section.bytes.data(), section.bytes.size(),
                                                &consumed, nullptr, options.threads);
    if (!heights_or.ok()) return ToDracoStatus(heights_or.status());
    auto normals_or = hf::DeriveNormals(geometry.patches, layer.decoded, options.threads);
    if (!normals_or.ok()) return ToDracoStatus(normals_or.status());
    const hf::PointList &normals = normals_or.value();
    if (normals.size() != decoded_points.size())
      return Error("internal: derived normals and points differ in number");
    draco::GeometryAttribute normal;
    normal.Init(draco::GeometryAttribute::NORMAL, nullptr, 3, draco::DT_FLOAT32, false,
                sizeof(float) * 3, 0);
    normal_id = decoded.AddAttribute(normal, true, static_cast<uint32_t>(decoded_points.size()));
    if (normal_id < 0) return Error("cannot create the normal attribute");
    draco::PointAttribute *att = decoded.attribute(normal_id);
    // A unique id of its own: after every input attribute's.
    uint32_t unique = 0;
    for (int a = 0; a < input.num_attributes(); ++a)
      unique = std::max(unique, input.attribute(a)->unique_id() + 1);
    att->set_unique_id(unique);
    for (size_t i = 0; i < normals.size(); ++i) {
      const float n[3] = {static_cast<float>(normals[i].x()), static_cast<float>(normals[i].y()),
                          static_cast<float>(normals[i].z())};
      att->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), n);
    }
    rep.normals_derived = true;
  }
  DRACO_RETURN_IF_ERROR(EncodeContainer(decoded, draco_options, geometry_bytes, section.bytes, out,
                                        code_colours ? &colour_section.bytes : nullptr, colour_id,
                                        normal_id));

  rep.dropped_patches = full.patches.patches.size() - prepared->patches.patches.size();
  rep.layer_points = layer.decoded.size();
  rep.layer_bits = layer.section.size() * 8;
  rep.uncovered_points = layer.uncovered;
  rep.left_out_points = layer.uncovered - layer.chosen;
  rep.layer_step = layer.decoded.empty() ? 0.0 : std::ldexp(1.0, layer.step_exponent);
  rep.input_points = in.input_points;
  rep.output_points = decoded.num_points();
  rep.patches = prepared->patches.patches.size();
  rep.file_bytes = out->size();
  rep.stream_header_bits = prepared->stream_header_bits;
  rep.patch_header_bits = prepared->patch_header_bits;
  rep.mask_bits = prepared->mask_bits;
  rep.wavelet_header_bits = section.stream_header_bits;
  rep.wavelet_bits = section.wavelet_bytes * 8;
  rep.container_bits = rep.file_bytes * 8 - rep.stream_header_bits - rep.patch_header_bits -
                       rep.mask_bits - rep.layer_bits - rep.wavelet_header_bits -
                       rep.wavelet_bits - rep.colour_bits;
  rep.other_attribute_bits =
      rep.container_bits > kContainerOverheadBits ? rep.container_bits - kContainerOverheadBits : 0;
  if (options.target_psnr <= 0) rep.target_met = section.target_met;
  rep.bbox_diagonal = diagonal;
  rep.estimated_height_rms_units =
      std::sqrt(section.distortion / std::max<double>(1.0, static_cast<double>(rep.output_points))) /
      (1e-4 * diagonal);
  rep.geometry_report = hf::FormatReport(prepared->geometry_report);
  for (const hf::StageTiming &t : prepared->geometry_report.stages)
    rep.stage_seconds.emplace_back(t.stage, t.seconds);
  rep.stage_seconds.emplace_back("masks", prepared->mask_seconds);
  rep.stage_seconds.emplace_back("wavelet", prepared->wavelet_seconds);
  rep.stage_seconds.emplace_back("tarp", prepared->tarp_seconds);
  rep.sampling_scale = in.codec.geometry.parameterization.sampling_scale;
  if (!options.all_bitplanes && options.target_psnr <= 0 && rep.target_met &&
      static_cast<double>(rep.file_bytes) < 0.98 * rep.target_bits_per_point * n_in / 8.0)
    rep.rate_saturated = true;  // every bit plane coded: more bits would buy nothing here
  if (in.mesh && pass.border_error) {
    MeasureBorderError(prepared->patches, decoded_points, *in.mesh, options.threads,
                       1e-4 * diagonal, &rep);
  }
  if (decoded_out) *decoded_out = std::move(decoded_points);
  if (pass.memo_out != nullptr) {
    DRACO_ASSIGN_OR_RETURN(const hf::UncoveredPoints *uncovered, uncovered_of(&full));
    pass.memo_out->uncovered = *uncovered;
    pass.memo_out->have_uncovered = true;
    for (AllocationMemo &m : allocations)
      if (m.prepared == &full) pass.memo_out->cuts.emplace_back(m.budget, std::move(m.section));
  }
  if (pass.prepared_out != nullptr && own_full) *pass.prepared_out = std::move(own_full);
  return draco::OkStatus();
}

}  // namespace

draco::StatusOr<std::shared_ptr<const ReferenceSurface>> MakeReferenceSurface(
    const draco::Mesh &mesh, int threads) {
  if (mesh.num_faces() == 0) return InvalidParameter("reference mesh: it has no faces");
  auto surface = std::make_shared<ReferenceSurface>();
  DRACO_ASSIGN_OR_RETURN(hf::PointList vertices, ExtractPositions(mesh));
  std::vector<hf::MeshFace> faces(mesh.num_faces());
  for (draco::FaceIndex f(0); f < mesh.num_faces(); ++f)
    for (int k = 0; k < 3; ++k) faces[f.value()][k] = mesh.face(f)[k].value();
  // Built first: it checks the vertices (finite) and faces (in range) the count below uses.
  // Distances and borders only: no face index per triangle.
  auto built = hf::TriangleMeshDistance::Build(vertices, faces, threads,
                                               hf::TriangleMeshDistance::FaceIndices::kDropped);
  if (!built.ok()) return InvalidParameter("reference mesh: " + built.status().message());
  surface->distance = std::make_shared<const hf::TriangleMeshDistance>(std::move(built).value());
  {
    // Edges used by one face only, over all edges (by vertex position, so that unwelded
    // copies of a vertex count as one).
    // Coincident vertices get one label: the one the k-d tree returns for their position.
    std::vector<uint32_t> label(vertices.size());
    const hf::KdTree3 tree(vertices);
    hf::ParallelFor(vertices.size(), threads,
                    [&](size_t i) { label[i] = tree.Nearest(vertices[i]).index; });
    std::vector<uint64_t> edges;
    edges.reserve(3 * faces.size());
    for (const hf::MeshFace &f : faces) {
      for (int k = 0; k < 3; ++k) {
        if (f[k] >= vertices.size() || f[(k + 1) % 3] >= vertices.size()) continue;
        uint32_t a = label[f[k]], b = label[f[(k + 1) % 3]];
        if (a == b) continue;
        if (a > b) std::swap(a, b);
        edges.push_back((uint64_t{a} << 32) | b);
      }
    }
    hf::ParallelSort(edges.begin(), edges.end(), std::less<uint64_t>(), threads);
    size_t distinct = 0, single = 0;
    for (size_t i = 0; i < edges.size();) {
      size_t j = i;
      while (j < edges.size() && edges[j] == edges[i]) ++j;
      ++distinct;
      single += (j - i == 1);
      i = j;
    }
    surface->open_border_fraction = distinct ? static_cast<double>(single) / distinct : 0.0;
  }
  return std::shared_ptr<const ReferenceSurface>(std::move(surface));
}

namespace {

// The values of a cloud's position attribute, once the encoder has its own copy of them: an
// attribute of the same type and unique id without values stands in (the encoder reads no
// more of it).
void FreePositionValues(draco::PointCloud *cloud) {
  draco::PointAttribute *position = cloud->attribute(
      cloud->GetNamedAttributeId(draco::GeometryAttribute::POSITION));
  if (position == nullptr) return;
  draco::PointAttribute empty(static_cast<const draco::GeometryAttribute &>(*position));
  empty.Reset(0);  // its own buffer, not the one it was copied from
  *position = std::move(empty);
}

// The grid densities of the search (-scale auto). From 3 bits per point a denser grid than a
// cell per input point can pay for itself (it samples the surface finer, covers unevenly
// sampled input better, and the MLS surface of denser decoded points follows the original's
// detail closer), up to 0.75 times the target in bits per input point (a decoded point needs
// a bit or more: measured on bunny, horse, nefertiti and igea from 4 to 14 bpp) less what
// other attributes cost per decoded point. Below, frames, masks and heights of a cell per
// point cost more than the surface's detail is worth: a sparser grid spends the bits on fewer,
// better heights, and the decoded points' MLS surface interpolates between them (dragon at
// 1 bpp, e_mesh_sym: 3.64 at scale 1, 2.38 at 0.5, 1.60 at 0.25). The search starts at the
// step nearest to a quarter of the bits per point below 3 bpp (the best scale on dragon from
// 0.25 to 2 bpp), at the densest allowed from 3 (down to a cell per point), and walks in half
// octaves towards the better neighbour until the error rises (or a target missed at one step
// is met at the next: the smallest file is then the sparsest grid's).
class GridLadder {
 public:
  explicit GridLadder(double target_bpp)
      : target_bpp_(target_bpp),
        cap_(std::max(1.5, 0.75 * target_bpp)),
        // From 3 bpp no sparser grid than a cell per point: every input point comes back (a
        // smooth surface would measure better sparser still, but a file at such rates is
        // asked to keep its points).
        floor_(target_bpp >= 3.0 ? 1.0 : 0.0) {}
  // Other attributes cost bits per decoded point too, which a denser grid multiplies.
  void CapForAttributes(double attribute_bits_per_point) {
    cap_ = std::max(1.5, 0.75 * target_bpp_ / (1.0 + 0.75 * attribute_bits_per_point));
  }
  double cap() const { return cap_; }
  double Scale(int k) const { return kSteps[k]; }
  bool Eligible(int k) const {
    return k >= 0 && k < kCount && kSteps[k] <= cap_ && kSteps[k] >= floor_;
  }
  // The eligible step nearest to `scale` in log scale (-1 if none is).
  int Nearest(double scale) const {
    int found = -1;
    for (int k = 0; k < kCount; ++k)
      if (Eligible(k) && (found < 0 || std::abs(std::log(kSteps[k] / scale)) <
                                           std::abs(std::log(kSteps[found] / scale))))
        found = k;
    return found;
  }
  int Start() const { return Nearest(target_bpp_ < 3.0 ? 0.25 * target_bpp_ : cap_); }
  double StartScale() const { return Scale(Start()); }  // some step is always eligible

 private:
  static constexpr double kSteps[] = {6.0,  4.0,   3.0,  2.0,   1.5,   1.0,   0.7,   0.5,
                                      0.35, 0.25,  0.18, 0.12,  0.09,  0.06,  0.045, 0.03,
                                      0.022, 0.015, 0.011, 0.008, 0.006};
  static constexpr int kCount = static_cast<int>(sizeof(kSteps) / sizeof(kSteps[0]));
  double target_bpp_, cap_, floor_;
};

// EncodeHeightField of `input`; `owned` is `input` where the caller handed it over.
draco::Status EncodeHeightFieldOf(const draco::PointCloud &input, draco::PointCloud *owned,
                                  const HeightFieldEncoderOptions &options,
                                  draco::EncoderBuffer *out, HeightFieldEncodeReport *report) {
  HeightFieldEncodeReport local_report;
  HeightFieldEncodeReport &rep = report ? *report : local_report;
  DRACO_ASSIGN_OR_RETURN(EncoderInput in, PrepareInput(input, options));
  if (owned != nullptr) FreePositionValues(owned);
  in.all_errors = options.measure_all_errors && report != nullptr;
  // A given scale, or a quality target: one encode. Else the grid density is searched below.
  const bool rate_target = options.target_psnr <= 0 && !options.all_bitplanes;
  // The grid density is chosen for the geometry's share of the rate: with colours on the grid,
  // what their first reserve leaves (-color_bpp, else a quarter, at most 1.5 bits per point,
  // until the split is settled in the last cut).
  double target_bpp = TargetBitsPerPoint(options, in.input_points);
  if (in.colour_attribute >= 0 && rate_target) {
    const double colour_bpp = options.colour_bits_per_point > 0
                                  ? options.colour_bits_per_point
                                  : std::min(0.25 * target_bpp, 1.5);
    in.colour_reserve_bytes = colour_bpp * static_cast<double>(in.input_points) / 8.0;
    target_bpp -= colour_bpp;
  }
  // Progress: one encode, or a search of typically 3 to 5 grid densities (4 expected).
  const SearchEffort effort = SearchEffortOf(options.compression_level);
  const bool searched = options.sampling_scale <= 0 && rate_target && effort.walk;
  EncodeProgressTracker progress(options.progress, searched ? 4 : 1, searched);
  progress.Attach(&in.codec.geometry.on_stage);
  in.progress = &progress;
  if (!searched) {
    // A given scale; a quality target (at a cell per point); or no search (-cl 0): the
    // ladder's first step.
    const double scale = options.sampling_scale > 0 ? options.sampling_scale
                         : rate_target ? GridLadder(target_bpp).StartScale()
                                       : 1.0;
    SetSamplingScale(scale, options, &in.codec);
    progress.BeginCandidate(in.codec.geometry.parameterization.sampling_scale);
    EncodePass single;
    single.trials = effort.trials;
    single.border_error = in.all_errors;
    DRACO_RETURN_IF_ERROR(EncodeWithInput(input, in, options, out, &rep, nullptr, nullptr, single));
    progress.Finish();
    return draco::OkStatus();
  }
  // The points' MLS surface, neighbour graph and oriented normals do not depend on the grid:
  // made once for every candidate (dragon at 2 bpp: 1.3 s of each candidate's 4.5 s).
  auto analysis_or = hf::AnalyzeSurface(in.points, in.normals.empty() ? nullptr : &in.normals,
                                        in.codec.geometry);
  if (!analysis_or.ok()) return ToDracoStatus(analysis_or.status());
  const std::unique_ptr<hf::SurfaceAnalysis> analysis = std::move(analysis_or).value();
  hf::KeepForGrids(in.codec.geometry, analysis.get());
  in.codec.geometry.analysis = analysis.get();
  const QualityMeter meter(in.points, in.mesh.get(), options.threads, analysis->surface.get());
  const bool points_metric =
      options.quality_metric == HeightFieldEncoderOptions::QualityMetric::kPoints;
  struct Candidate {
    double scale = 0;
    draco::EncoderBuffer bytes;
    HeightFieldEncodeReport report;
    QualityFigures figures;
    double error = 0;
    hf::PointList decoded;  // of the final encode (a candidate's is released once measured)
    std::unique_ptr<hf::PreparedHeightField> prepared;  // the best one's only, for the trials
    FieldMemo memo;  // of `prepared`
  };
  // Better: meets the target where the other does not, else the smaller file if neither
  // does, else the smaller error.
  auto better = [](const Candidate &a, const Candidate &b) {
    if (a.report.target_met != b.report.target_met) return a.report.target_met;
    if (!a.report.target_met) return a.bytes.size() < b.bytes.size();
    return a.error < b.error;
  };
  std::vector<std::unique_ptr<Candidate>> tried;
  double attribute_bits_per_point = 0;
  auto evaluate = [&](double scale) -> draco::StatusOr<Candidate *> {
    for (const auto &c : tried)
      if (c->scale == scale) return c.get();
    auto c = std::make_unique<Candidate>();
    c->scale = scale;
    progress.BeginCandidate(scale);
    SetSamplingScale(scale, options, &in.codec);
    hf::PointList &decoded = c->decoded;
    EncodePass pass;
    pass.trials = false;
    pass.colours = false;
    pass.prepared_out = &c->prepared;
    pass.memo_out = &c->memo;
    pass.border_error = false;
    DRACO_RETURN_IF_ERROR(
        EncodeWithInput(input, in, options, &c->bytes, &c->report, &decoded, &meter, pass));
    // Held for the trials (if it stays among the best two) beside the next candidates: without
    // what its masks and heights give again (dragon at 2 bpp: 7 MB at the encoder's peak).
    if (c->prepared != nullptr) hf::ReleaseTransforms(c->prepared.get());
    if (tried.empty() && c->report.output_points > 0) {
      // Other attributes (normals, colours) cost bits per decoded point too, a bit per point
      // each or more, which a denser grid multiplies.
      attribute_bits_per_point = static_cast<double>(c->report.other_attribute_bits) /
                                 static_cast<double>(c->report.output_points);
    }
    // The figure the search compares; the other one is measured for the winner only.
    progress.Measuring();
    c->figures = meter.Measure(decoded, !points_metric, points_metric);
    c->error = points_metric ? c->figures.points : c->figures.mls;
    c->memo.measured_points = c->figures.points;
    c->memo.measured_mls = c->figures.mls;
    c->memo.measured_count = decoded.size();
    c->memo.measured_digest = PointsDigest(decoded);
    hf::PointList().swap(decoded);  // the chosen one is encoded again below
    if (options.log) {
      char line[200];
      std::snprintf(line, sizeof(line),
                    "  grid density: scale %.3g -> %zu patches, %zu bytes%s, %s %.3f units",
                    scale, c->report.patches, c->bytes.size(),
                    c->report.target_met ? "" : " (over the target)",
                    points_metric ? "points" : "E_rms",
                    c->error / (1e-4 * c->report.bbox_diagonal));
      options.log(line);
    }
    tried.push_back(std::move(c));
    return tried.back().get();
  };
  GridLadder ladder(target_bpp);
  int start = ladder.Start();
  DRACO_ASSIGN_OR_RETURN(Candidate *best, evaluate(ladder.Scale(start)));
  ladder.CapForAttributes(attribute_bits_per_point);
  if (!ladder.Eligible(start)) {  // the first candidate only served to measure the attributes
    start = ladder.Nearest(ladder.cap());
    DRACO_ASSIGN_OR_RETURN(best, evaluate(ladder.Scale(start)));
  }
  // The two best candidates (by `better`): only their prepared fields are kept, for the trials.
  auto runner_up = [&]() -> Candidate * {
    Candidate *second = nullptr;
    for (const auto &c : tried)
      if (c.get() != best && (second == nullptr || better(*c, *second))) second = c.get();
    return second;
  };
  auto keep_best_two = [&]() {
    const Candidate *second = runner_up();
    for (const auto &c : tried)
      if (c.get() != best && c.get() != second) {
        c->prepared.reset();
        c->memo = FieldMemo();  // of that field: its cut sections (~90 kB each) serve no one
      }
  };
  int direction = 1;
  if (ladder.Eligible(start - 1)) {
    DRACO_ASSIGN_OR_RETURN(Candidate *denser, evaluate(ladder.Scale(start - 1)));
    if (better(*denser, *best)) {
      best = denser;
      direction = -1;
    }
  }
  keep_best_two();
  for (int k = direction < 0 ? start - 2 : start + 1; ladder.Eligible(k); k += direction) {
    DRACO_ASSIGN_OR_RETURN(Candidate *c, evaluate(ladder.Scale(k)));
    if (!better(*c, *best)) break;
    best = c;
    keep_best_two();
  }
  keep_best_two();
  // The trials (small patches to the point layer, finer layer cells, wavelet levels per
  // patch) run on the chosen density only, and on the runner-up where it came within 5 %:
  // they improve a candidate by a few per cent (dragon at 2 bpp, points figure without /
  // with them: scale 0.5 0.705 / 0.715, 0.7 0.762 / 0.743, 0.35 0.844 / 0.848; at 1 bpp 0.18
  // 1.478 / 1.466 against 0.25 1.492 / 1.463), and took 40 % of each candidate's time. They
  // keep the target met where the candidate met it.
  std::vector<Candidate *> finalists = {best};
  Candidate *second = runner_up();
  constexpr double kCloseRatio = 1.05;
  if (effort.runner_up && second != nullptr && second->report.target_met &&
      best->report.target_met && second->error <= kCloseRatio * best->error)
    finalists.push_back(second);
  // The finalists are coded from their prepared fields: no grid is built again, so the
  // neighbour graph and the normals go (the MLS surface stays, for the meter). They stood
  // at the trials' peak: 48 (graph cut by KeepForGrids) to 72 bytes per input point.
  in.codec.geometry.analysis = nullptr;
  analysis->partition_start.reset();
  analysis->graph = hf::KnnGraph();
  hf::PointList().swap(analysis->oriented);
  std::vector<std::unique_ptr<Candidate>> finished;
  for (Candidate *f : finalists) {
    if (f->prepared == nullptr) return Error("internal: a chosen grid density's field is gone");
    DRACO_RETURN_IF_ERROR(
        ToDracoStatus(hf::RestoreTransforms(f->prepared.get(), options.threads)));
    SetSamplingScale(f->scale, options, &in.codec);
    auto done = std::make_unique<Candidate>();
    done->scale = f->scale;
    EncodePass final_pass;
    final_pass.prepared = f->prepared.get();
    final_pass.memo = &f->memo;
    final_pass.trials = effort.trials;
    final_pass.border_error = in.all_errors;
    DRACO_RETURN_IF_ERROR(EncodeWithInput(input, in, options, &done->bytes, &done->report,
                                          &done->decoded, &meter, final_pass));
    f->prepared.reset();
    progress.Measuring();
    // The same file as the candidate's (no trials, or none that changed it, and no colours on
    // the grid): the same decoded points, so the figure measured for the search stands.
    const bool same_file =
        done->bytes.size() == f->bytes.size() &&
        std::equal(done->bytes.data(), done->bytes.data() + done->bytes.size(), f->bytes.data());
    const bool have_mls = same_file && f->figures.mls >= 0;
    const bool have_points = same_file && f->figures.points >= 0;
    // The figure the finalists are compared by (none for one finalist but for the report);
    // the other for the report only.
    const bool compared = finalists.size() > 1;
    done->figures =
        meter.Measure(done->decoded, !have_mls && (in.all_errors || (compared && !points_metric)),
                      !have_points && (in.all_errors || (compared && points_metric)));
    if (have_mls) done->figures.mls = f->figures.mls;
    if (have_points) done->figures.points = f->figures.points;
    done->error = points_metric ? done->figures.points : done->figures.mls;
    if (options.log && finalists.size() > 1) {
      char line[200];
      std::snprintf(line, sizeof(line), "  grid density: scale %.3g with the trials -> %s %.3f units",
                    done->scale, points_metric ? "points" : "E_rms",
                    done->error / (1e-4 * done->report.bbox_diagonal));
      options.log(line);
    }
    finished.push_back(std::move(done));
  }
  best = finished[0].get();
  for (const auto &f : finished)
    if (better(*f, *best)) best = f.get();
  out->Clear();
  out->Encode(best->bytes.data(), best->bytes.size());
  rep = std::move(best->report);
  rep.measured_e_rms_units = std::max(0.0, best->figures.mls) / (1e-4 * rep.bbox_diagonal);
  rep.measured_points_units = std::max(0.0, best->figures.points) / (1e-4 * rep.bbox_diagonal);
  rep.points_against_mesh = in.mesh != nullptr;
  rep.scales_tried = tried.size();
  // A target missed everywhere: the search ended at the smallest file it found.
  if (!rep.target_met) rep.smallest_reachable_bytes = best->bytes.size();
  progress.Finish();
  return draco::OkStatus();
}

}  // namespace

draco::Status EncodeHeightField(const draco::PointCloud &input,
                                const HeightFieldEncoderOptions &options,
                                draco::EncoderBuffer *out, HeightFieldEncodeReport *report) {
  return EncodeHeightFieldOf(input, nullptr, options, out, report);
}

draco::Status EncodeHeightField(std::unique_ptr<draco::PointCloud> input,
                                const HeightFieldEncoderOptions &options,
                                draco::EncoderBuffer *out, HeightFieldEncodeReport *report) {
  if (input == nullptr) return InvalidParameter("no point cloud to encode");
  return EncodeHeightFieldOf(*input, input.get(), options, out, report);
}

}  // namespace hfdraco

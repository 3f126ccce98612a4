// The height-field method end to end through the library API: rate targets, determinism,
// attributes, and decoding of damaged files.
#include <cmath>
#include <cstring>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "draco/compression/decode.h"
#include "draco/core/decoder_buffer.h"
#include "draco_ext/decode.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/point_conversion.h"
#include "hfcore/encoder.h"
#include "hfcore/geometry/neighbours.h"
#include "hfcore/mesh_distance.h"
#include "hfcore/metrics.h"
#include "hfdraco/hfdraco.h"
#include "util/draco_fixtures.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

std::unique_ptr<draco::PointCloud> TorusCloud() {
  const hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.03);
  return hftest::MakeDracoPointCloud(torus.points, {});
}

std::string Encode(const draco::PointCloud &pc, const hfdraco::HeightFieldEncoderOptions &o,
                   hfdraco::HeightFieldEncodeReport *report = nullptr) {
  draco::EncoderBuffer buffer;
  const draco::Status status = hfdraco::EncodeHeightField(pc, o, &buffer, report);
  EXPECT_TRUE(status.ok()) << status.error_msg_string();
  return std::string(buffer.data(), buffer.size());
}

hf::PointList Decode(const std::string &bytes) {
  auto decoded = hfdraco::DecodeBuffer(bytes.data(), bytes.size());
  EXPECT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
  if (!decoded.ok()) return {};
  return hfdraco::ExtractPositions(*decoded.value()).value();
}

double ErrorUnits(const hf::PointList &original, const hf::PointList &decoded) {
  auto errors = hf::ComputeGeometryErrors(original, decoded);
  EXPECT_TRUE(errors.ok());
  return errors.ok() ? errors.value().e_units : 1e9;
}

class HeightFieldCodec : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    cloud_ = TorusCloud().release();
    original_ = new hf::PointList(hfdraco::ExtractPositions(*cloud_).value());
  }
  static void TearDownTestSuite() {
    delete cloud_;
    delete original_;
  }
  static draco::PointCloud *cloud_;
  static hf::PointList *original_;
};
draco::PointCloud *HeightFieldCodec::cloud_ = nullptr;
hf::PointList *HeightFieldCodec::original_ = nullptr;

TEST_F(HeightFieldCodec, MeetsTheRateTargetAndErrorFallsWithRate) {
  double previous_error = 1e9;
  for (double bpp : {0.5, 1.0, 2.0, 4.0}) {
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = bpp;
    hfdraco::HeightFieldEncodeReport report;
    const std::string bytes = Encode(*cloud_, o, &report);
    const double achieved = 8.0 * bytes.size() / cloud_->num_points();
    EXPECT_LE(achieved, bpp) << "bpp " << bpp;
    EXPECT_GE(achieved, 0.98 * bpp) << "bpp " << bpp;
    EXPECT_TRUE(report.target_met);
    EXPECT_EQ(report.file_bytes, bytes.size());
    EXPECT_EQ(report.container_bits + report.stream_header_bits + report.patch_header_bits +
                  report.mask_bits + report.layer_bits + report.wavelet_header_bits + report.wavelet_bits,
              8 * bytes.size());
    const hf::PointList decoded = Decode(bytes);
    EXPECT_EQ(decoded.size(), report.output_points);
    // A cell per point and scale (below 3 bpp the grid is sparser than the input).
    EXPECT_NEAR(static_cast<double>(decoded.size()), report.sampling_scale * original_->size(),
                0.1 * report.sampling_scale * original_->size())
        << "bpp " << bpp;
    if (bpp < 3.0) {
      EXPECT_LT(report.sampling_scale, 1.0) << "bpp " << bpp;
    }
    const double error = ErrorUnits(*original_, decoded);
    EXPECT_LT(error, previous_error) << "bpp " << bpp;
    previous_error = error;
  }
  EXPECT_LT(previous_error, 5.0);  // 4 bpp on a smooth torus: a few 1e-4 of the diagonal
}

// Low rates: the grid gets sparser and the frames coarser, so that targets down to a tenth
// of a bit per point are met within 2 %; below what any grid can reach, the smallest file is
// written and named.
TEST_F(HeightFieldCodec, LowRatesAreMetWithSparserGrids) {
  double previous_error = 1e9, previous_scale = 0;
  for (double bpp : {0.15, 0.3, 0.6}) {
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = bpp;
    hfdraco::HeightFieldEncodeReport report;
    const std::string bytes = Encode(*cloud_, o, &report);
    const double achieved = 8.0 * bytes.size() / cloud_->num_points();
    EXPECT_TRUE(report.target_met) << "bpp " << bpp;
    EXPECT_LE(achieved, bpp) << "bpp " << bpp;
    EXPECT_GE(achieved, 0.98 * bpp) << "bpp " << bpp;
    EXPECT_EQ(report.smallest_reachable_bytes, 0u);
    EXPECT_GE(report.sampling_scale, previous_scale) << "bpp " << bpp;
    const hf::PointList decoded = Decode(bytes);
    ASSERT_EQ(decoded.size(), report.output_points);
    const double error = ErrorUnits(*original_, decoded);
    EXPECT_LT(error, previous_error) << "bpp " << bpp;
    previous_error = error;
    previous_scale = report.sampling_scale;
  }
  EXPECT_GT(previous_scale, 0.03);
  EXPECT_LT(previous_error, 30.0);
}

TEST_F(HeightFieldCodec, UnreachableTargetWritesAndNamesTheSmallestFile) {
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 0.005;
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = Encode(*cloud_, o, &report);
  EXPECT_FALSE(report.target_met);
  EXPECT_EQ(report.smallest_reachable_bytes, bytes.size());
  EXPECT_GT(8.0 * bytes.size() / cloud_->num_points(), 0.005);
  EXPECT_GE(report.scales_tried, 2u);
  // No denser grid gives a smaller file.
  for (double scale : {0.02, 0.05}) {
    o.sampling_scale = scale;
    hfdraco::HeightFieldEncodeReport single;
    const std::string denser = Encode(*cloud_, o, &single);
    if (scale > report.sampling_scale) {
      EXPECT_GE(denser.size(), bytes.size()) << scale;
    }
  }
  EXPECT_FALSE(Decode(bytes).empty());
}

// Coarse frames must still cover their clusters: rounding the corner and the rotation moves
// the grid by cells, which would lose the points beyond it.
TEST_F(HeightFieldCodec, CoarseFramesKeepTheirPoints) {
  size_t resampled[2] = {0, 0};
  for (int coarse = 0; coarse < 2; ++coarse) {
    hf::CodecOptions options;
    options.geometry.gap_fill_rounds = 0;  // which would patch what the frames lose
    if (coarse) {  // the cell sizes stay exact, so that the cell counts compare
      options.origin_bits = 8;
      options.rotation_bits = 8;
    }
    auto prepared = hf::PrepareHeightField(*original_, nullptr, options);
    ASSERT_TRUE(prepared.ok()) << prepared.status().message();
    resampled[coarse] = prepared.value().resampled_points;
    EXPECT_EQ(prepared.value().stream.origin_bits, coarse ? 8 : 16);
  }
  // Without the covering the torus loses 0.9 % of its cells at these precisions; with it the
  // grids grow by a cell where rounding turned them and keep 0.8 % more.
  EXPECT_GE(resampled[1], 0.995 * resampled[0]) << resampled[0];
}

TEST_F(HeightFieldCodec, ByteTargetIsMet) {
  hfdraco::HeightFieldEncoderOptions o;
  o.target_bytes = 1500;
  const std::string bytes = Encode(*cloud_, o);
  EXPECT_LE(bytes.size(), 1500u);
  EXPECT_GE(bytes.size(), 1470u);
}

TEST_F(HeightFieldCodec, QualityTargetIsMeasuredAndMet) {
  hfdraco::HeightFieldEncoderOptions o;
  o.target_psnr = 70.0;
  o.quality_metric = hfdraco::HeightFieldEncoderOptions::QualityMetric::kMls;
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = Encode(*cloud_, o, &report);
  EXPECT_TRUE(report.target_met);
  const auto errors = hf::ComputeGeometryErrors(*original_, Decode(bytes));
  ASSERT_TRUE(errors.ok());
  EXPECT_GE(errors.value().psnr, 69.8);
  // Not wastefully better than asked: within 3 dB.
  EXPECT_LE(errors.value().psnr, 73.0);
}

// The points metric without faces: the decoded points themselves against the input's MLS
// surface, with the reverse term of E_rms (docs/metrics.md).
TEST_F(HeightFieldCodec, PointsQualityTargetIsMetOnThePoints) {
  hfdraco::HeightFieldEncoderOptions o;
  o.target_psnr = 70.0;
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = Encode(*cloud_, o, &report);
  EXPECT_TRUE(report.target_met);
  EXPECT_FALSE(report.points_against_mesh);
  EXPECT_DOUBLE_EQ(report.psnr_metric_units, report.measured_points_units);
  const hf::PointList decoded = Decode(bytes);
  const auto surface = hf::ComputeGeometryErrors(*original_, decoded);
  hf::MetricsOptions raw;
  raw.mls_sampling = hf::MlsSampling::kRawPoints;
  const auto points = hf::ComputeGeometryErrors(*original_, decoded, raw);
  ASSERT_TRUE(surface.ok() && points.ok());
  const double e = std::max(points.value().rms_decoded_to_original,
                            surface.value().rms_original_to_decoded);
  const double psnr = 20.0 * std::log10(surface.value().bbox_diagonal / e);
  EXPECT_GE(psnr, 69.8);
  EXPECT_LE(psnr, 73.0);
}

// With faces, the points metric measures the decoded points against the mesh, and the
// resampled heights are put on it: far closer to the mesh than the MLS metric's points.
TEST(HeightFieldCodecMesh, PointsMetricUsesTheFaces) {
  const std::unique_ptr<draco::Mesh> mesh = hftest::MakeTorusMesh(96, 48, false, false);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 8;
  draco::EncoderBuffer on_mesh, on_mls;
  ASSERT_TRUE(hfdraco::EncodeHeightField(*mesh, o, &on_mesh).ok());
  o.quality_metric = hfdraco::HeightFieldEncoderOptions::QualityMetric::kMls;
  ASSERT_TRUE(hfdraco::EncodeHeightField(*mesh, o, &on_mls).ok());
  const hf::TriangleMesh reference = hfdraco::ExtractTriangleMesh(*mesh).value();
  const auto distance = hf::TriangleMeshDistance::Build(reference).value();
  auto rms = [&](const draco::EncoderBuffer &b) {
    auto decoded = hfdraco::DecodeBuffer(b.data(), b.size());
    EXPECT_TRUE(decoded.ok());
    return hf::MeasurePointsToMesh(distance, hfdraco::ExtractPositions(*decoded.value()).value(), 1)
        .rms;
  };
  const double points = rms(on_mesh), mls = rms(on_mls);
  EXPECT_LT(points, 0.5 * mls) << points << " vs " << mls;
}

// A reference surface prepared from the mesh gives the file that the mesh itself gives, also
// once the mesh is freed (what hfdraco_encoder does with a mesh read as points); a mesh without
// faces or with a face out of range is refused with the reason.
TEST(HeightFieldCodecMesh, PreparedReferenceSurfaceGivesTheSameFile) {
  std::unique_ptr<draco::Mesh> mesh = hftest::MakeTorusMesh(64, 32, false, false);
  const std::unique_ptr<draco::PointCloud> points =
      hftest::MakeDracoPointCloud(hfdraco::ExtractPositions(*mesh).value(), {});
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 4;
  o.reference_mesh = mesh.get();
  draco::EncoderBuffer with_mesh, with_surface;
  hfdraco::HeightFieldEncodeReport report;
  ASSERT_TRUE(hfdraco::EncodeHeightField(*points, o, &with_mesh, &report).ok());
  EXPECT_TRUE(report.points_against_mesh);
  auto surface = hfdraco::MakeReferenceSurface(*mesh, 1);
  ASSERT_TRUE(surface.ok()) << surface.status().error_msg_string();
  mesh.reset();
  o.reference_mesh = nullptr;
  o.reference_surface = std::move(surface).value();
  ASSERT_TRUE(hfdraco::EncodeHeightField(*points, o, &with_surface, &report).ok());
  EXPECT_TRUE(report.points_against_mesh);
  ASSERT_EQ(with_mesh.size(), with_surface.size());
  EXPECT_EQ(0, std::memcmp(with_mesh.data(), with_surface.data(), with_mesh.size()));

  draco::Mesh no_faces;
  no_faces.set_num_points(3);
  auto refused = hfdraco::MakeReferenceSurface(no_faces);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.status().code(), draco::Status::INVALID_PARAMETER);
  EXPECT_NE(refused.status().error_msg_string().find("no faces"), std::string::npos);
  std::unique_ptr<draco::Mesh> out_of_range = hftest::MakeTorusMesh(8, 4, false, false);
  const uint32_t n = out_of_range->num_points();
  out_of_range->AddFace({draco::PointIndex(0), draco::PointIndex(1), draco::PointIndex(n + 5)});
  auto out_of_range_refused = hfdraco::MakeReferenceSurface(*out_of_range);
  ASSERT_FALSE(out_of_range_refused.ok());
  const std::string message = out_of_range_refused.status().error_msg_string();
  EXPECT_NE(message.find("reference mesh: "), std::string::npos) << message;
  EXPECT_NE(message.find("out of range"), std::string::npos) << message;
  std::unique_ptr<draco::Mesh> with_nan = hftest::MakeTorusMesh(8, 4, false, false);
  const float nan_xyz[3] = {std::nanf(""), 0.f, 0.f};
  draco::PointAttribute *position =
      with_nan->attribute(with_nan->GetNamedAttributeId(draco::GeometryAttribute::POSITION));
  position->SetAttributeValue(position->mapped_index(draco::PointIndex(3)), nan_xyz);
  auto nan_refused = hfdraco::MakeReferenceSurface(*with_nan);
  ASSERT_FALSE(nan_refused.ok());
  EXPECT_NE(nan_refused.status().error_msg_string().find("non-finite"), std::string::npos)
      << nan_refused.status().error_msg_string();
}

// -psnr with faces targets e_mesh_sym, as hfdraco_metrics measures it against the mesh: the
// decoded points to the triangles, and the vertices to the decoded points' MLS surface.
TEST(HeightFieldCodecMesh, PsnrTargetIsMetInEMeshSym) {
  const std::unique_ptr<draco::Mesh> mesh = hftest::MakeTorusMesh(96, 48, false, false);
  hfdraco::HeightFieldEncoderOptions o;
  o.target_psnr = 72.0;
  hfdraco::HeightFieldEncodeReport report;
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(hfdraco::EncodeHeightField(*mesh, o, &buffer, &report).ok());
  EXPECT_TRUE(report.points_against_mesh);
  auto decoded = hfdraco::DecodeBuffer(buffer.data(), buffer.size());
  ASSERT_TRUE(decoded.ok());
  const hf::TriangleMesh reference = hfdraco::ExtractTriangleMesh(*mesh).value();
  hf::MetricsOptions options;
  options.original_mesh = &reference;
  const auto e = hf::ComputeGeometryErrors(
      hfdraco::ExtractPositions(*mesh).value(),
      hfdraco::ExtractPositions(*decoded.value()).value(), options);
  ASSERT_TRUE(e.ok()) << e.status().message();
  ASSERT_TRUE(e.value().has_mesh);
  // The encoder measures on subsamples: a few tenths of a dB either way.
  EXPECT_GE(e.value().e_mesh_sym_psnr, 71.7);
  EXPECT_LE(e.value().e_mesh_sym_psnr, 75.0);
  if (report.target_met) {
    EXPECT_NEAR(e.value().e_mesh_sym_units, report.psnr_metric_units,
                0.1 * report.psnr_metric_units);
  }
}

// -scale auto: at a high rate a denser grid than one cell per input point is chosen when it
// measures better. A torus meshed 32 x 144 is sampled 10x finer around its tube than along
// it, so one cell per vertex leaves the long faces undersampled (e_mesh_sym 16 units at
// scale 1, 4 at scale 6). The file meets the target; at 2 bpp the grid stays at one cell
// per point.
TEST(HeightFieldCodecMesh, GridDensityIsChosenByTheRate) {
  const std::unique_ptr<draco::Mesh> mesh = hftest::MakeTorusMesh(32, 144, false, false);
  const hf::TriangleMesh reference = hfdraco::ExtractTriangleMesh(*mesh).value();
  const hf::PointList vertices = hfdraco::ExtractPositions(*mesh).value();
  auto encode = [&](double bpp, double scale, hfdraco::HeightFieldEncodeReport *report) {
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = bpp;
    o.sampling_scale = scale;
    draco::EncoderBuffer buffer;
    EXPECT_TRUE(hfdraco::EncodeHeightField(*mesh, o, &buffer, report).ok());
    auto decoded = hfdraco::DecodeBuffer(buffer.data(), buffer.size());
    EXPECT_TRUE(decoded.ok());
    hf::MetricsOptions options;
    options.original_mesh = &reference;
    const auto e = hf::ComputeGeometryErrors(
        vertices, hfdraco::ExtractPositions(*decoded.value()).value(), options);
    EXPECT_TRUE(e.ok());
    return e.ok() ? e.value().e_mesh_sym_units : 1e9;
  };
  hfdraco::HeightFieldEncodeReport automatic, single, low;
  const double e_auto = encode(8.0, 0.0, &automatic);
  const double e_single = encode(8.0, 1.0, &single);
  EXPECT_GE(automatic.sampling_scale, 2.0);
  EXPECT_LT(e_auto, e_single);
  EXPECT_TRUE(automatic.target_met);
  EXPECT_LE(automatic.file_bytes, size_t(8.0 * vertices.size() / 8));
  // Below 3 bpp a sparser grid: fewer, better-coded heights beat a cell per point.
  hfdraco::HeightFieldEncodeReport low_single;
  const double e_low = encode(1.0, 0.0, &low);
  const double e_low_single = encode(1.0, 1.0, &low_single);
  EXPECT_LT(low.sampling_scale, 1.0);
  EXPECT_GE(low.scales_tried, 2u);
  EXPECT_LT(e_low, e_low_single);
  EXPECT_TRUE(low.target_met);
}

// measure_all_errors = false measures only the figure the encode needs (the searched one, or
// the one targeted): the same file, the same figure, the other left 0. Without a report to
// carry them the figures are not measured either, and the file is still the same.
TEST_F(HeightFieldCodec, OnlyTheNeededErrorIsMeasuredWhenAsked) {
  for (const bool psnr_target : {false, true}) {
    SCOPED_TRACE(psnr_target ? "PSNR target" : "searched grid density");
    hfdraco::HeightFieldEncoderOptions o;
    o.compression_level = 3;  // the grid search, without the trials
    if (psnr_target) o.target_psnr = 68.0;
    hfdraco::HeightFieldEncodeReport all, needed;
    const std::string all_bytes = Encode(*cloud_, o, &all);
    o.measure_all_errors = false;
    const std::string needed_bytes = Encode(*cloud_, o, &needed);
    EXPECT_EQ(all_bytes, needed_bytes);
    EXPECT_EQ(Encode(*cloud_, o), all_bytes);
    EXPECT_GT(all.measured_e_rms_units, 0);
    EXPECT_GT(all.measured_points_units, 0);
    EXPECT_EQ(needed.measured_e_rms_units, 0);
    EXPECT_EQ(needed.measured_points_units, all.measured_points_units);
    EXPECT_EQ(needed.psnr_metric_units, all.psnr_metric_units);
    EXPECT_EQ(needed.target_met, all.target_met);
  }
  // With the trials (the default level) the same file again, its figures left 0 where no
  // other finalist was compared with it.
  hfdraco::HeightFieldEncoderOptions o;
  hfdraco::HeightFieldEncodeReport all, needed;
  const std::string all_bytes = Encode(*cloud_, o, &all);
  o.measure_all_errors = false;
  EXPECT_EQ(Encode(*cloud_, o, &needed), all_bytes);
  EXPECT_GT(all.measured_points_units, 0);
  EXPECT_EQ(needed.measured_e_rms_units, 0);
  EXPECT_TRUE(needed.measured_points_units == 0 ||
              needed.measured_points_units == all.measured_points_units);
}

// -cl sets how much of the grid search and the trials run: 7 (the default) all of it, 1-3
// the same search without the trials, 0 the first grid density only. Each level meets the
// target and decodes; the levels that search choose the same density.
TEST_F(HeightFieldCodec, CompressionLevelSetsTheSearchAndTheTrials) {
  struct Run {
    hfdraco::HeightFieldEncodeReport report;
    std::string bytes;
    int trial_lines = 0, runner_up_lines = 0;
  };
  auto encode = [&](int level) {
    Run run;
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = 1.5;
    o.compression_level = level;
    o.log = [&run](const std::string &line) {
      if (line.rfind("  point layer:", 0) == 0 || line.rfind("  wavelet levels:", 0) == 0)
        ++run.trial_lines;
      if (line.find("with the trials") != std::string::npos) ++run.runner_up_lines;
    };
    run.bytes = Encode(*cloud_, o, &run.report);
    EXPECT_TRUE(run.report.target_met) << "cl " << level;
    EXPECT_LE(8.0 * run.bytes.size() / cloud_->num_points(), 1.5) << "cl " << level;
    EXPECT_EQ(Decode(run.bytes).size(), run.report.output_points) << "cl " << level;
    // A search reports both figures, also where the search's one is reused for the file.
    if (level > 0) {
      EXPECT_GT(run.report.measured_e_rms_units, 0) << "cl " << level;
      EXPECT_GT(run.report.measured_points_units, 0) << "cl " << level;
    }
    return run;
  };
  const Run full = encode(7), fewer = encode(5), untried = encode(3), single = encode(0);
  EXPECT_GE(full.report.scales_tried, 2u);
  EXPECT_GT(full.trial_lines, 0);
  EXPECT_EQ(fewer.runner_up_lines, 0);
  EXPECT_GT(fewer.trial_lines, 0);
  EXPECT_EQ(untried.trial_lines, 0);
  EXPECT_EQ(untried.report.scales_tried, full.report.scales_tried);
  EXPECT_EQ(untried.report.sampling_scale, full.report.sampling_scale);
  EXPECT_EQ(single.trial_lines, 0);
  EXPECT_EQ(single.report.scales_tried, 1u);
  // Level 0 encodes the search's first step: a quarter of the bits per point below 3 bpp,
  // the ladder step nearest 0.375 here.
  EXPECT_EQ(single.report.sampling_scale, 0.35);
  // A given grid density runs the level's trials too: level 3 at the density it chose is its
  // own file.
  {
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = 1.5;
    o.compression_level = 3;
    o.sampling_scale = untried.report.sampling_scale;
    int trial_lines = 0;
    o.log = [&trial_lines](const std::string &line) {
      if (line.rfind("  wavelet levels:", 0) == 0) ++trial_lines;
    };
    EXPECT_EQ(Encode(*cloud_, o), untried.bytes);
    EXPECT_EQ(trial_lines, 0);
  }
  // Without a runner-up the trials of level 5 are level 7's.
  if (full.runner_up_lines == 0) {
    EXPECT_EQ(fewer.bytes, full.bytes);
  }
  hfdraco::HeightFieldEncoderOptions bad;
  bad.compression_level = 11;
  draco::EncoderBuffer buffer;
  const draco::Status status = hfdraco::EncodeHeightField(*cloud_, bad, &buffer, nullptr);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.error_msg_string().find("compression level"), std::string::npos);
}

TEST_F(HeightFieldCodec, OutputIsDeterministicForAnyThreadCount) {
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 1.5;
  o.threads = 1;
  const std::string one = Encode(*cloud_, o);
  o.threads = 2;
  const std::string two = Encode(*cloud_, o);
  const std::string again = Encode(*cloud_, o);
  EXPECT_EQ(one, two);
  EXPECT_EQ(two, again);
}

TEST_F(HeightFieldCodec, AllBitplanesReproducesTheResampledSurface) {
  hfdraco::HeightFieldEncoderOptions o;
  o.all_bitplanes = true;
  o.precompensation_iterations = 0;
  hfdraco::HeightFieldEncodeReport report;
  const hf::PointList decoded = Decode(Encode(*cloud_, o, &report));
  auto resampled = hfdraco::ResampleHeightFields(*cloud_, o);
  ASSERT_TRUE(resampled.ok());
  const hf::PointList reference = hfdraco::ExtractPositions(*resampled.value().points).value();
  // The patches' points, then the point layer's (the few input points no cell is near).
  ASSERT_EQ(decoded.size(), reference.size() + report.layer_points);
  EXPECT_LT(report.layer_points, reference.size() / 100);
  const double diagonal = hf::ComputeBoundingBox(*original_).diagonal();
  double worst = 0;
  for (size_t i = 0; i < reference.size(); ++i)
    worst = std::max(worst, (decoded[i] - reference[i]).norm());
  // The finest bit plane is about 2^-20 d_B; float32 output adds ~1e-7 relative.
  EXPECT_LT(worst, 4e-6 * diagonal);
}

TEST_F(HeightFieldCodec, ZeroPaddingVariantRoundTrips) {
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 2.0;
  o.zero_padding = true;
  const hf::PointList decoded = Decode(Encode(*cloud_, o));
  EXPECT_LT(ErrorUnits(*original_, decoded), 20.0);
}

TEST_F(HeightFieldCodec, StockDracoRejectsTheMethodCleanly) {
  hfdraco::HeightFieldEncoderOptions o;
  const std::string bytes = Encode(*cloud_, o);
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  draco::Decoder decoder;
  auto result = decoder.DecodePointCloudFromBuffer(&buffer);
  ASSERT_FALSE(result.ok());
  EXPECT_NE(result.status().error_msg_string().find("Unsupported encoding method"),
            std::string::npos);
}

TEST_F(HeightFieldCodec, TruncatedFilesGiveAnErrorOrADecodeNeverACrash) {
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 1.0;
  const std::string bytes = Encode(*cloud_, o);
  size_t decoded = 0;
  for (size_t length = 0; length < bytes.size(); length += 1 + length / 64) {
    auto result = hfdraco::DecodeBuffer(bytes.data(), length);
    if (result.ok()) {
      ++decoded;
    } else {
      EXPECT_FALSE(result.status().error_msg_string().empty()) << "length " << length;
    }
  }
  // Cutting the header or the masks must fail.
  EXPECT_FALSE(hfdraco::DecodeBuffer(bytes.data(), 40).ok());
  (void)decoded;
}

// Every attribute value of every point, as bytes: equal clouds decode to equal strings.
std::string DecodedBytes(const std::string &bytes, size_t length, int threads) {
  auto decoded = hfdraco::DecodeBuffer(bytes.data(), length, threads);
  EXPECT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
  if (!decoded.ok()) return {};
  const draco::PointCloud &pc = *decoded.value();
  std::string out;
  for (int a = 0; a < pc.num_attributes(); ++a) {
    const draco::PointAttribute *att = pc.attribute(a);
    for (uint32_t i = 0; i < pc.num_points(); ++i) {
      const uint8_t *value = att->GetAddress(att->mapped_index(draco::PointIndex(i)));
      out.append(reinterpret_cast<const char *>(value), static_cast<size_t>(att->byte_stride()));
    }
  }
  return out;
}

TEST_F(HeightFieldCodec, DecodeIsTheSameForEveryThreadCount) {
  // The decoder runs the per-patch work (wavelet layouts, tarp states, inverse transforms,
  // points) on several threads: the points must not depend on how many.
  for (const bool zero_padding : {false, true}) {
    SCOPED_TRACE(zero_padding ? "zero padding" : "shape-adaptive");
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = 2.0;
    o.zero_padding = zero_padding;
    const std::string bytes = Encode(*cloud_, o);
    const std::string one = DecodedBytes(bytes, bytes.size(), 1);
    ASSERT_GT(one.size(), 1000u);
    EXPECT_TRUE(one == DecodedBytes(bytes, bytes.size(), 0)) << "all cores";
    for (const int threads : {2, 3, 8}) {
      EXPECT_TRUE(one == DecodedBytes(bytes, bytes.size(), threads)) << threads << " threads";
    }
    // A cut tarp stream takes the decoder's other path (decode, then decode the accepted
    // units again).
    const size_t cut = bytes.size() - bytes.size() / 5;
    const std::string cut_one = DecodedBytes(bytes, cut, 1);
    ASSERT_EQ(cut_one.size(), one.size());
    EXPECT_FALSE(cut_one == one);
    for (const int threads : {2, 8}) {
      EXPECT_TRUE(cut_one == DecodedBytes(bytes, cut, threads)) << threads << " threads, cut";
    }
  }
}

TEST_F(HeightFieldCodec, CorruptedFilesNeverCrash) {
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 1.0;
  const std::string bytes = Encode(*cloud_, o);
  std::mt19937 rng(5);
  for (int trial = 0; trial < 300; ++trial) {
    std::string damaged = bytes;
    const int flips = 1 + trial % 4;
    for (int f = 0; f < flips; ++f) damaged[rng() % damaged.size()] ^= static_cast<char>(1 << (rng() % 8));
    auto result = hfdraco::DecodeBuffer(damaged.data(), damaged.size());
    if (result.ok()) {
      // Whatever decodes is a well-formed cloud.
      const draco::PointCloud &pc = *result.value();
      EXPECT_NE(pc.GetNamedAttribute(draco::GeometryAttribute::POSITION), nullptr);
    }
  }
}

TEST(HeightFieldAttributes, NormalsAndColoursReachTheDecodedPoints) {
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.03);
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(sphere.points, sphere.normals);
  hftest::AddColours(pc.get(), [&](uint32_t i) {
    return std::array<uint8_t, 3>{static_cast<uint8_t>(sphere.points[i].x() > 0 ? 255 : 0),
                                  static_cast<uint8_t>(sphere.points[i].y() > 0 ? 200 : 10), 7};
  });
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 12.0;  // normals and colours cost bits of their own
  // Colours as the nearest input point's, by Draco's coder (the grid's are test_colour_coding).
  o.colour_codec = hfdraco::HeightFieldEncoderOptions::ColourCodec::kDraco;
  const std::string bytes = Encode(*pc, o);
  auto decoded = hfdraco::DecodeBuffer(bytes.data(), bytes.size());
  ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
  const draco::PointCloud &out = *decoded.value();
  const draco::PointAttribute *normals = out.GetNamedAttribute(draco::GeometryAttribute::NORMAL);
  const draco::PointAttribute *colours = out.GetNamedAttribute(draco::GeometryAttribute::COLOR);
  ASSERT_NE(normals, nullptr);
  ASSERT_NE(colours, nullptr);
  const hf::PointList positions = hfdraco::ExtractPositions(out).value();
  size_t wrong_colour = 0;
  double worst_normal = 1.0;
  for (uint32_t i = 0; i < out.num_points(); ++i) {
    float n[3];
    normals->GetValue(normals->mapped_index(draco::PointIndex(i)), n);
    worst_normal = std::min(worst_normal, hf::Vec3(n[0], n[1], n[2]).dot(positions[i].normalized()));
    uint8_t c[3];
    colours->GetValue(colours->mapped_index(draco::PointIndex(i)), c);
    // Away from the colour boundaries the nearest input point has the same colour.
    const hf::Vec3 &p = positions[i];
    if (std::abs(p.x()) > 0.1 && std::abs(p.y()) > 0.1) {
      wrong_colour += c[0] != (p.x() > 0 ? 255 : 0) || c[1] != (p.y() > 0 ? 200 : 10) || c[2] != 7;
    }
  }
  EXPECT_EQ(wrong_colour, 0u);
  EXPECT_GT(worst_normal, 0.95);  // 8-bit quantized normals of a sphere
}

// A cloud handed over (its positions freed once read) gives the same file, with the other
// attributes carried or coded on the grid; a null cloud is an error.
TEST(HeightFieldAttributes, HandedOverCloudGivesTheSameFile) {
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.04);
  auto make = [&]() {
    std::unique_ptr<draco::PointCloud> pc =
        hftest::MakeDracoPointCloud(sphere.points, sphere.normals);
    hftest::AddColours(pc.get(), [&](uint32_t i) {
      return std::array<uint8_t, 3>{static_cast<uint8_t>(100 + 100 * sphere.points[i].x()),
                                    static_cast<uint8_t>(sphere.points[i].y() > 0 ? 200 : 10), 7};
    });
    return pc;
  };
  for (const auto codec : {hfdraco::HeightFieldEncoderOptions::ColourCodec::kDraco,
                           hfdraco::HeightFieldEncoderOptions::ColourCodec::kHeightField}) {
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = 12.0;
    o.colour_codec = codec;
    const std::string expected = Encode(*make(), o);
    draco::EncoderBuffer buffer;
    const draco::Status status = hfdraco::EncodeHeightField(make(), o, &buffer);
    ASSERT_TRUE(status.ok()) << status.error_msg_string();
    EXPECT_EQ(std::string(buffer.data(), buffer.size()), expected);
  }
  draco::EncoderBuffer buffer;
  const draco::Status null_input =
      hfdraco::EncodeHeightField(std::unique_ptr<draco::PointCloud>(), {}, &buffer);
  EXPECT_FALSE(null_input.ok());
  EXPECT_NE(null_input.error_msg_string().find("no point cloud"), std::string::npos);
}

// Points that are no surface: a plane with isolated points above it and a colour per point.
// The patches carry the plane, the point layer the isolated points, each with its own colour;
// at 8 bpp none is left out, and the report's counts add up.
TEST(HeightFieldPointLayer, PointsOffTheSurfaceGoToTheLayer) {
  const hftest::SampledSurface plane = hftest::SamplePlane(1.0, 0.01, 0.0);
  hf::PointList points = plane.points;
  const size_t surface_points = points.size();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  constexpr size_t kIsolated = 100;
  for (size_t k = 0; k < kIsolated; ++k) points.emplace_back(u(rng), u(rng), 0.1 + 0.9 * u(rng));
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(points, {});
  hftest::AddColours(pc.get(), [&](uint32_t i) {
    return std::array<uint8_t, 3>{static_cast<uint8_t>(i < surface_points ? 0 : 255), 0, 0};
  });
  for (double bpp : {1.0, 8.0}) {
    hfdraco::HeightFieldEncoderOptions o;
    o.bits_per_point = bpp;
    o.colour_codec = hfdraco::HeightFieldEncoderOptions::ColourCodec::kDraco;  // exact colours
    hfdraco::HeightFieldEncodeReport report;
    const std::string bytes = Encode(*pc, o, &report);
    EXPECT_TRUE(report.target_met) << bpp;
    EXPECT_LE(8.0 * bytes.size(), bpp * points.size()) << bpp;
    EXPECT_EQ(report.container_bits + report.stream_header_bits + report.patch_header_bits +
                  report.mask_bits + report.layer_bits + report.wavelet_header_bits +
                  report.wavelet_bits,
              8 * bytes.size());
    // Many isolated points are farther than a cell from the patches' surface (others the
    // partition gathers into patches of scattered points).
    EXPECT_GE(report.uncovered_points, kIsolated / 3) << bpp;
    EXPECT_LE(report.layer_points + report.left_out_points, report.uncovered_points);
    EXPECT_GT(report.layer_points, 0u) << bpp;
    auto decoded_or = hfdraco::DecodeBuffer(bytes.data(), bytes.size());
    ASSERT_TRUE(decoded_or.ok()) << decoded_or.status().error_msg_string();
    const draco::PointCloud &out = *decoded_or.value();
    ASSERT_EQ(out.num_points(), report.output_points);
    if (bpp < 8.0) continue;
    EXPECT_LE(report.uncovered_points, kIsolated + surface_points / 50);
    EXPECT_GE(static_cast<double>(out.num_points()), 0.98 * points.size());
    // The layer's points follow the patches' points: each is an input point to within half a
    // cell's diagonal, with that point's colour.
    const hf::PointList positions = hfdraco::ExtractPositions(out).value();
    const draco::PointAttribute *colours = out.GetNamedAttribute(draco::GeometryAttribute::COLOR);
    ASSERT_NE(colours, nullptr);
    ASSERT_GT(report.layer_step, 0.0);
    const hf::KdTree3 input_tree(points);
    for (size_t i = positions.size() - report.layer_points; i < positions.size(); ++i) {
      const hf::Neighbour nb = input_tree.Nearest(positions[i]);
      ASSERT_LE(std::sqrt(nb.sq_dist), 0.87 * report.layer_step + 1e-6) << i;
      uint8_t c[3];
      colours->GetValue(colours->mapped_index(draco::PointIndex(static_cast<uint32_t>(i))), c);
      EXPECT_EQ(c[0], nb.index < surface_points ? 0 : 255) << i;
    }
    // The isolated points come back: in the layer, or on a patch made of scattered points
    // whose surface passes near them.
    const hf::KdTree3 decoded_tree(positions);
    size_t reproduced = 0;
    for (size_t k = surface_points; k < points.size(); ++k)
      reproduced += std::sqrt(decoded_tree.Nearest(points[k]).sq_dist) <= 0.02;
    EXPECT_GE(reproduced, kIsolated / 2);
  }
}

TEST(HeightFieldErrors, BadInputsGiveClearErrors) {
  hfdraco::HeightFieldEncoderOptions o;
  draco::EncoderBuffer buffer;
  // Empty cloud.
  draco::PointCloud empty;
  draco::Status status = hfdraco::EncodeHeightField(empty, o, &buffer);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.error_msg_string().find("empty"), std::string::npos);
  // NaN coordinate.
  hf::PointList pts = hftest::SampleSphere(1.0, 0.1).points;
  pts[3].x() = std::nan("");
  status = hfdraco::EncodeHeightField(*hftest::MakeDracoPointCloud(pts, {}), o, &buffer);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.error_msg_string().find("finite"), std::string::npos) << status.error_msg_string();
  // Three points.
  status = hfdraco::EncodeHeightField(
      *hftest::MakeDracoPointCloud({hf::Vec3(0, 0, 0), hf::Vec3(1, 0, 0), hf::Vec3(0, 1, 0)}, {}),
      o, &buffer);
  EXPECT_FALSE(status.ok());
  EXPECT_FALSE(status.error_msg_string().empty());
  // Conflicting targets.
  o.target_psnr = 70;
  o.target_bytes = 1000;
  status = hfdraco::EncodeHeightField(*TorusCloud(), o, &buffer);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.error_msg_string().find("only one"), std::string::npos);
}

}  // namespace

namespace {

// A unit square on a jittered grid with a round hole (centre (0.5, 0.5), radius 0.15) and a
// wavy top border y = 0.9 + 0.04 sin(10 x).
double WavyTop(double x) { return 0.9 + 0.04 * std::sin(10.0 * x); }

}  // namespace

// Open borders stay open: no decoded point lies inside the hole or past the outer border by
// more than half a sample spacing.
TEST(HeightFieldCodecBorders, HoleAndRaggedBorderStayOpen) {
  const double spacing = 0.01;
  const hftest::SampledSurface plane = hftest::SamplePlane(1.0, spacing, 0.0);
  hf::PointList points;
  for (const hf::Vec3 &p : plane.points) {
    if ((p.head<2>() - hf::Vec2(0.5, 0.5)).norm() < 0.15 || p.y() > WavyTop(p.x())) continue;
    // A gentle swell, so that the heights are not all zero.
    points.push_back(hf::Vec3(p.x(), p.y(), 0.05 * std::sin(3.0 * p.x())));
  }
  const auto cloud = hftest::MakeDracoPointCloud(points, {});
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 4;
  const hf::PointList decoded = Decode(Encode(*cloud, o));
  ASSERT_GT(decoded.size(), points.size() * 9 / 10);
  size_t beyond = 0;
  double worst = 0;
  for (const hf::Vec3 &q : decoded) {
    double outside = std::max({0.0, 0.15 - (q.head<2>() - hf::Vec2(0.5, 0.5)).norm(), -q.x(),
                               q.x() - 1.0, -q.y()});
    if (q.y() > WavyTop(q.x())) {
      double d = 1e9;
      for (int k = 0; k <= 4000; ++k)
        d = std::min(d, std::hypot(q.x() - k / 4000.0, q.y() - WavyTop(k / 4000.0)));
      outside = std::max(outside, d);
    }
    worst = std::max(worst, outside);
    beyond += outside > 0.5 * spacing;
  }
  EXPECT_EQ(beyond, 0u) << "worst " << worst / spacing << " spacings beyond the border";
  // Without the trim the same file does reach past the border (the test can fail).
  o.trim_borders = 0;
  const hf::PointList untrimmed = Decode(Encode(*cloud, o));
  double untrimmed_worst = 0;
  for (const hf::Vec3 &q : untrimmed)
    untrimmed_worst = std::max(untrimmed_worst, 0.15 - (q.head<2>() - hf::Vec2(0.5, 0.5)).norm());
  EXPECT_GT(untrimmed_worst, 0.5 * spacing);
}

// Bunny's holes: decoded points whose closest point on the original mesh lies on an open
// border are at most half a sample spacing (mean distance to the 3 nearest vertices) past it.
TEST(HeightFieldCodecBorders, BunnyHolesStayOpen) {
  const std::string path = hftest::ModelPath("bunny.ply");
  if (path.empty()) GTEST_SKIP() << "shared models not found (../shared/models)";
  auto read = hfdraco::ReadGeometryFile(path, {});
  ASSERT_TRUE(read.ok());
  const draco::Mesh *mesh = hfdraco::AsMesh(read.value().get());
  ASSERT_TRUE(mesh != nullptr && mesh->num_faces() > 0);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 4;
  const hf::PointList decoded = Decode(Encode(*mesh, o));
  const hf::TriangleMesh reference = hfdraco::ExtractTriangleMesh(*mesh).value();
  const auto distance = hf::TriangleMeshDistance::Build(reference).value();
  const hf::KdTree3 tree(reference.vertices);
  double spacing = 0;
  std::vector<hf::Neighbour> nb;
  for (const hf::Vec3 &v : reference.vertices) {
    tree.Knn(v, 4, &nb);
    spacing += (std::sqrt(nb[1].sq_dist) + std::sqrt(nb[2].sq_dist) + std::sqrt(nb[3].sq_dist)) / 3;
  }
  spacing /= reference.vertices.size();
  size_t past = 0, far_past = 0;
  for (const hf::Vec3 &q : decoded) {
    const hf::MeshClosestPoint cp = distance.ClosestPoint(q);
    if (!cp.beyond_border) continue;
    past += std::sqrt(cp.sq_distance) > 0.5 * spacing;
    far_past += std::sqrt(cp.sq_distance) > 1.0 * spacing;
  }
  // Measured: 2 of 35,740 points lie more than a spacing past (the half-spacing goal is not
  // met for them; see the closing note); before the trim it was 154 past half one.
  EXPECT_LE(far_past, 2u);
  EXPECT_LE(past, 6u) << "of " << decoded.size();
}

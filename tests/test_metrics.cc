// Geometry metrics: the paper's symmetric MLS error E_rms, MPEG D1/D2, Hausdorff, their error
// handling, and the hfdraco_metrics tool.
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "draco/io/point_cloud_io.h"
#include "hfcore/colour_metrics.h"
#include "hfcore/metrics.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

using hf::ComputeGeometryErrors;
using hf::GeometryErrors;
using hf::MetricsOptions;
using hf::PointList;
using hf::Vec3;

GeometryErrors Measure(const PointList &original, const PointList &decoded,
                       const MetricsOptions &options = MetricsOptions()) {
  const hf::StatusOr<GeometryErrors> result = ComputeGeometryErrors(original, decoded, options);
  EXPECT_TRUE(result.ok()) << result.status().message();
  return result.ok() ? result.value() : GeometryErrors();
}

PointList Shifted(const PointList &points, const Vec3 &shift) {
  PointList out = points;
  for (Vec3 &p : out) p += shift;
  return out;
}

TEST(Metrics, IdenticalSetsHaveZeroError) {
  // "Zero" for the MLS terms means within the projection tolerance (1e-6 kernel widths).
  const double spacing = 0.04;
  const PointList sphere = hftest::SampleSphere(1.0, spacing).points;
  const GeometryErrors e = Measure(sphere, sphere);
  EXPECT_EQ(e.original_points, sphere.size());
  EXPECT_EQ(e.decoded_points, sphere.size());
  EXPECT_LT(e.e_rms, 1e-5 * spacing);
  EXPECT_LT(e.e_units, 1e-2);
  EXPECT_GT(e.psnr, 130.0);
  EXPECT_EQ(e.d1_rms, 0.0);
  EXPECT_EQ(e.d2_rms, 0.0);
  EXPECT_EQ(e.hausdorff, 0.0);
  EXPECT_TRUE(std::isinf(e.d1_psnr));
  EXPECT_TRUE(std::isinf(e.d2_psnr));
  EXPECT_EQ(e.mls_failures_decoded, 0u);
  EXPECT_EQ(e.mls_failures_original, 0u);
}

TEST(Metrics, PlaneShiftedAlongNormal) {
  const double spacing = 0.01, shift = 0.2 * spacing;
  const PointList plane = hftest::SamplePlane(1.0, spacing, 0.0).points;
  const GeometryErrors e = Measure(plane, Shifted(plane, Vec3(0, 0, shift)));
  EXPECT_NEAR(e.rms_decoded_to_original, shift, 0.01 * shift);
  EXPECT_NEAR(e.rms_original_to_decoded, shift, 0.01 * shift);
  EXPECT_NEAR(e.e_rms, shift, 0.01 * shift);
  EXPECT_NEAR(e.d1_rms, shift, 0.01 * shift);  // the nearest point is the shifted twin
  EXPECT_NEAR(e.d2_rms, shift, 0.01 * shift);  // the whole error is along the normal
  EXPECT_NEAR(e.hausdorff, shift, 0.01 * shift);
  const double diagonal = std::sqrt(2.0);  // bbox of the unit square, z extent 0
  EXPECT_NEAR(e.bbox_diagonal, diagonal, 0.02);
  EXPECT_NEAR(e.e_units, e.e_rms / (1e-4 * e.bbox_diagonal), 1e-9);
  EXPECT_NEAR(e.psnr, 20.0 * std::log10(e.bbox_diagonal / e.e_rms), 1e-9);
  EXPECT_NEAR(e.d1_psnr, 20.0 * std::log10(e.bbox_diagonal / e.d1_rms), 1e-9);
}

// Tangential displacement moves every point off its twin but not off the surface: E_rms and
// D2 stay (near) zero while D1 does not.
TEST(Metrics, TangentialShiftSeparatesD1FromD2) {
  const double spacing = 0.01;
  const PointList plane = hftest::SamplePlane(1.0, spacing, 0.0).points;
  const GeometryErrors e = Measure(plane, Shifted(plane, Vec3(0.3 * spacing, 0, 0)));
  EXPECT_LT(e.e_rms, 1e-9);
  EXPECT_LT(e.d2_rms, 1e-9);
  EXPECT_GT(e.d1_rms, 0.1 * spacing);
  EXPECT_LT(e.d1_rms, 0.31 * spacing);
}

// A curved case: a sphere of radius R + d, sampled differently, against a sphere of radius R.
TEST(Metrics, ConcentricSpheresDifferingInRadius) {
  const double d = 0.004;
  const PointList original = hftest::SampleSphere(1.0, 0.03).points;
  const PointList decoded = hftest::SampleSphere(1.0 + d, 0.035).points;
  const GeometryErrors e = Measure(original, decoded);
  EXPECT_NEAR(e.rms_decoded_to_original, d, 0.01 * d);
  EXPECT_NEAR(e.rms_original_to_decoded, d, 0.01 * d);
  EXPECT_NEAR(e.e_rms, d, 0.01 * d);
  EXPECT_NEAR(e.d2_rms, d, 0.1 * d);  // chord/plane approximation of the sphere
  EXPECT_GT(e.d1_rms, d);             // different samplings: point-to-point exceeds the surface gap
}

// Half of the original points kept plus a far outlier patch: the decoded->original term is
// large, the other one is not, and E_rms is their maximum.
TEST(Metrics, BothDirectionsAreMeasured) {
  const double spacing = 0.01;
  const PointList plane = hftest::SamplePlane(1.0, spacing, 0.0).points;
  PointList decoded;
  for (size_t i = 0; i < plane.size(); i += 2) decoded.push_back(plane[i]);
  const size_t kept = decoded.size();
  for (int i = 0; i < 10; ++i) {
    for (int j = 0; j < 10; ++j) decoded.emplace_back(0.3 + 0.01 * i, 0.3 + 0.01 * j, 0.5);
  }
  const GeometryErrors e = Measure(plane, decoded);
  const double expected_outlier_term = std::sqrt(100.0 / (kept + 100.0)) * 0.5;
  EXPECT_NEAR(e.rms_decoded_to_original, expected_outlier_term, 0.02 * expected_outlier_term);
  EXPECT_LT(e.rms_original_to_decoded, 1e-6);
  EXPECT_EQ(e.e_rms, e.rms_decoded_to_original);
  EXPECT_GT(e.d1_mse_decoded_to_original, 100.0 * e.d1_mse_original_to_decoded);
  EXPECT_GT(e.d1_mse_original_to_decoded, 0.0);  // dropped points are missing
  EXPECT_NEAR(e.d1_rms, std::sqrt(e.d1_mse_decoded_to_original), 1e-12);
  EXPECT_NEAR(e.hausdorff, 0.5, 0.01);
  EXPECT_EQ(e.hausdorff, e.hausdorff_decoded_to_original);
  EXPECT_LT(e.hausdorff_original_to_decoded, 2.0 * spacing);

  // Swapping the roles swaps the one-sided terms exactly (d_B changes, the distances do not).
  const GeometryErrors swapped = Measure(decoded, plane);
  EXPECT_EQ(swapped.rms_original_to_decoded, e.rms_decoded_to_original);
  EXPECT_EQ(swapped.rms_decoded_to_original, e.rms_original_to_decoded);
  EXPECT_EQ(swapped.hausdorff, e.hausdorff);
}

TEST(Metrics, RawPointSamplingIncludesRoughness) {
  // Against itself a noisy set scores 0 with surface samples, but its raw points sit off their
  // own MLS surface by a fraction of the noise.
  const PointList noisy = hftest::SamplePlane(1.0, 0.01, 0.001).points;
  const GeometryErrors surface_samples = Measure(noisy, noisy);
  MetricsOptions raw;
  raw.mls_sampling = hf::MlsSampling::kRawPoints;
  const GeometryErrors raw_points = Measure(noisy, noisy, raw);
  EXPECT_LT(surface_samples.e_rms, 1e-5 * 0.01);
  EXPECT_GT(raw_points.e_rms, 0.3 * 0.001);
  EXPECT_LT(raw_points.e_rms, 0.001);
}

TEST(Metrics, SampledOnceMeasuresTheSame) {
  // An encoder measures many candidates against one original: its samples, made once, must
  // give RmsSurfaceDistance's value exactly, for both samplings and with a stride.
  const PointList noisy = hftest::SamplePlane(1.0, 0.01, 0.001).points;
  const PointList shifted = Shifted(noisy, Vec3(0, 0, 0.002));
  const hf::MlsSurface from(noisy), to(shifted);
  for (hf::MlsSampling sampling : {hf::MlsSampling::kSurfaceSamples, hf::MlsSampling::kRawPoints}) {
    for (size_t max_samples : {size_t(0), size_t(1000)}) {
      size_t failures_direct = 7, failures_sampled = 7;
      const double direct =
          hf::RmsSurfaceDistance(from, to, sampling, 2, &failures_direct, max_samples);
      const hf::SurfaceSampleSet samples = hf::SampleSurface(from, sampling, 1, max_samples);
      if (max_samples == 0) {
        EXPECT_EQ(samples.samples.size(), noisy.size());
      } else {
        EXPECT_LE(samples.samples.size(), max_samples);
        EXPECT_GT(samples.samples.size(), max_samples / 2);
      }
      const double sampled = hf::RmsSampleDistance(samples, to, 2, &failures_sampled);
      EXPECT_EQ(direct, sampled);  // bit for bit
      EXPECT_EQ(failures_direct, failures_sampled);
      EXPECT_GT(sampled, 0.5 * 0.002);
    }
  }
  EXPECT_EQ(hf::RmsSampleDistance(hf::SurfaceSampleSet(), to, 1), 0.0);
}

TEST(Metrics, GivenNormalsAreUsedForD2) {
  const double spacing = 0.01, shift = 0.2 * spacing;
  const PointList plane = hftest::SamplePlane(1.0, spacing, 0.0).points;
  const PointList tilted(plane.size(), Vec3(1, 0, 1));  // 45 degrees, not unit length
  MetricsOptions options;
  options.original_normals = &tilted;
  options.decoded_normals = &tilted;
  const GeometryErrors e = Measure(plane, Shifted(plane, Vec3(0, 0, shift)), options);
  EXPECT_NEAR(e.d2_rms, shift / std::sqrt(2.0), 1e-3 * shift);
  EXPECT_NEAR(e.e_rms, shift, 0.01 * shift);  // the MLS terms do not use normals
}

TEST(Metrics, ResultsDoNotDependOnThreadCount) {
  const PointList original = hftest::SampleTorus(1.0, 0.3, 0.05).points;
  PointList decoded = original;
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.002);
  for (Vec3 &p : decoded) p += Vec3(noise(rng), noise(rng), noise(rng));
  MetricsOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const GeometryErrors a = Measure(original, decoded, one);
  const GeometryErrors b = Measure(original, decoded, two);
  EXPECT_EQ(a.e_rms, b.e_rms);
  EXPECT_EQ(a.rms_original_to_decoded, b.rms_original_to_decoded);
  EXPECT_EQ(a.d1_rms, b.d1_rms);
  EXPECT_EQ(a.d2_rms, b.d2_rms);
  EXPECT_EQ(a.hausdorff, b.hausdorff);
  EXPECT_GT(a.e_rms, 0.0);
  // Gaussian noise of 0.002 per axis: point-to-plane ~0.002 before MLS smoothing.
  EXPECT_LT(a.e_rms, a.d2_rms);
}

TEST(Metrics, OnlyMpegOrOnlyMls) {
  const PointList plane = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  const PointList shifted = Shifted(plane, Vec3(0, 0, 0.001));
  MetricsOptions mpeg_only;
  mpeg_only.compute_mls = false;
  const GeometryErrors m = Measure(plane, shifted, mpeg_only);
  EXPECT_EQ(m.e_rms, 0.0);
  EXPECT_NEAR(m.d2_rms, 0.001, 1e-6);
  MetricsOptions mls_only;
  mls_only.compute_mpeg = false;
  const GeometryErrors l = Measure(plane, shifted, mls_only);
  EXPECT_EQ(l.d1_rms, 0.0);
  EXPECT_NEAR(l.e_rms, 0.001, 1e-5);
}

TEST(Metrics, BadInputGivesClearErrors) {
  const PointList plane = hftest::SamplePlane(1.0, 0.05, 0.0).points;
  const PointList empty;
  auto message = [](const PointList &a, const PointList &b,
                    const MetricsOptions &options = MetricsOptions()) {
    const hf::StatusOr<GeometryErrors> r = ComputeGeometryErrors(a, b, options);
    EXPECT_FALSE(r.ok());
    EXPECT_EQ(r.status().code(), hf::Status::kInvalidArgument);
    return r.status().message();
  };
  EXPECT_NE(message(empty, plane).find("original point set is empty"), std::string::npos);
  EXPECT_NE(message(plane, empty).find("decoded point set is empty"), std::string::npos);

  PointList with_nan = plane;
  with_nan[7].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(message(plane, with_nan).find("decoded point 7 has a non-finite"), std::string::npos);
  PointList with_inf = plane;
  with_inf[3].x() = std::numeric_limits<double>::infinity();
  EXPECT_NE(message(with_inf, plane).find("original point 3"), std::string::npos);

  const PointList coincident(10, Vec3(1, 2, 3));
  EXPECT_NE(message(coincident, plane).find("zero diagonal"), std::string::npos);

  const PointList wrong_count(3, Vec3(0, 0, 1));
  MetricsOptions options;
  options.decoded_normals = &wrong_count;
  EXPECT_NE(message(plane, plane, options).find("decoded normals: 3 given"), std::string::npos);
}

// A single decoded point is legal: its surface cannot be fitted, so it counts point-to-point.
TEST(Metrics, TinyDecodedSetFallsBackToPointDistances) {
  const PointList plane = hftest::SamplePlane(1.0, 0.05, 0.0).points;
  const PointList one = {Vec3(0.5, 0.5, 0.1)};
  const GeometryErrors e = Measure(plane, one);
  EXPECT_GT(e.mls_failures_decoded + e.mls_failures_original, 0u);
  EXPECT_TRUE(std::isfinite(e.e_rms));
  EXPECT_GT(e.rms_original_to_decoded, 0.1);
  EXPECT_NEAR(e.hausdorff_decoded_to_original, 0.1, 0.03);
}

// --- Colour PSNR (hfcore/colour_metrics.h) ---

// A gradient in R and B over the plane, a checkerboard in G.
PointList PlaneColours(const PointList &points) {
  PointList rgb(points.size());
  for (size_t i = 0; i < points.size(); ++i) {
    const bool dark = (static_cast<int>(std::floor(points[i].x() * 8)) +
                       static_cast<int>(std::floor(points[i].y() * 8))) % 2 == 0;
    rgb[i] = Vec3(240.0 * points[i].x(), dark ? 40.0 : 200.0, 240.0 * points[i].y());
  }
  return rgb;
}

TEST(ColourMetrics, Bt709AndExactErrors) {
  // White and black are Y = 255 / 0 with neutral chroma; pure red has Cr = 255.5 - 0.5.
  EXPECT_NEAR(hf::Bt709YCbCr(Vec3(255, 255, 255))[0], 255.0, 1e-9);
  EXPECT_NEAR(hf::Bt709YCbCr(Vec3(255, 255, 255))[1], 128.0, 1e-9);
  EXPECT_NEAR(hf::Bt709YCbCr(Vec3(0, 0, 0))[2], 128.0, 1e-9);
  EXPECT_NEAR(hf::Bt709YCbCr(Vec3(255, 0, 0))[2], 255.5, 1e-3);

  const PointList plane = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  const PointList rgb = PlaneColours(plane);
  auto same = hf::ComputeColourErrors(plane, rgb, plane, rgb, 2);
  ASSERT_TRUE(same.ok()) << same.status().message();
  for (double psnr : same.value().psnr) EXPECT_TRUE(std::isinf(psnr) && psnr > 0);

  // Grey shift by 5 on every channel: Y off by 5, chroma unchanged; PSNR 10 log10(255^2/25).
  PointList brighter = rgb;
  for (Vec3 &c : brighter) c += Vec3(5, 5, 5);
  auto shifted = hf::ComputeColourErrors(plane, rgb, plane, brighter, 2);
  ASSERT_TRUE(shifted.ok());
  EXPECT_NEAR(shifted.value().mse_decoded_to_original[0], 25.0, 1e-9);
  EXPECT_NEAR(shifted.value().mse_original_to_decoded[0], 25.0, 1e-9);
  EXPECT_NEAR(shifted.value().psnr[0], 10.0 * std::log10(255.0 * 255.0 / 25.0), 1e-9);
  // (chroma differs by rounding only: the Y weights do not sum to 1 exactly in binary)
  EXPECT_GT(shifted.value().psnr[1], 200.0);
  EXPECT_GT(shifted.value().psnr[2], 200.0);

  // Nearest neighbours, both ways: a decoded set of every other point keeps its colours
  // exactly (decoded -> original is 0), but the originals it lacks see a neighbour's colour.
  PointList half, half_rgb;
  for (size_t i = 0; i < plane.size(); i += 2) {
    half.push_back(plane[i] + Vec3(0, 0, 1e-4));
    half_rgb.push_back(rgb[i]);
  }
  auto sub = hf::ComputeColourErrors(plane, rgb, half, half_rgb, 2);
  ASSERT_TRUE(sub.ok());
  EXPECT_EQ(sub.value().mse_decoded_to_original[0], 0.0);
  EXPECT_GT(sub.value().mse_original_to_decoded[0], 0.0);
  EXPECT_LT(sub.value().psnr[0], 60.0);
  // The same for any thread count.
  auto one = hf::ComputeColourErrors(plane, rgb, half, half_rgb, 1);
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(one.value().psnr, sub.value().psnr);
}

TEST(ColourMetrics, BadInputGivesClearErrors) {
  const PointList plane = hftest::SamplePlane(1.0, 0.05, 0.0).points;
  const PointList rgb = PlaneColours(plane);
  const PointList short_rgb(rgb.begin(), rgb.begin() + 10);
  auto mismatch = hf::ComputeColourErrors(plane, rgb, plane, short_rgb);
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.status().message().find("decoded set has 10 colours"), std::string::npos)
      << mismatch.status().message();
  PointList nan_rgb = rgb;
  nan_rgb[3].y() = std::numeric_limits<double>::quiet_NaN();
  auto nan = hf::ComputeColourErrors(plane, nan_rgb, plane, rgb);
  ASSERT_FALSE(nan.ok());
  EXPECT_NE(nan.status().message().find("original set has a non-finite"), std::string::npos);
  auto empty = hf::ComputeColourErrors(PointList(), PointList(), plane, rgb);
  ASSERT_FALSE(empty.ok());
  EXPECT_NE(empty.status().message().find("original set is empty"), std::string::npos);
}

// --- Real scan (skipped when ../shared/models is absent) ---

PointList ReadPositions(const std::string &path) {
  auto read = draco::ReadPointCloudFromFile(path);
  EXPECT_TRUE(read.ok()) << path;
  PointList points;
  if (!read.ok()) return points;
  const auto &cloud = *read.value();
  const draco::PointAttribute *position =
      cloud.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  points.resize(cloud.num_points());
  for (uint32_t i = 0; i < cloud.num_points(); ++i) {
    float v[3];
    position->GetMappedValue(draco::PointIndex(i), v);
    points[i] = Vec3(v[0], v[1], v[2]);
  }
  return points;
}

TEST(MetricsRealScan, BunnyAgainstItselfAndANoisyCopy) {
  const std::string path = hftest::ModelPath("bunny.ply");
  if (path.empty()) GTEST_SKIP() << "bunny.ply not found in ../shared/models";
  const PointList bunny = ReadPositions(path);
  ASSERT_EQ(bunny.size(), 35947u);
  const GeometryErrors self = Measure(bunny, bunny);
  EXPECT_LT(self.e_units, 1e-3);
  EXPECT_EQ(self.d1_rms, 0.0);

  // Gaussian noise of 1 unit (1e-4 d_B) RMS along random directions.
  const double unit = 1e-4 * self.bbox_diagonal;
  std::mt19937 rng(42);
  std::normal_distribution<double> gauss(0.0, 1.0);
  PointList noisy = bunny;
  for (Vec3 &p : noisy) {
    const Vec3 direction = Vec3(gauss(rng), gauss(rng), gauss(rng)).normalized();
    p += unit * gauss(rng) * direction;
  }
  const GeometryErrors e = Measure(bunny, noisy);
  EXPECT_NEAR(e.d1_rms / unit, 1.0, 0.05);    // nearest point is the noisy twin
  EXPECT_NEAR(e.d2_rms / unit, 0.577, 0.05);  // the normal third of the noise energy
  EXPECT_GT(e.e_units, 0.1);                  // the MLS surface smooths much of it
  EXPECT_LT(e.e_units, 0.5);
  EXPECT_LT(e.mls_failures_decoded + e.mls_failures_original, bunny.size() / 100);
}

// --- The tool ---

std::string AsciiPly(const PointList &points) {
  std::string out = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(points.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  char line[128];
  for (const Vec3 &p : points) {
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g\n", p.x(), p.y(), p.z());
    out += line;
  }
  return out;
}

std::string AsciiColourPly(const PointList &points, const PointList &rgb) {
  std::string out = "ply\nformat ascii 1.0\nelement vertex " + std::to_string(points.size()) +
                    "\nproperty float x\nproperty float y\nproperty float z\n"
                    "property uchar red\nproperty uchar green\nproperty uchar blue\nend_header\n";
  char line[160];
  for (size_t i = 0; i < points.size(); ++i) {
    std::snprintf(line, sizeof(line), "%.9g %.9g %.9g %d %d %d\n", points[i].x(), points[i].y(),
                  points[i].z(), static_cast<int>(rgb[i].x()), static_cast<int>(rgb[i].y()),
                  static_cast<int>(rgb[i].z()));
    out += line;
  }
  return out;
}

// Colours in both files: the colour PSNR; in one only: a note, and no colour figures.
TEST(MetricsTool, ColourPsnrWhereBothHaveColours) {
  const std::string tool = hftest::ToolPath("hfdraco_metrics");
  if (!hftest::FileExists(tool)) GTEST_SKIP() << "hfdraco_metrics not built";
  const std::string dir = hftest::TempDir("metrics_colour");
  const PointList plane = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  PointList rgb = PlaneColours(plane);
  for (Vec3 &c : rgb) c = c.array().round().matrix();
  PointList brighter = rgb;
  for (Vec3 &c : brighter) c += Vec3(5, 5, 5);
  hftest::WriteFileBytes(dir + "/a.ply", AsciiColourPly(plane, rgb));
  hftest::WriteFileBytes(dir + "/b.ply", AsciiColourPly(plane, brighter));
  hftest::WriteFileBytes(dir + "/plain.ply", AsciiPly(plane));
  const hftest::CommandResult json =
      hftest::RunCommand(tool + " -json " + dir + "/a.ply " + dir + "/b.ply");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  EXPECT_NE(json.output.find("\"has_color\": true"), std::string::npos) << json.output;
  const size_t at = json.output.find("\"color_psnr_y\": ");
  ASSERT_NE(at, std::string::npos) << json.output;
  EXPECT_NEAR(std::stod(json.output.substr(at + 16)), 10.0 * std::log10(255.0 * 255.0 / 25.0),
              1e-6);
  const size_t cb = json.output.find("\"color_psnr_cb\": ");
  ASSERT_NE(cb, std::string::npos) << json.output;
  EXPECT_GT(std::stod(json.output.substr(cb + 17)), 200.0);  // chroma unchanged
  const hftest::CommandResult report =
      hftest::RunCommand(tool + " " + dir + "/a.ply " + dir + "/b.ply");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find("Y  PSNR 34.15 dB"), std::string::npos) << report.output;
  const hftest::CommandResult plain =
      hftest::RunCommand(tool + " -json " + dir + "/a.ply " + dir + "/plain.ply");
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  EXPECT_NE(plain.output.find("\"has_color\": false"), std::string::npos);
  EXPECT_NE(plain.output.find("DECODED has no colours"), std::string::npos) << plain.output;
  EXPECT_EQ(plain.output.find("color_psnr_y"), std::string::npos);
}

TEST(MetricsTool, JsonReportAndErrors) {
  const std::string tool = hftest::ToolPath("hfdraco_metrics");
  if (!hftest::FileExists(tool)) GTEST_SKIP() << "hfdraco_metrics not built";
  const std::string dir = hftest::TempDir("metrics_tool");
  const PointList plane = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  hftest::WriteFileBytes(dir + "/a.ply", AsciiPly(plane));
  hftest::WriteFileBytes(dir + "/b.ply", AsciiPly(Shifted(plane, Vec3(0, 0, 0.002))));

  const hftest::CommandResult json =
      hftest::RunCommand(tool + " -json -threads 2 " + dir + "/a.ply " + dir + "/b.ply");
  ASSERT_EQ(json.exit_code, 0) << json.output;
  for (const char *key :
       {"\"e_rms\": ", "\"e_units\": ", "\"psnr\": ", "\"d1_psnr\": ", "\"d2_psnr\": ",
        "\"hausdorff\": ", "\"rms_decoded_to_original\": ", "\"rms_original_to_decoded\": ",
        "\"d1_rms\": ", "\"d2_rms\": ", "\"original_points\": 2500", "\"decoded_points\": 2500"}) {
    EXPECT_NE(json.output.find(key), std::string::npos) << key << " in " << json.output;
  }
  const size_t at = json.output.find("\"e_rms\": ");
  ASSERT_NE(at, std::string::npos);
  EXPECT_NEAR(std::stod(json.output.substr(at + 9)), 0.002, 2e-5);
  EXPECT_EQ(json.output.front(), '{');
  EXPECT_EQ(json.output.find('\n'), json.output.size() - 1);  // one line, one object

  const hftest::CommandResult report =
      hftest::RunCommand(tool + " " + dir + "/a.ply " + dir + "/a.ply");
  ASSERT_EQ(report.exit_code, 0) << report.output;
  EXPECT_NE(report.output.find("E_rms"), std::string::npos);
  EXPECT_NE(report.output.find("PSNR inf dB"), std::string::npos);  // D1 of identical sets

  const hftest::CommandResult missing =
      hftest::RunCommand(tool + " " + dir + "/a.ply " + dir + "/missing.ply");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find("missing.ply"), std::string::npos) << missing.output;

  PointList with_nan = plane;
  with_nan[5].z() = std::numeric_limits<double>::quiet_NaN();
  hftest::WriteFileBytes(dir + "/nan.ply", AsciiPly(with_nan));
  const hftest::CommandResult nan =
      hftest::RunCommand(tool + " " + dir + "/a.ply " + dir + "/nan.ply");
  EXPECT_NE(nan.exit_code, 0);
  EXPECT_NE(nan.output.find("non-finite"), std::string::npos) << nan.output;

  const hftest::CommandResult usage = hftest::RunCommand(tool + " " + dir + "/a.ply");
  EXPECT_NE(usage.exit_code, 0);
  EXPECT_NE(usage.output.find("Usage"), std::string::npos);
  const hftest::CommandResult bad_threads =
      hftest::RunCommand(tool + " -threads zero " + dir + "/a.ply " + dir + "/b.ply");
  EXPECT_NE(bad_threads.exit_code, 0);
  EXPECT_NE(bad_threads.output.find("-threads"), std::string::npos);
}

}  // namespace

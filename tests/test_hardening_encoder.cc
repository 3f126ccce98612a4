// Encoder robustness (issue 6): degenerate and extreme inputs each give a clear error or a
// valid file, in bounded time; a valid file decodes to finite points near the input.
#include <chrono>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "draco_ext/point_conversion.h"
#include "hfcore/metrics.h"
#include "hfdraco/hfdraco.h"
#include "util/draco_fixtures.h"
#include "util/surfaces.h"

namespace {

struct Outcome {
  bool ok = false;
  std::string message;  // the error, if any
  hf::PointList decoded;
  double seconds = 0;
};

// Encodes `points` (no normals) at 2 bits per point and decodes the result.
Outcome EncodeAndDecode(const hf::PointList &points) {
  Outcome out;
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(points, {});
  hfdraco::HeightFieldEncoderOptions options;
  options.threads = 2;
  draco::EncoderBuffer buffer;
  const draco::Status status = hfdraco::EncodeHeightField(*pc, options, &buffer);
  out.ok = status.ok();
  out.message = status.error_msg_string();
  if (out.ok) {
    auto decoded = hfdraco::DecodeBuffer(buffer.data(), buffer.size());
    EXPECT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
    if (decoded.ok()) out.decoded = hfdraco::ExtractPositions(*decoded.value()).value();
  }
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return out;
}

// An error must say something; a file must decode to finite points within `tolerance` of the
// input's bounding box.
void ExpectErrorOrValidFile(const Outcome &o, const hf::PointList &input, double tolerance) {
  if (!o.ok) {
    EXPECT_FALSE(o.message.empty());
    return;
  }
  ASSERT_FALSE(o.decoded.empty());
  const hf::BoundingBox box = hf::ComputeBoundingBox(input);
  for (const hf::Vec3 &p : o.decoded) {
    ASSERT_TRUE(p.allFinite());
    for (int i = 0; i < 3; ++i) {
      EXPECT_GE(p[i], box.min[i] - tolerance);
      EXPECT_LE(p[i], box.max[i] + tolerance);
    }
  }
}

hf::PointList Sphere(double radius, double spacing_fraction = 0.05) {
  return hftest::SampleSphere(radius, radius * spacing_fraction).points;
}

TEST(EncoderRobustness, EmptyCloudIsAClearError) {
  const Outcome o = EncodeAndDecode({});
  EXPECT_FALSE(o.ok);
  EXPECT_NE(o.message.find("empty"), std::string::npos) << o.message;
}

TEST(EncoderRobustness, OneTwoAndThreePoints) {
  const std::vector<hf::PointList> inputs = {
      {hf::Vec3(1, 2, 3)},
      {hf::Vec3(0, 0, 0), hf::Vec3(1, 0, 0)},
      {hf::Vec3(0, 0, 0), hf::Vec3(1, 0, 0), hf::Vec3(0, 1, 0)},
  };
  for (const hf::PointList &points : inputs) {
    SCOPED_TRACE(points.size());
    const Outcome o = EncodeAndDecode(points);
    ExpectErrorOrValidFile(o, points, 1.0);
  }
}

TEST(EncoderRobustness, AllPointsIdentical) {
  for (size_t n : {2u, 50u, 5000u}) {
    SCOPED_TRACE(n);
    const hf::PointList points(n, hf::Vec3(0.5, -2.0, 7.0));
    const Outcome o = EncodeAndDecode(points);
    ExpectErrorOrValidFile(o, points, 1e-3);
  }
}

TEST(EncoderRobustness, CollinearPoints) {
  hf::PointList points;
  for (int i = 0; i < 2000; ++i) points.emplace_back(0.001 * i, 0.002 * i, -0.0005 * i);
  const Outcome o = EncodeAndDecode(points);
  ExpectErrorOrValidFile(o, points, 0.05);
}

TEST(EncoderRobustness, CoplanarPointsGiveOneGoodPatch) {
  const hf::PointList points = hftest::SamplePlane(1.0, 0.02, 0.0).points;
  const Outcome o = EncodeAndDecode(points);
  ASSERT_TRUE(o.ok) << o.message;
  ExpectErrorOrValidFile(o, points, 0.02);
  // A plane is the easiest height field: the decoded points lie on it.
  double worst = 0;
  for (const hf::Vec3 &p : o.decoded) worst = std::max(worst, std::abs(p.z()));
  EXPECT_LT(worst, 1e-3);
}

TEST(EncoderRobustness, NonFiniteCoordinatesAreAClearError) {
  for (double bad : {std::nan(""), std::numeric_limits<double>::infinity(),
                     -std::numeric_limits<double>::infinity()}) {
    hf::PointList points = Sphere(1.0, 0.1);
    points[7].y() = bad;
    const Outcome o = EncodeAndDecode(points);
    EXPECT_FALSE(o.ok);
    EXPECT_NE(o.message.find("finite"), std::string::npos) << o.message;
  }
}

TEST(EncoderRobustness, HugeAndTinyCoordinateRanges) {
  // A sphere of radius r around the origin or a far-off centre. From 1e-20 to 1e30 it is
  // coded to the same relative accuracy as at unit scale; beyond what the format's exponents
  // (and float32 input) can carry it is refused with a message about the range.
  for (double r : {1e-40, 1e-20, 1e-9, 1e9, 1e30, 1e37}) {
    for (double offset : {0.0, 10.0}) {
      SCOPED_TRACE(std::to_string(r) + " offset " + std::to_string(offset));
      hf::PointList points = Sphere(r, 0.05);
      for (hf::Vec3 &p : points) p += hf::Vec3::Constant(offset * r);
      const Outcome o = EncodeAndDecode(points);
      if (r >= 1e-20 && r <= 1e30) {
        ASSERT_TRUE(o.ok) << o.message;
        ExpectErrorOrValidFile(o, points, 0.05 * r);
        auto errors = hf::ComputeGeometryErrors(points, o.decoded);
        ASSERT_TRUE(errors.ok());
        EXPECT_LT(errors.value().e_units, 30.0);  // as at unit scale (a few units at 2 bpp)
      } else if (!o.ok) {
        EXPECT_NE(o.message.find("range"), std::string::npos) << o.message;
      } else {
        ExpectErrorOrValidFile(o, points, 0.05 * r);
      }
    }
  }
}

TEST(EncoderRobustness, MillionsOfDuplicates) {
  // Exact duplicates are dropped before the geometry pipeline: 2,000 distinct sphere points
  // repeated 500 times, or a sphere plus a million copies of one of its points, code the
  // same surface as the sphere alone (and in about the same time).
  const hf::PointList base = Sphere(1.0, 0.04);
  const Outcome reference = EncodeAndDecode(base);
  ASSERT_TRUE(reference.ok) << reference.message;
  const double reference_error = hf::ComputeGeometryErrors(base, reference.decoded).value().e_units;
  hf::PointList copies;
  copies.reserve(1000000);
  for (size_t k = 0; copies.size() < 1000000; ++k) copies.push_back(base[k % base.size()]);
  hf::PointList heap = base;
  heap.insert(heap.end(), 1000000, base[3]);
  for (const hf::PointList *points : {&copies, &heap}) {
    const Outcome o = EncodeAndDecode(*points);
    ASSERT_TRUE(o.ok) << o.message;
    ExpectErrorOrValidFile(o, *points, 0.05);
    // The bit budget is per input point, so these files get far more bits than the sphere's.
    EXPECT_LE(hf::ComputeGeometryErrors(base, o.decoded).value().e_units, reference_error);
    EXPECT_LT(o.seconds, 60.0);  // a hang guard, not a benchmark (about 1 s in Release)
  }
}

}  // namespace

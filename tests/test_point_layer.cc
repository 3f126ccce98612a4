// The point layer's coder (hfcore/coding/point_layer_*): round trips on the cell grid, the
// empty layer, streams without a layer, and every header limit; and DropPatches, which
// leaves patches to the layer.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <set>

#include <gtest/gtest.h>

#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/point_layer_decoder.h"
#include "hfcore/coding/point_layer_encoder.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/decoder.h"
#include "hfcore/encoder.h"
#include "hfcore/geometry/neighbours.h"
#include "hfcore/point_layer.h"
#include "util/surfaces.h"

namespace {

// The torus the patch tests code, and its prepared height field.
struct PreparedTorus {
  hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.05);
  hf::StatusOr<hf::PreparedHeightField> prepared =
      hf::PrepareHeightField(torus.points, &torus.normals, hf::CodecOptions());
};

hf::StreamHeader Stream() {
  hf::StreamHeader s;
  s.box_min = {-3.0f, 1.5f, 10.0f};
  return s;
}

// Clusters (a wire along x, a crown of a tree) and isolated points, some sharing cells.
hf::PointList SomeLayer(size_t isolated, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  hf::PointList p;
  for (int i = 0; i < 400; ++i) p.emplace_back(-2.0 + 0.01 * i, 2.0, 11.0 + 0.001 * u(rng));
  for (int i = 0; i < 600; ++i)
    p.emplace_back(1.0 + 0.3 * u(rng), 3.0 + 0.3 * u(rng), 12.0 + 0.4 * u(rng));
  for (size_t i = 0; i < isolated; ++i)
    p.emplace_back(-3.0 + 8.0 * u(rng), 1.5 + 6.0 * u(rng), 10.0 + 5.0 * u(rng));
  return p;
}

hf::PointList DecodeAll(const hf::StreamHeader &s, const std::vector<uint8_t> &bytes) {
  size_t consumed = 0;
  auto decoded = hf::DecodePointLayer(s, bytes.data(), bytes.size(), &consumed);
  EXPECT_TRUE(decoded.ok()) << decoded.status().message();
  EXPECT_EQ(consumed, bytes.size());
  return decoded.ok() ? decoded.value() : hf::PointList();
}

TEST(PointLayer, EveryCellComesBackAtItsCentre) {
  const hf::StreamHeader s = Stream();
  const hf::PointList points = SomeLayer(300, 1);
  for (int exponent : {-12, -7, -3, 0}) {
    auto bytes = hf::EncodePointLayer(s, points, exponent);
    ASSERT_TRUE(bytes.ok()) << bytes.status().message();
    const hf::PointList decoded = DecodeAll(s, bytes.value());
    const double step = std::ldexp(1.0, exponent);
    // One point per occupied cell, at its centre.
    std::set<std::array<int64_t, 3>> cells;
    for (const hf::Vec3 &p : points) {
      std::array<int64_t, 3> c;
      for (int a = 0; a < 3; ++a) c[a] = static_cast<int64_t>(std::floor((p[a] - s.box_min[a]) / step));
      cells.insert(c);
    }
    ASSERT_EQ(decoded.size(), cells.size()) << "step 2^" << exponent;
    std::set<std::array<int64_t, 3>> decoded_cells;
    for (const hf::Vec3 &p : decoded) {
      std::array<int64_t, 3> c;
      for (int a = 0; a < 3; ++a) {
        const double x = (p[a] - s.box_min[a]) / step;
        c[a] = static_cast<int64_t>(std::floor(x));
        EXPECT_NEAR(x - c[a], 0.5, 1e-6);
      }
      decoded_cells.insert(c);
    }
    EXPECT_EQ(decoded_cells, cells) << "step 2^" << exponent;
  }
}

TEST(PointLayer, ClustersCostLessThanSpreadPoints) {
  const hf::StreamHeader s = Stream();
  const hf::PointList clustered = SomeLayer(0, 2);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  hf::PointList spread;
  for (size_t i = 0; i < clustered.size(); ++i)
    spread.emplace_back(-3.0 + 8.0 * u(rng), 1.5 + 6.0 * u(rng), 10.0 + 5.0 * u(rng));
  auto a = hf::EncodePointLayer(s, clustered, -10);
  auto b = hf::EncodePointLayer(s, spread, -10);
  ASSERT_TRUE(a.ok() && b.ok());
  const double bits_clustered = 8.0 * a.value().size() / DecodeAll(s, a.value()).size();
  const double bits_spread = 8.0 * b.value().size() / DecodeAll(s, b.value()).size();
  // Spread over about 2^39 cells, 1000 points need about 31 bits each (log2 of the cells per
  // point and a little); the wire and the crown far fewer.
  EXPECT_LT(bits_spread, 36.0);
  EXPECT_GT(bits_spread, 28.0);
  EXPECT_LT(bits_clustered, 0.6 * bits_spread);
}

TEST(PointLayer, EmptyLayerIsOneByteAndOldStreamsHaveNone) {
  hf::StreamHeader s = Stream();
  auto bytes = hf::EncodePointLayer(s, {}, 0);
  ASSERT_TRUE(bytes.ok());
  EXPECT_EQ(bytes.value().size(), 1u);
  EXPECT_TRUE(DecodeAll(s, bytes.value()).empty());
  s.version = 3;
  size_t consumed = 7;
  const uint8_t garbage[4] = {0xff, 0xff, 0xff, 0xff};
  auto none = hf::DecodePointLayer(s, garbage, sizeof(garbage), &consumed);
  ASSERT_TRUE(none.ok());
  EXPECT_TRUE(none.value().empty());
  EXPECT_EQ(consumed, 0u);
}

TEST(PointLayer, TooFineAStepIsRefused) {
  const hf::StreamHeader s = Stream();
  auto bytes = hf::EncodePointLayer(s, SomeLayer(10, 4), -40);
  ASSERT_FALSE(bytes.ok());
  EXPECT_NE(bytes.status().message().find("too fine"), std::string::npos);
}

std::vector<uint8_t> Header(const hf::PointLayerHeader &h) {
  hf::BitWriter w;
  hf::WritePointLayerHeader(h, &w);
  return w.bytes();
}

void ExpectCorrupt(const std::vector<uint8_t> &bytes, const std::string &fragment) {
  size_t consumed = 0;
  auto decoded = hf::DecodePointLayer(Stream(), bytes.data(), bytes.size(), &consumed);
  ASSERT_FALSE(decoded.ok()) << "expected: " << fragment;
  EXPECT_EQ(decoded.status().code(), hf::Status::kCorruptData);
  EXPECT_NE(decoded.status().message().find(fragment), std::string::npos)
      << decoded.status().message();
}

TEST(PointLayer, HeaderLimitsAreErrors) {
  hf::PointLayerHeader h;
  h.count = 100;
  h.bits = {2, 2, 1};  // 32 cells
  h.stream_bytes = 10;
  std::vector<uint8_t> bytes = Header(h);
  bytes.resize(bytes.size() + 10, 0);
  ExpectCorrupt(bytes, "on a grid of 32 cells");

  h.bits = {20, 20, 20};
  h.stream_bytes = 1;
  bytes = Header(h);
  bytes.resize(bytes.size() + 1, 0);
  ExpectCorrupt(bytes, "at most 64 per byte");

  h.stream_bytes = 1000;
  bytes = Header(h);
  bytes.resize(bytes.size() + 10, 0);
  ExpectCorrupt(bytes, "truncated stream");

  h.count = hf::kMaxLayerPoints + 1;
  ExpectCorrupt(Header(h), "points (at most");

  ExpectCorrupt({0x00}, "truncated");  // the count's code is cut
}

TEST(PointLayer, DamagedStreamsDecodeOrFailNeverCrash) {
  const hf::StreamHeader s = Stream();
  auto encoded = hf::EncodePointLayer(s, SomeLayer(200, 5), -8);
  ASSERT_TRUE(encoded.ok());
  std::mt19937 rng(6);
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<uint8_t> bytes = encoded.value();
    const int flips = 1 + trial % 8;
    for (int f = 0; f < flips; ++f) bytes[rng() % bytes.size()] ^= uint8_t(1u << (rng() % 8));
    if (trial % 3 == 0) bytes.resize(rng() % bytes.size());
    size_t consumed = 0;
    auto decoded = hf::DecodePointLayer(s, bytes.data(), bytes.size(), &consumed);
    if (decoded.ok()) {
      EXPECT_LE(consumed, bytes.size());
      EXPECT_LE(decoded.value().size(), hf::kMaxLayerPointsPerByte * bytes.size());
    }
  }
}

}  // namespace

// DropPatches (hfcore/encoder.h): the geometry section is rewritten without the flagged
// patches and still decodes, with their cells gone and the other patches' heights intact.
namespace {

TEST(PointLayerPatches, DroppedPatchesLeaveAValidSection) {
  const PreparedTorus t;
  ASSERT_TRUE(t.prepared.ok()) << t.prepared.status().message();
  const hf::PreparedHeightField &full = t.prepared.value();
  const size_t n = full.patches.patches.size();
  ASSERT_GE(n, 3u);
  std::vector<uint8_t> drop(n, 0);
  drop[1] = 1;
  for (size_t i = 0; i < n; ++i) EXPECT_GT(hf::PatchSideBits(full, i), 50.0) << i;
  auto reduced = hf::DropPatches(full, drop);
  ASSERT_TRUE(reduced.ok()) << reduced.status().message();
  EXPECT_EQ(reduced.value().patches.patches.size(), n - 1);
  EXPECT_EQ(reduced.value().resampled_points,
            full.resampled_points - full.patches.patches[1].MaskedCount());
  EXPECT_LT(reduced.value().geometry_section.size(), full.geometry_section.size());
  size_t consumed = 0;
  auto geometry = hf::ParseGeometrySection(reduced.value().geometry_section.data(),
                                           reduced.value().geometry_section.size(), &consumed);
  ASSERT_TRUE(geometry.ok()) << geometry.status().message();
  EXPECT_EQ(consumed, reduced.value().geometry_section.size());
  hf::RateTarget lossless;
  auto section = hf::AllocatePositions(reduced.value(), lossless);
  ASSERT_TRUE(section.ok());
  auto points = hf::DecodePositionSection(&geometry.value(), section.value().bytes.data(),
                                          section.value().bytes.size(), &consumed);
  ASSERT_TRUE(points.ok()) << points.status().message();
  // Lossless: every point of the kept patches, at its resampled position.
  const hf::PointList expected = hf::ReconstructPoints(reduced.value().patches);
  ASSERT_EQ(points.value().size(), expected.size());
  double worst = 0;
  for (size_t i = 0; i < expected.size(); ++i)
    worst = std::max(worst, (points.value()[i] - expected[i]).norm());
  EXPECT_LT(worst, 1e-5);
}

// The uncovered points of a set without some patches, from the full set's: the same as a
// search of the subset (the trials' dropped small patches).
TEST(PointLayerPatches, UncoveredPointsWithoutSomePatchesAreTheSubsetsOwn) {
  const PreparedTorus t;
  ASSERT_TRUE(t.prepared.ok()) << t.prepared.status().message();
  const hf::PreparedHeightField &full = t.prepared.value();
  const hftest::SampledSurface &torus = t.torus;
  const size_t n = full.patches.patches.size();
  ASSERT_GE(n, 4u);
  hf::PointList input = torus.points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int i = 0; i < 300; ++i) input.emplace_back(u(rng), u(rng), 0.5 * u(rng));
  std::vector<uint32_t> full_patch_of_point;
  const hf::PointList full_resampled = hf::ReconstructPoints(full.patches, &full_patch_of_point);
  uint32_t largest = 0;
  for (const hf::Patch &p : full.patches.patches) largest = std::max(largest, p.source_points);
  const hf::UncoveredPoints found = hf::FindUncoveredPoints(
      input, full.patches, full_resampled, full_patch_of_point, 2, largest);
  ASSERT_FALSE(found.near_tracked.empty());
  for (const std::vector<size_t> &dropped :
       std::vector<std::vector<size_t>>{{1}, {0, 2}, {1, n - 1}}) {
    std::vector<uint8_t> drop(n, 0);
    for (size_t i : dropped) drop[i] = 1;
    auto reduced = hf::DropPatches(full, drop);
    ASSERT_TRUE(reduced.ok()) << reduced.status().message();
    std::vector<uint32_t> patch_of_point;
    const hf::PointList resampled = hf::ReconstructPoints(reduced.value().patches, &patch_of_point);
    const hf::UncoveredPoints direct = hf::FindUncoveredPoints(
        input, reduced.value().patches, resampled, patch_of_point, 2);
    for (int threads : {1, 2}) {
      auto without = hf::FindUncoveredPointsWithout(input, full.patches, found, drop,
                                                    reduced.value().patches, resampled,
                                                    patch_of_point, threads);
      ASSERT_TRUE(without.ok()) << without.status().message();
      const auto &a = direct.points, &b = without.value().points;
      ASSERT_EQ(a.size(), b.size()) << "dropped " << dropped[0];
      for (size_t k = 0; k < a.size(); ++k) {
        EXPECT_EQ(a[k].index, b[k].index);
        EXPECT_EQ(a[k].sq_dist, b[k].sq_dist);
        EXPECT_EQ(a[k].cell, b[k].cell);
      }
    }
    // More uncovered points than with every patch: the dropped patches' own.
    EXPECT_GT(direct.points.size(), found.points.size());
  }
  // A dropped patch the full search did not track: an error, not a wrong answer.
  const hf::UncoveredPoints untracked =
      hf::FindUncoveredPoints(input, full.patches, full_resampled, full_patch_of_point, 2);
  std::vector<uint8_t> drop(n, 0);
  drop[1] = 1;
  auto reduced = hf::DropPatches(full, drop);
  ASSERT_TRUE(reduced.ok());
  std::vector<uint32_t> patch_of_point;
  const hf::PointList resampled = hf::ReconstructPoints(reduced.value().patches, &patch_of_point);
  EXPECT_FALSE(hf::FindUncoveredPointsWithout(input, full.patches, untracked, drop,
                                              reduced.value().patches, resampled, patch_of_point,
                                              2)
                   .ok());
}

}  // namespace

// ChoosePointLayer (hfcore/point_layer.h): over its byte cap the layer first takes coarser
// cells (up to two octaves) with every point, and only then leaves the nearest points out.
namespace {

TEST(PointLayerChoice, OverTheCapCellsGrowBeforePointsAreLeftOut) {
  const PreparedTorus t;
  ASSERT_TRUE(t.prepared.ok()) << t.prepared.status().message();
  const hf::PreparedHeightField &full = t.prepared.value();
  const hftest::SampledSurface &torus = t.torus;
  std::vector<uint32_t> patch_of_point;
  const hf::PointList resampled = hf::ReconstructPoints(full.patches, &patch_of_point);
  // 2,000 points far off the torus (above and below it): nothing carries them.
  hf::PointList input = torus.points;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5), side(0.0, 1.0);
  const size_t outliers = 2000;
  for (size_t i = 0; i < outliers; ++i)
    input.emplace_back(u(rng), u(rng), (side(rng) < 0.5 ? -1.0 : 1.0) * (1.0 + 0.5 * side(rng)));
  const double lambda = 1048576.0;  // cells of 2^-7 (8 / sqrt(lambda))
  ASSERT_EQ(hf::LayerStepExponent(lambda, full.stream), -7);

  const hf::UncoveredPoints uncovered =
      hf::FindUncoveredPoints(input, full.patches, resampled, patch_of_point, 2);
  auto choose = [&](size_t max_bytes) {
    auto choice = hf::ChoosePointLayer(full.stream, input, uncovered, lambda, max_bytes);
    EXPECT_TRUE(choice.ok()) << choice.status().message();
    return choice.ok() ? std::move(choice).value() : hf::PointLayerChoice();
  };
  const hf::PointLayerChoice free = choose(SIZE_MAX);
  EXPECT_EQ(free.uncovered, outliers);
  EXPECT_EQ(free.chosen, outliers);
  EXPECT_EQ(free.step_exponent, -7);

  // A cap 10 % under: an octave or two coarser, every point still in, and within the cap.
  const size_t cap = free.section.size() * 9 / 10;
  const hf::PointLayerChoice coarser = choose(cap);
  EXPECT_EQ(coarser.chosen, outliers);
  EXPECT_GE(coarser.step_exponent, -6);
  EXPECT_LE(coarser.step_exponent, -5);
  EXPECT_LE(coarser.section.size(), cap);
  // (points that now share a cell decode as one: a few, depending on the random draw)
  EXPECT_LE(coarser.decoded.size(), outliers);
  EXPECT_GE(coarser.decoded.size(), outliers * 99 / 100);

  // A third of the bytes: two octaves are not enough, so points go, at the coarsest cells.
  const size_t tight = free.section.size() / 3;
  const hf::PointLayerChoice fewer = choose(tight);
  EXPECT_EQ(fewer.step_exponent, -5);
  EXPECT_GT(fewer.chosen, 0u);
  EXPECT_LT(fewer.chosen, outliers);
  EXPECT_LE(fewer.section.size(), tight);
}

}  // namespace

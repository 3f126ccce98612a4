#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "coding_test_util.h"
#include "hfcore/coding/rate_allocation.h"
#include "hfcore/coding/tarp_encoder.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/encoder.h"
#include "util/surfaces.h"

namespace {

using hf::PatchRateDistortion;
using hf::RateAllocation;

// Random embedded-coder-like curves: decreasing distortion, with some points above the hull,
// duplicates and unsorted order.
std::vector<PatchRateDistortion> RandomPatches(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<PatchRateDistortion> patches(count);
  for (PatchRateDistortion &patch : patches) {
    patch.fixed_bits = rng() % 50;
    size_t bytes = 0;
    double distortion = 100.0 + rng() % 100;
    const int points = 1 + rng() % 5;
    for (int k = 0; k < points; ++k) {
      patch.points.push_back({bytes, distortion});
      bytes += 1 + rng() % 20;
      distortion *= 0.2 + 0.7 * hftest::Uniform01(rng);
    }
    if (rng() % 2) patch.points.push_back(patch.points.back());          // duplicate
    if (rng() % 2) patch.points.push_back({bytes + 5, distortion * 3});  // dominated
    std::shuffle(patch.points.begin(), patch.points.end(), rng);
  }
  return patches;
}

struct Totals {
  double bits = 0, distortion = 0;
};

Totals Evaluate(const std::vector<PatchRateDistortion> &patches,
                const std::vector<size_t> &choice) {
  Totals t;
  for (size_t p = 0; p < patches.size(); ++p) {
    t.bits += patches[p].fixed_bits + 8.0 * patches[p].points[choice[p]].bytes;
    t.distortion += patches[p].points[choice[p]].distortion;
  }
  return t;
}

// Calls visit(choice) for every combination of one point per patch.
void ForEachCombination(const std::vector<PatchRateDistortion> &patches,
                        const std::function<void(const std::vector<size_t> &)> &visit) {
  std::vector<size_t> choice(patches.size(), 0);
  for (;;) {
    visit(choice);
    size_t p = 0;
    while (p < patches.size() && ++choice[p] == patches[p].points.size()) choice[p++] = 0;
    if (p == patches.size()) return;
  }
}

double BestDistortionWithin(const std::vector<PatchRateDistortion> &patches, double bits) {
  double best = std::numeric_limits<double>::infinity();
  ForEachCombination(patches, [&](const std::vector<size_t> &choice) {
    const Totals t = Evaluate(patches, choice);
    if (t.bits <= bits) best = std::min(best, t.distortion);
  });
  return best;
}

double FewestBitsWithin(const std::vector<PatchRateDistortion> &patches, double distortion) {
  double best = std::numeric_limits<double>::infinity();
  ForEachCombination(patches, [&](const std::vector<size_t> &choice) {
    const Totals t = Evaluate(patches, choice);
    if (t.distortion <= distortion) best = std::min(best, t.bits);
  });
  return best;
}

void ExpectConsistent(const std::vector<PatchRateDistortion> &patches, const RateAllocation &a) {
  ASSERT_EQ(a.chosen.size(), patches.size());
  for (size_t p = 0; p < patches.size(); ++p) ASSERT_LT(a.chosen[p], patches[p].points.size());
  const Totals t = Evaluate(patches, a.chosen);
  EXPECT_NEAR(a.total_bits, t.bits, 1e-9);
  EXPECT_NEAR(a.total_distortion, t.distortion, 1e-9 * (1 + t.distortion));
  size_t bytes = 0;
  for (size_t p = 0; p < patches.size(); ++p) bytes += patches[p].points[a.chosen[p]].bytes;
  EXPECT_EQ(a.total_bytes, bytes);
}

TEST(RateAllocation, LagrangianSolutionsAreOptimalAgainstBruteForce) {
  for (uint32_t seed = 1; seed <= 12; ++seed) {
    const std::vector<PatchRateDistortion> patches = RandomPatches(4, seed);
    double max_bits = 0;
    for (const auto &patch : patches) {
      size_t most = 0;
      for (const auto &point : patch.points) most = std::max(most, point.bytes);
      max_bits += patch.fixed_bits + 8.0 * most;
    }
    for (double budget = 0; budget <= max_bits + 8; budget += 13) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " budget " + std::to_string(budget));
      const auto pure = hf::AllocateForRate(patches, budget, /*fill_budget=*/false);
      const auto filled = hf::AllocateForRate(patches, budget, /*fill_budget=*/true);
      ASSERT_TRUE(pure.ok() && filled.ok());
      ExpectConsistent(patches, pure.value());
      ExpectConsistent(patches, filled.value());
      const double best = BestDistortionWithin(patches, budget);
      if (std::isinf(best)) {  // infeasible: cheapest points, reported
        EXPECT_FALSE(pure.value().target_met);
        EXPECT_FALSE(filled.value().target_met);
        continue;
      }
      EXPECT_TRUE(pure.value().target_met);
      EXPECT_LE(pure.value().total_bits, budget);
      EXPECT_LE(filled.value().total_bits, budget);
      // The Lagrangian solution is optimal at its own rate ...
      EXPECT_NEAR(pure.value().total_distortion,
                  BestDistortionWithin(patches, pure.value().total_bits), 1e-9);
      // ... the fill only helps, and nothing beats brute force.
      EXPECT_LE(filled.value().total_distortion, pure.value().total_distortion + 1e-9);
      EXPECT_GE(filled.value().total_distortion, best - 1e-9);
    }
  }
}

TEST(RateAllocation, DistortionTargetIsMetWithOptimalRate) {
  for (uint32_t seed = 20; seed <= 30; ++seed) {
    const std::vector<PatchRateDistortion> patches = RandomPatches(4, seed);
    double most = 0;
    for (const auto &patch : patches) {
      double worst = 0;
      for (const auto &point : patch.points) worst = std::max(worst, point.distortion);
      most += worst;
    }
    for (double target = 0; target <= most * 1.1; target += most / 40) {
      SCOPED_TRACE("seed " + std::to_string(seed) + " target " + std::to_string(target));
      const auto a = hf::AllocateForDistortion(patches, target);
      ASSERT_TRUE(a.ok());
      ExpectConsistent(patches, a.value());
      const double fewest = FewestBitsWithin(patches, target);
      if (std::isinf(fewest)) {  // unreachable: the best points, reported
        EXPECT_FALSE(a.value().target_met);
        EXPECT_NEAR(a.value().total_distortion,
                    BestDistortionWithin(patches, std::numeric_limits<double>::max()), 1e-9);
        continue;
      }
      EXPECT_TRUE(a.value().target_met);
      EXPECT_LE(a.value().total_distortion, target);
      // Optimal at its own distortion.
      EXPECT_NEAR(a.value().total_bits, FewestBitsWithin(patches, a.value().total_distortion),
                  1e-9);
    }
  }
}

TEST(RateAllocation, ExtremeTargets) {
  const std::vector<PatchRateDistortion> patches = RandomPatches(6, 99);
  const auto none = hf::AllocateForRate(patches, -1.0);
  ASSERT_TRUE(none.ok());
  EXPECT_FALSE(none.value().target_met);
  const auto all = hf::AllocateForRate(patches, 1e18);
  ASSERT_TRUE(all.ok());
  EXPECT_TRUE(all.value().target_met);
  EXPECT_NEAR(all.value().total_distortion,
              hf::AllocateForDistortion(patches, 0.0).value().total_distortion, 1e-9);
  for (size_t p = 0; p < patches.size(); ++p) {
    double best = 1e300;
    for (const auto &point : patches[p].points) best = std::min(best, point.distortion);
    EXPECT_EQ(patches[p].points[all.value().chosen[p]].distortion, best);
  }
  const auto lazy = hf::AllocateForDistortion(patches, 1e18);
  ASSERT_TRUE(lazy.ok());
  EXPECT_TRUE(lazy.value().target_met);
  EXPECT_NEAR(lazy.value().total_bits, none.value().total_bits, 1e-9);  // cheapest points
  EXPECT_EQ(lazy.value().lambda, 0.0);
}

TEST(RateAllocation, RejectsBadInput) {
  std::vector<PatchRateDistortion> patches(2);
  patches[0].points = {{0, 10.0}};
  EXPECT_FALSE(hf::AllocateForRate(patches, 100).ok());  // patch 1 has no points
  patches[1].points = {{0, std::nan("")}};
  EXPECT_FALSE(hf::AllocateForRate(patches, 100).ok());
  patches[1].points = {{0, 1.0}};
  patches[1].fixed_bits = -4;
  EXPECT_FALSE(hf::AllocateForDistortion(patches, 1).ok());
  patches[1].fixed_bits = 4;
  EXPECT_FALSE(hf::AllocateForRate(patches, std::nan("")).ok());
  EXPECT_TRUE(hf::AllocateForRate(patches, 100).ok());
  EXPECT_TRUE(hf::AllocateForRate({}, 0).ok());
}

// Tarp truncation points of real patches feed straight in.
TEST(RateAllocation, AllocatesTarpStreams) {
  std::vector<PatchRateDistortion> patches;
  for (uint32_t seed : {1u, 2u, 3u}) {
    const int w = 40 + 10 * seed, h = 30 + 5 * seed;
    const std::vector<uint8_t> mask = hftest::BlobMask(w, h, seed);
    auto layout = hf::MakeWaveletLayout(mask, w, h, hf::WaveletMode::kShapeAdaptive, 4);
    ASSERT_TRUE(layout.ok());
    std::vector<double> c = hftest::SmoothHeights(w, h, seed);
    ASSERT_TRUE(hf::ForwardWavelet(layout.value(), &c).ok());
    const auto encoded = hf::EncodeTarp(layout.value(), c, -10);
    ASSERT_TRUE(encoded.ok());
    PatchRateDistortion patch;
    patch.fixed_bits = 200;
    for (const auto &point : encoded.value().points)
      patch.points.push_back({point.bytes, point.distortion});
    patches.push_back(patch);
  }
  const double budget = 8.0 * 1500;
  const auto a = hf::AllocateForRate(patches, budget);
  ASSERT_TRUE(a.ok());
  EXPECT_TRUE(a.value().target_met);
  EXPECT_LE(a.value().total_bits, budget);
  EXPECT_GT(a.value().total_bits, 0.95 * budget);  // fine-grained points: little left over
  EXPECT_GT(a.value().lambda, 0.0);
}

}  // namespace

namespace {

hf::PositionSection CutToBytes(const hf::PreparedHeightField &p, double bytes, double hint) {
  hf::RateTarget target;
  target.kind = hf::RateTarget::Kind::kSectionBytes;
  target.value = bytes;
  target.overhead_hint = hint;
  auto section = hf::AllocatePositions(p, target);
  EXPECT_TRUE(section.ok()) << section.status().message();
  return section.ok() ? std::move(section).value() : hf::PositionSection();
}

}  // namespace

TEST(RateAllocation, OverheadHintLandsTheCutWithinTheTolerance) {
  // A field cut twice in nearby budgets (the encoder's trials): the first cut's overhead aims
  // the second, which fits and comes as close to its target as the search without a hint;
  // a wrong hint costs attempts, not the result.
  const hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.02);
  hf::CodecOptions options;
  options.geometry.partition.split_angle_degrees = 20.0;  // many patches: fine steps of rate
  options.geometry.partition.merge_angle_degrees = 25.0;
  auto prepared = hf::PrepareHeightField(torus.points, &torus.normals, options);
  ASSERT_TRUE(prepared.ok()) << prepared.status().message();
  const hf::PreparedHeightField &p = prepared.value();
  const double first_target = 6000.0;
  const hf::PositionSection first = CutToBytes(p, first_target, -1.0);
  ASSERT_LE(first.bytes.size(), first_target);
  EXPECT_GT(first.overhead_bytes, 0.0);
  for (const double target : {5900.0, 5500.0}) {
    // A pass is a step of tens of bytes here: the search stops where the steps do, which may
    // be short of the tolerance. A hint must not stop it further from the target.
    const double tolerance = 0.002 * target;
    const hf::PositionSection plain = CutToBytes(p, target, -1.0);
    EXPECT_GT(plain.stream_encodes, 1) << target;  // else the hint has nothing to save
    const double unhinted = static_cast<double>(plain.bytes.size());
    for (const double hint : {first.overhead_bytes, 0.0, 2000.0}) {
      const hf::PositionSection s = CutToBytes(p, target, hint);
      EXPECT_LE(s.bytes.size(), target) << hint;
      EXPECT_GE(static_cast<double>(s.bytes.size()),
                std::min(target, unhinted) - tolerance) << hint;
      EXPECT_TRUE(s.target_met);
      if (hint == first.overhead_bytes) {
        EXPECT_EQ(s.stream_encodes, 1) << target;
      }
      // The section decodes to the pass counts it names.
      EXPECT_EQ(s.streams.size(), p.patches.patches.size());
    }
  }
}

TEST(RateAllocation, TheEncodersReconstructionOfACutIsTheDecodersPoints) {
  // The encoder takes a cut's points from the coefficients its passes give
  // (ReconstructPositionSection) instead of decoding the section: at every cut, and after
  // the wavelet levels changed per patch, they must be the decoder's to the bit.
  const hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.02);
  hf::CodecOptions options;
  options.geometry.partition.split_angle_degrees = 20.0;
  options.geometry.partition.merge_angle_degrees = 25.0;
  auto prepared = hf::PrepareHeightField(torus.points, &torus.normals, options);
  ASSERT_TRUE(prepared.ok()) << prepared.status().message();
  const hf::PreparedHeightField &full = prepared.value();
  size_t changed = 0;
  // At a low rate's price of a bit, some patches take fewer levels.
  auto leveled = hf::ChooseWaveletLevels(full, CutToBytes(full, 800.0, -1.0).lambda, 2, &changed);
  ASSERT_TRUE(leveled.ok());
  const hf::PreparedHeightField *fields[2] = {&full, &leveled.value()};
  for (const hf::PreparedHeightField *p : fields) {
    for (const double bytes : {0.0, 800.0, 3000.0, 6000.0, 1e9}) {
      SCOPED_TRACE(bytes);
      const hf::PositionSection s = CutToBytes(*p, bytes, -1.0);
      size_t consumed = 0;
      auto decoding = hf::ParseGeometrySection(p->geometry_section.data(),
                                               p->geometry_section.size(), &consumed, 2);
      ASSERT_TRUE(decoding.ok());
      hf::GeometrySection decoder_geometry = std::move(decoding).value();
      hf::GeometrySection encoder_geometry = decoder_geometry;
      size_t decoder_consumed = 0, encoder_consumed = 0;
      auto decoded = hf::DecodePositionSection(&decoder_geometry, s.bytes.data(), s.bytes.size(),
                                               &decoder_consumed, nullptr, 2);
      ASSERT_TRUE(decoded.ok());
      auto reconstructed =
          hf::ReconstructPositionSection(*p, s, &encoder_geometry, &encoder_consumed, 3);
      ASSERT_TRUE(reconstructed.ok()) << reconstructed.status().message();
      ASSERT_EQ(reconstructed.value().size(), decoded.value().size());
      EXPECT_TRUE(reconstructed.value() == decoded.value());
      EXPECT_EQ(encoder_consumed, decoder_consumed);
      for (size_t i = 0; i < p->patches.patches.size(); ++i)
        ASSERT_EQ(encoder_geometry.patches.patches[i].heights,
                  decoder_geometry.patches.patches[i].heights) << "patch " << i;
    }
  }
  EXPECT_GT(changed, 0u);  // the second field differs from the first
  // A section of another field is refused, not misread.
  const hf::PositionSection other = CutToBytes(full, 3000.0, -1.0);
  hf::PreparedHeightField fewer = full;
  fewer.patches.patches.pop_back();
  size_t consumed = 0;
  hf::GeometrySection geometry = hf::ParseGeometrySection(full.geometry_section.data(),
                                                          full.geometry_section.size(),
                                                          &consumed, 1).value();
  EXPECT_FALSE(hf::ReconstructPositionSection(fewer, other, &geometry, &consumed, 1).ok());
  // So are coefficients that do not fit their patch's layout (they would come back as zeros).
  hf::PreparedHeightField short_coefficients = full;
  short_coefficients.coefficients[0].pop_back();
  geometry = hf::ParseGeometrySection(full.geometry_section.data(), full.geometry_section.size(),
                                      &consumed, 1).value();
  const auto refused =
      hf::ReconstructPositionSection(short_coefficients, other, &geometry, &consumed, 1);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("do not fit"), std::string::npos);
}

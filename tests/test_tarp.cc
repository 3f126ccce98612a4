#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "coding_test_util.h"
#include "hfcore/coding/tarp_decoder.h"
#include "hfcore/coding/tarp_encoder.h"
#include "hfcore/coding/tarp_model.h"
#include "hfcore/coding/wavelet.h"

namespace {

using hf::WaveletMode;

struct Fixture {
  hf::WaveletLayout layout;
  std::vector<double> heights;
  std::vector<double> coefficients;
};

Fixture MakeFixture(int w, int h, WaveletMode mode, uint32_t seed, double scale = 1.0) {
  Fixture f;
  const std::vector<uint8_t> mask = hftest::BlobMask(w, h, seed);
  auto layout = hf::MakeWaveletLayout(mask, w, h, mode, 4);
  EXPECT_TRUE(layout.ok());
  f.layout = layout.value();
  f.heights = hftest::SmoothHeights(w, h, seed);
  for (size_t i = 0; i < f.heights.size(); ++i) f.heights[i] = mask[i] ? f.heights[i] * scale : 0;
  f.coefficients = f.heights;
  EXPECT_TRUE(hf::ForwardWavelet(f.layout, &f.coefficients).ok());
  return f;
}

// Squared height error over the mask of decoded coefficients against the original heights.
double HeightError(const Fixture &f, const std::vector<double> &decoded) {
  std::vector<double> heights = decoded;
  EXPECT_TRUE(hf::InverseWavelet(f.layout, &heights).ok());
  double sum = 0;
  for (size_t i = 0; i < heights.size(); ++i) {
    if (f.layout.pixel_mask[i]) sum += (heights[i] - f.heights[i]) * (heights[i] - f.heights[i]);
  }
  return sum;
}

TEST(Tarp, ContextProbabilityEqualsTheDivisionForEveryCount) {
  // The significance models divide by a multiplication with a reciprocal: exact for every
  // count pair a model can hold.
  using Contexts = hf::tarp_internal::SignificanceContexts;
  size_t mismatches = 0;
  for (uint32_t total = 0; total < Contexts::kCountLimit; ++total) {
    for (uint32_t ones = 0; ones <= total; ++ones) {
      for (int bin = 0; bin < Contexts::kBins; ++bin) {
        const uint64_t numerator =
            uint64_t{ones} * hf::kProbabilityOne + uint64_t{Contexts::Prior(bin)} * Contexts::kPriorWeight;
        const uint32_t divided =
            hf::ClampProbability(static_cast<uint32_t>(numerator / (total + Contexts::kPriorWeight)));
        mismatches += Contexts::CountProbability(total - ones, ones, bin) != divided;
      }
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(Tarp, EveryTruncationPointDecodesExactly) {
  for (WaveletMode mode : {WaveletMode::kShapeAdaptive, WaveletMode::kZeroPadding}) {
    SCOPED_TRACE(mode == WaveletMode::kShapeAdaptive ? "SA" : "ZP");
    const Fixture f = MakeFixture(72, 53, mode, 21);
    const int min_exponent = -12;
    const auto encoded = hf::EncodeTarp(f.layout, f.coefficients, min_exponent);
    ASSERT_TRUE(encoded.ok()) << encoded.status().message();
    const hf::TarpEncoding &e = encoded.value();
    double max_abs = 0;
    for (double c : f.coefficients) max_abs = std::max(max_abs, std::fabs(c));
    EXPECT_EQ(e.max_exponent, static_cast<int>(std::floor(std::log2(max_abs))));
    ASSERT_EQ(e.num_passes, 2 * (e.max_exponent - min_exponent) + 1);
    ASSERT_EQ(e.points.size(), static_cast<size_t>(e.num_passes + 1));
    EXPECT_EQ(e.points.back().bytes, e.stream.size());
    EXPECT_EQ(e.points[0].bytes, 0u);
    EXPECT_NEAR(e.points[0].distortion, HeightError(f, std::vector<double>(f.coefficients.size())),
                1e-9 * e.points[0].distortion);

    int rises = 0;
    for (size_t k = 0; k < e.points.size(); ++k) {
      const hf::TarpTruncationPoint &point = e.points[k];
      ASSERT_EQ(point.passes, static_cast<int>(k));
      if (k > 0) {
        EXPECT_GE(point.bytes, e.points[k - 1].bytes);
        if (point.distortion > e.points[k - 1].distortion) {
          ++rises;
          std::printf("  distortion rises at pass %zu: %.6g -> %.6g\n", k,
                      e.points[k - 1].distortion, point.distortion);
        }
      }
      // Exactly `bytes` bytes, followed by junk the decoder must not look at.
      std::vector<uint8_t> framed(e.stream.begin(), e.stream.begin() + point.bytes);
      framed.insert(framed.end(), {0xFF, 0xA5, 0x5A, 0xFF});
      const auto truncated = hf::DecodeTarp(f.layout, framed.data(), point.bytes, e.max_exponent,
                                            min_exponent, point.passes);
      ASSERT_TRUE(truncated.ok()) << truncated.status().message();
      const auto full = hf::DecodeTarp(f.layout, e.stream.data(), e.stream.size(), e.max_exponent,
                                       min_exponent, point.passes);
      ASSERT_TRUE(full.ok());
      ASSERT_EQ(truncated.value(), full.value()) << "pass " << k;  // bit-exact
      for (size_t i = 0; i < f.coefficients.size(); ++i) {
        if (!f.layout.coefficient_mask[i]) {
          ASSERT_EQ(truncated.value()[i], 0.0);
        }
      }
      const double error = HeightError(f, truncated.value());
      EXPECT_NEAR(error, point.distortion, 1e-9 * e.points[0].distortion + 1e-12) << "pass " << k;
    }
    // SA-DWT: never. Zero padding: coefficients whose synthesis straddles the mask boundary
    // can raise the in-mask error when they are coded (the error outside the mask is not
    // counted), so a few rises are possible; the rate allocation's convex hull skips them.
    if (mode == WaveletMode::kShapeAdaptive) {
      EXPECT_EQ(rises, 0);
    } else {
      EXPECT_LE(rises, 3);
    }
    EXPECT_LT(e.points.back().distortion, 1e-6 * e.points[0].distortion);
    // After the last pass a coefficient is off by < 2^e_min (never significant) or by at most
    // 2^e_min / 2 (significant: the refinement interval's half width).
    const auto finest = hf::DecodeTarp(f.layout, e.stream.data(), e.stream.size(), e.max_exponent,
                                       min_exponent, e.num_passes);
    ASSERT_TRUE(finest.ok());
    for (size_t i = 0; i < f.coefficients.size(); ++i) {
      const double bound = std::ldexp(finest.value()[i] == 0.0 ? 1.0 : 0.5, min_exponent);
      ASSERT_LE(std::fabs(finest.value()[i] - f.coefficients[i]), bound);
    }
    std::printf("%s: %zu coefficients, %d passes, %zu bytes, RMS %.3g -> %.3g\n",
                mode == WaveletMode::kShapeAdaptive ? "SA" : "ZP", f.layout.num_coefficients,
                e.num_passes, e.stream.size(),
                std::sqrt(e.points[0].distortion / hftest::CountSet(f.layout.pixel_mask)),
                std::sqrt(e.points.back().distortion / hftest::CountSet(f.layout.pixel_mask)));
  }
}

// A stream cut a byte short of a truncation point no longer reproduces it (checked on the
// later passes, where every byte carries many symbols).
TEST(Tarp, TruncationLengthsAreTight) {
  const Fixture f = MakeFixture(48, 40, WaveletMode::kShapeAdaptive, 5);
  const auto encoded = hf::EncodeTarp(f.layout, f.coefficients, -10);
  ASSERT_TRUE(encoded.ok());
  const hf::TarpEncoding &e = encoded.value();
  int differing = 0, checked = 0;
  for (size_t k = e.points.size() / 2; k < e.points.size(); ++k) {
    const hf::TarpTruncationPoint &point = e.points[k];
    if (point.bytes == 0 || point.bytes == e.points[k - 1].bytes) continue;
    const auto exact =
        hf::DecodeTarp(f.layout, e.stream.data(), point.bytes, e.max_exponent, -10, point.passes);
    const auto shorter = hf::DecodeTarp(f.layout, e.stream.data(), point.bytes - 1, e.max_exponent,
                                        -10, point.passes);
    ASSERT_TRUE(exact.ok() && shorter.ok());
    differing += exact.value() != shorter.value();
    ++checked;
  }
  ASSERT_GT(checked, 5);
  EXPECT_GE(differing, checked - 1);
}

TEST(Tarp, DegenerateInputs) {
  // All-zero heights: no passes, one point.
  Fixture f = MakeFixture(30, 20, WaveletMode::kShapeAdaptive, 3, 0.0);
  auto encoded = hf::EncodeTarp(f.layout, f.coefficients, -8);
  ASSERT_TRUE(encoded.ok());
  EXPECT_EQ(encoded.value().num_passes, 0);
  ASSERT_EQ(encoded.value().points.size(), 1u);
  EXPECT_EQ(encoded.value().points[0].distortion, 0.0);
  EXPECT_TRUE(encoded.value().stream.empty());
  auto decoded = hf::DecodeTarp(f.layout, nullptr, 0, 0, -8, 0);
  ASSERT_TRUE(decoded.ok());
  EXPECT_EQ(decoded.value(), std::vector<double>(f.coefficients.size(), 0.0));

  // Coarsest plane below e_min: nothing to code either, distortion = energy.
  f = MakeFixture(30, 20, WaveletMode::kShapeAdaptive, 3, 1e-6);
  encoded = hf::EncodeTarp(f.layout, f.coefficients, 0);
  ASSERT_TRUE(encoded.ok());
  EXPECT_EQ(encoded.value().num_passes, 0);
  EXPECT_LT(encoded.value().max_exponent, 0);
  EXPECT_GT(encoded.value().points[0].distortion, 0.0);

  // Empty mask and empty grid.
  for (int w : {0, 9}) {
    auto layout =
        hf::MakeWaveletLayout(std::vector<uint8_t>(w * 4, 0), w, 4, WaveletMode::kShapeAdaptive, 4);
    ASSERT_TRUE(layout.ok());
    encoded = hf::EncodeTarp(layout.value(), std::vector<double>(w * 4, 0.0), -5);
    ASSERT_TRUE(encoded.ok());
    EXPECT_EQ(encoded.value().num_passes, 0);
  }

  // A single coefficient, both signs and exact powers of two.
  auto layout = hf::MakeWaveletLayout({1}, 1, 1, WaveletMode::kShapeAdaptive, 4);
  ASSERT_TRUE(layout.ok());
  for (double value : {1.0, -1.0, 3.75, -0.3, 1024.0}) {
    encoded = hf::EncodeTarp(layout.value(), {value}, -20);
    ASSERT_TRUE(encoded.ok());
    const auto &e = encoded.value();
    decoded = hf::DecodeTarp(layout.value(), e.stream.data(), e.stream.size(), e.max_exponent, -20,
                             e.num_passes);
    ASSERT_TRUE(decoded.ok());
    EXPECT_NEAR(decoded.value()[0], value, std::ldexp(1.0, -21)) << value;
    decoded =
        hf::DecodeTarp(layout.value(), e.stream.data(), e.points[1].bytes, e.max_exponent, -20, 1);
    ASSERT_TRUE(decoded.ok());
    EXPECT_EQ(decoded.value()[0], std::copysign(1.5 * std::ldexp(1.0, e.max_exponent), value));
  }
}

TEST(Tarp, RejectsBadArguments) {
  const Fixture f = MakeFixture(20, 16, WaveletMode::kShapeAdaptive, 4);
  std::vector<double> bad = f.coefficients;
  for (size_t i = 0; i < bad.size(); ++i) {
    if (f.layout.coefficient_mask[i]) {
      bad[i] = std::nan("");
      break;
    }
  }
  EXPECT_EQ(hf::EncodeTarp(f.layout, bad, -10).status().code(), hf::Status::kInvalidArgument);
  EXPECT_FALSE(hf::EncodeTarp(f.layout, std::vector<double>(3), -10).ok());
  const auto too_deep = hf::EncodeTarp(f.layout, f.coefficients, -200);
  ASSERT_FALSE(too_deep.ok());
  EXPECT_NE(too_deep.status().message().find("bit planes"), std::string::npos);
  EXPECT_FALSE(hf::EncodeTarp(f.layout, f.coefficients, -5000).ok());

  const auto encoded = hf::EncodeTarp(f.layout, f.coefficients, -10);
  ASSERT_TRUE(encoded.ok());
  const auto &e = encoded.value();
  const auto too_many = hf::DecodeTarp(f.layout, e.stream.data(), e.stream.size(), e.max_exponent,
                                       -10, e.num_passes + 1);
  EXPECT_EQ(too_many.status().code(), hf::Status::kCorruptData);
  EXPECT_FALSE(
      hf::DecodeTarp(f.layout, e.stream.data(), e.stream.size(), e.max_exponent, -10, -1).ok());
  EXPECT_FALSE(hf::DecodeTarp(f.layout, e.stream.data(), e.stream.size(), 2000, -10, 1).ok());
  EXPECT_FALSE(hf::DecodeTarp(f.layout, e.stream.data(), e.stream.size(), 60, -10, 1).ok());
  hf::WaveletLayout inconsistent = f.layout;
  inconsistent.pixel_mask.pop_back();
  EXPECT_FALSE(
      hf::DecodeTarp(inconsistent, e.stream.data(), e.stream.size(), e.max_exponent, -10, 1).ok());
}

TEST(Tarp, GarbageStreamsDecodeToBoundedValues) {
  const Fixture f = MakeFixture(40, 30, WaveletMode::kShapeAdaptive, 8);
  std::mt19937 rng(2);
  std::vector<uint8_t> garbage(500);
  for (uint8_t &b : garbage) b = static_cast<uint8_t>(rng());
  const int max_exponent = 3, min_exponent = -15;
  const auto decoded = hf::DecodeTarp(f.layout, garbage.data(), garbage.size(), max_exponent,
                                      min_exponent, hf::TarpPassCount(max_exponent, min_exponent));
  ASSERT_TRUE(decoded.ok());
  for (double c : decoded.value()) {
    ASSERT_TRUE(std::isfinite(c));
    ASSERT_LT(std::fabs(c), std::ldexp(1.0, max_exponent + 1));
  }
}

}  // namespace

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "coding_test_util.h"
#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/bit_model.h"

namespace {

constexpr uint32_t kMagicBegin = 0xC0DEFACEu;
constexpr uint32_t kMagicEnd = 0x5EA1ED00u;

// A random mix of the three symbol kinds, replayable on the decoder side.
struct Symbol {
  enum Kind { kExternal, kAdaptive, kRaw } kind;
  uint32_t value;  // bit, or raw value
  uint32_t param;  // probability (external), context (adaptive), bit count (raw)
};

std::vector<Symbol> MakeSymbols(size_t count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<Symbol> symbols;
  for (size_t i = 0; i < count; ++i) {
    const uint32_t kind = rng() % 3;
    if (kind == 0) {
      const uint32_t p = 1 + rng() % (hf::kProbabilityOne - 1);
      symbols.push_back({Symbol::kExternal, (rng() % hf::kProbabilityOne) < p, p});
    } else if (kind == 1) {
      const uint32_t context = rng() % 4;  // context c produces ones with probability c/4+0.1
      symbols.push_back(
          {Symbol::kAdaptive, hftest::Uniform01(rng) < 0.1 + 0.25 * context, context});
    } else {
      const uint32_t bits = rng() % 33;
      const uint32_t value = bits == 32 ? rng() : (rng() & ((1u << bits) - 1));
      symbols.push_back({Symbol::kRaw, value, bits});
    }
  }
  return symbols;
}

void EncodeSymbol(const Symbol &s, std::vector<hf::AdaptiveBitModel> *models,
                  hf::ArithmeticEncoder *enc) {
  switch (s.kind) {
    case Symbol::kExternal:
      enc->EncodeBit(s.value != 0, s.param);
      break;
    case Symbol::kAdaptive:
      enc->EncodeAdaptiveBit(s.value != 0, &(*models)[s.param]);
      break;
    case Symbol::kRaw:
      enc->EncodeRawBits(s.value, static_cast<int>(s.param));
      break;
  }
}

uint32_t DecodeSymbol(const Symbol &s, std::vector<hf::AdaptiveBitModel> *models,
                      hf::ArithmeticDecoder *dec) {
  switch (s.kind) {
    case Symbol::kExternal:
      return dec->DecodeBit(s.param);
    case Symbol::kAdaptive:
      return dec->DecodeAdaptiveBit(&(*models)[s.param]);
    case Symbol::kRaw:
      return dec->DecodeRawBits(static_cast<int>(s.param));
  }
  return 0;
}

TEST(ArithmeticCoder, AdaptiveProbabilityEqualsTheDivisionForEveryCount) {
  // The adaptive model divides by a multiplication with a reciprocal: exact for every count
  // pair a model can hold.
  size_t mismatches = 0;
  for (uint32_t total = 0; total < hf::AdaptiveBitModel::kCountLimit; ++total) {
    for (uint32_t ones = 0; ones <= total; ++ones) {
      const uint32_t divided =
          hf::ClampProbability(((2 * ones + 1) << hf::kProbabilityBits) / (2 * total + 2));
      mismatches += hf::AdaptiveBitModel::Probability(total - ones, ones) != divided;
    }
  }
  EXPECT_EQ(mismatches, 0u);
}

TEST(ArithmeticCoder, RoundTripWithMarkers) {
  for (uint32_t seed : {1u, 2u, 3u}) {
    const std::vector<Symbol> symbols = MakeSymbols(20000, seed);
    hf::ArithmeticEncoder enc;
    std::vector<hf::AdaptiveBitModel> models(4);
    enc.EncodeRawBits(kMagicBegin, 32);
    for (const Symbol &s : symbols) EncodeSymbol(s, &models, &enc);
    enc.EncodeRawBits(kMagicEnd, 32);
    const std::vector<uint8_t> stream = enc.Finish();

    hf::ArithmeticDecoder dec(stream.data(), stream.size());
    std::vector<hf::AdaptiveBitModel> dmodels(4);
    ASSERT_EQ(dec.DecodeRawBits(32), kMagicBegin);
    for (size_t i = 0; i < symbols.size(); ++i) {
      ASSERT_EQ(DecodeSymbol(symbols[i], &dmodels, &dec), symbols[i].value) << "symbol " << i;
    }
    EXPECT_EQ(dec.DecodeRawBits(32), kMagicEnd);
    EXPECT_TRUE(dec.InsideInterval());
  }
}

TEST(ArithmeticCoder, EveryMarkDecodesWithExactlyItsLengthAndIsMinimal) {
  const std::vector<Symbol> symbols = MakeSymbols(1500, 11);
  hf::ArithmeticEncoder enc;
  std::vector<hf::AdaptiveBitModel> models(4);
  enc.Mark();  // before anything: length 0
  for (const Symbol &s : symbols) {
    EncodeSymbol(s, &models, &enc);
    enc.Mark();
  }
  const std::vector<uint8_t> stream = enc.Finish();
  const std::vector<size_t> &lengths = enc.mark_lengths();
  ASSERT_EQ(lengths.size(), symbols.size() + 1);
  EXPECT_EQ(lengths.front(), 0u);
  EXPECT_EQ(lengths.back(), stream.size());  // the flush is minimal too

  size_t proven_minimal = 0;
  for (size_t mark = 0; mark < lengths.size(); ++mark) {
    if (mark > 0) {
      ASSERT_LE(lengths[mark - 1], lengths[mark]);
    }
    ASSERT_LE(lengths[mark], stream.size());
    // Exactly L bytes, in a buffer of exactly that size (an over-read would be out of bounds).
    const std::vector<uint8_t> prefix(stream.begin(), stream.begin() + lengths[mark]);
    hf::ArithmeticDecoder dec(prefix.data(), prefix.size());
    std::vector<hf::AdaptiveBitModel> dmodels(4);
    for (size_t i = 0; i < mark; ++i) {
      ASSERT_EQ(DecodeSymbol(symbols[i], &dmodels, &dec), symbols[i].value)
          << "mark " << mark << " symbol " << i << " with " << prefix.size() << " bytes";
    }
    ASSERT_TRUE(dec.InsideInterval()) << "mark " << mark;

    // One byte less: the code value leaves the mark's interval, so either a symbol decodes
    // wrongly or the decoder ends outside the interval.
    if (lengths[mark] == 0) continue;
    const std::vector<uint8_t> shorter(stream.begin(), stream.begin() + lengths[mark] - 1);
    hf::ArithmeticDecoder short_dec(shorter.data(), shorter.size());
    std::vector<hf::AdaptiveBitModel> smodels(4);
    bool all_right = true;
    for (size_t i = 0; i < mark && all_right; ++i) {
      all_right = DecodeSymbol(symbols[i], &smodels, &short_dec) == symbols[i].value;
    }
    EXPECT_FALSE(all_right && short_dec.InsideInterval()) << "mark " << mark << " not minimal";
    ++proven_minimal;
  }
  EXPECT_GT(proven_minimal, symbols.size() / 2);
}

TEST(ArithmeticCoder, EmptyStream) {
  hf::ArithmeticEncoder enc;
  enc.Mark();
  const std::vector<uint8_t> stream = enc.Finish();
  EXPECT_TRUE(stream.empty());
  ASSERT_EQ(enc.mark_lengths().size(), 1u);
  EXPECT_EQ(enc.mark_lengths()[0], 0u);
  hf::ArithmeticDecoder dec(nullptr, 0);
  EXPECT_TRUE(dec.InsideInterval());
}

TEST(ArithmeticCoder, CostIsCloseToEntropy) {
  std::mt19937 rng(5);
  const double p = 0.05;
  const int n = 200000;
  hf::ArithmeticEncoder external, adaptive;
  hf::AdaptiveBitModel model;
  std::vector<uint8_t> bits(n);
  int ones = 0;
  for (int i = 0; i < n; ++i) {
    bits[i] = hftest::Uniform01(rng) < p;
    ones += bits[i];
    external.EncodeBitWithProbability(bits[i], p);
    adaptive.EncodeAdaptiveBit(bits[i], &model);
  }
  const double q = static_cast<double>(ones) / n;
  const double entropy_bits = n * -(q * std::log2(q) + (1 - q) * std::log2(1 - q));
  const double ideal_external = -(ones * std::log2(p) + (n - ones) * std::log2(1 - p));
  const double external_bits = 8.0 * external.Finish().size();
  const double adaptive_bits = 8.0 * adaptive.Finish().size();
  EXPECT_LT(external_bits, ideal_external * 1.002 + 32);
  EXPECT_LT(adaptive_bits, entropy_bits * 1.02 + 32);
  EXPECT_GT(external_bits, ideal_external * 0.99);  // no miscounting: cannot beat the source

  // Raw bits cost one bit each.
  hf::ArithmeticEncoder raw;
  for (int i = 0; i < 10000; ++i) raw.EncodeRawBits(rng(), 32);
  EXPECT_NEAR(raw.Finish().size(), 40000.0, 8.0);
}

TEST(ArithmeticCoder, ExtremeAndInvalidProbabilitiesStillRoundTrip) {
  const double probabilities[] = {0.0, 1.0, -3.0, 7.0, std::nan(""), 1e-300, 1.0 - 1e-17, 0.5};
  std::mt19937 rng(9);
  std::vector<std::pair<bool, double>> coded;
  hf::ArithmeticEncoder enc;
  for (int i = 0; i < 4000; ++i) {
    const double p = probabilities[rng() % 8];
    const bool bit = rng() & 1;  // often the "impossible" symbol
    enc.EncodeBitWithProbability(bit, p);
    coded.push_back({bit, p});
  }
  const std::vector<uint8_t> stream = enc.Finish();
  hf::ArithmeticDecoder dec(stream.data(), stream.size());
  for (const auto &[bit, p] : coded) ASSERT_EQ(dec.DecodeBitWithProbability(p), bit);
  // A surprise costs at most 12 bits.
  EXPECT_LE(stream.size() * 8.0, 4000 * 12.0 + 32);
}

TEST(ArithmeticCoder, QuantizationIsMonotoneAndClamped) {
  EXPECT_EQ(hf::QuantizeProbability(0.0), hf::kMinProbability);
  EXPECT_EQ(hf::QuantizeProbability(1.0), hf::kMaxProbability);
  EXPECT_EQ(hf::QuantizeProbability(std::nan("")), hf::kProbabilityHalf);
  EXPECT_EQ(hf::QuantizeProbability(0.5), hf::kProbabilityHalf);
  uint32_t previous = 0;
  for (int i = 0; i <= 1000; ++i) {
    const uint32_t q = hf::QuantizeProbability(i / 1000.0);
    EXPECT_GE(q, previous);
    EXPECT_GE(q, hf::kMinProbability);
    EXPECT_LE(q, hf::kMaxProbability);
    previous = q;
  }
}

TEST(ArithmeticCoder, GarbageInputDecodesWithoutFault) {
  std::mt19937 rng(13);
  for (size_t size : {0u, 1u, 3u, 4u, 5u, 100u}) {
    std::vector<uint8_t> garbage(size);
    for (uint8_t &b : garbage) b = static_cast<uint8_t>(rng());
    hf::ArithmeticDecoder dec(garbage.data(), garbage.size());
    hf::AdaptiveBitModel model;
    uint64_t ones = 0;
    for (int i = 0; i < 20000; ++i) {
      ones += dec.DecodeBit(1 + rng() % 65535);
      ones += dec.DecodeAdaptiveBit(&model);
      ones += dec.DecodeRawBits(7) & 1;
    }
    EXPECT_LE(ones, 60000u);
  }
}

}  // namespace

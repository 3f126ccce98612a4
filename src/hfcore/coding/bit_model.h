// Probabilities for the binary arithmetic coder: fixed-point quantization of external
// probabilities and an adaptive (counting) model for context coding. Integer-only once
// quantized, so encoder and decoder agree bit for bit.
#ifndef HFCORE_CODING_BIT_MODEL_H_
#define HFCORE_CODING_BIT_MODEL_H_

#include <cstdint>

namespace hf {

// Probabilities are in units of 2^-16. The coder clamps to [kMinProbability, kProbabilityOne -
// kMinProbability]: a symbol never costs more than 12 bits, and neither side can get a zero-
// width interval.
constexpr int kProbabilityBits = 16;
constexpr uint32_t kProbabilityOne = uint32_t{1} << kProbabilityBits;
constexpr uint32_t kProbabilityHalf = kProbabilityOne / 2;
constexpr uint32_t kMinProbability = 16;
constexpr uint32_t kMaxProbability = kProbabilityOne - kMinProbability;

inline uint32_t ClampProbability(uint32_t probability) {
  return probability < kMinProbability   ? kMinProbability
         : probability > kMaxProbability ? kMaxProbability
                                         : probability;
}

// Probability of a one given as a double (e.g. tarp's estimate), rounded to the coder's
// fixed point. NaN maps to one half. Both sides must call this on bit-identical doubles.
inline uint32_t QuantizeProbability(double probability_of_one) {
  if (!(probability_of_one >= 0.0))
    return probability_of_one < 0.0 ? kMinProbability : kProbabilityHalf;
  if (probability_of_one >= 1.0) return kMaxProbability;
  return ClampProbability(static_cast<uint32_t>(probability_of_one * kProbabilityOne + 0.5));
}

// Adaptive estimate of P(bit = 1) for one context: Krichevsky-Trofimov counts, halved when
// their sum reaches kCountLimit so that the model follows slow drifts of the statistics.
class AdaptiveBitModel {
 public:
  static constexpr uint32_t kCountLimit = 1024;

  uint32_t probability_of_one() const { return Probability(zeros_, ones_); }

  // (ones + 1/2) / (total + 1), in 2^-16 units, for zeros + ones < kCountLimit:
  // ClampProbability(((2 ones + 1) << 16) / (2 (zeros + ones) + 2)), the division done as a
  // multiplication by the reciprocal (exact: the numerator is below 2^27 and the denominator
  // at most 2^11, so with m = ceil(2^38 / d) = (2^38 + e) / d, e < d, the error n e / (d 2^38)
  // stays below 1 / d; tests check every count pair).
  static uint32_t Probability(uint32_t zeros, uint32_t ones) {
    const uint64_t numerator = uint64_t{2 * ones + 1} << kProbabilityBits;
    return ClampProbability(
        static_cast<uint32_t>((numerator * Reciprocals()[zeros + ones]) >> kReciprocalShift));
  }

  void Update(bool bit) {
    if (bit) {
      ++ones_;
    } else {
      ++zeros_;
    }
    if (zeros_ + ones_ >= kCountLimit) {
      zeros_ = (zeros_ + 1) / 2;
      ones_ = (ones_ + 1) / 2;
    }
  }

 private:
  static constexpr int kReciprocalShift = 38;
  // value[t] = ceil(2^38 / (2 t + 2)) for a total t = zeros + ones.
  struct ReciprocalTable {
    uint64_t value[kCountLimit] = {};
    constexpr ReciprocalTable() {
      for (uint32_t t = 0; t < kCountLimit; ++t) {
        const uint64_t d = 2 * uint64_t{t} + 2;
        value[t] = ((uint64_t{1} << kReciprocalShift) + d - 1) / d;
      }
    }
  };
  static const uint64_t *Reciprocals() {
    static constexpr ReciprocalTable kTable;
    return kTable.value;
  }

  uint32_t zeros_ = 0;
  uint32_t ones_ = 0;
};

}  // namespace hf

#endif  // HFCORE_CODING_BIT_MODEL_H_

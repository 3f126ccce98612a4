// Shared by tarp_encoder.cc and tarp_decoder.cc: pass numbering, coding state and the scans of
// the significance and refinement passes, written once so that both sides run the identical
// floating-point sequence of the tarp filter.
#ifndef HFCORE_CODING_TARP_MODEL_H_
#define HFCORE_CODING_TARP_MODEL_H_

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "hfcore/coding/bit_model.h"
#include "hfcore/coding/tarp_encoder.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/status.h"

namespace hf {
namespace tarp_internal {

// Tarp filter (DESIGN.md "Tarp coding"): alpha = 0.6, beta = (1 - alpha)^2 / (2 alpha).
constexpr double kAlpha = 0.6;
constexpr double kBeta = (1.0 - kAlpha) * (1.0 - kAlpha) / (2.0 * kAlpha);

inline Status ValidateExponents(int max_exponent, int min_exponent, const char *what) {
  for (const int e : {max_exponent, min_exponent}) {
    if (e < kTarpMinExponent || e > kTarpMaxExponent) {
      return InvalidArgument(std::string(what) + ": bit-plane exponent " + std::to_string(e) +
                             " outside " + std::to_string(kTarpMinExponent) + ".." +
                             std::to_string(kTarpMaxExponent));
    }
  }
  if (max_exponent >= min_exponent && max_exponent - min_exponent + 1 > kTarpMaxBitplanes) {
    return InvalidArgument(std::string(what) + ": " +
                           std::to_string(max_exponent - min_exponent + 1) +
                           " bit planes (exponents " + std::to_string(max_exponent) + " to " +
                           std::to_string(min_exponent) + "), at most " +
                           std::to_string(kTarpMaxBitplanes) + " allowed");
  }
  return Status::Ok();
}

// Which bit plane a pass codes, and whether it refines. Pass 0 is the significance pass of
// e_max (nothing to refine yet); then each plane e < e_max has a significance pass followed by
// a refinement pass of the coefficients significant before e.
struct PassInfo {
  int exponent;
  bool refinement;
};
inline PassInfo PassAt(int pass, int max_exponent) {
  if (pass == 0) return {max_exponent, false};
  return {max_exponent - (pass + 1) / 2, pass % 2 == 0};
}

// What both sides know about every coefficient.
struct CodingState {
  explicit CodingState(size_t cells)
      : reconstruction(cells, 0.0), since(cells, 0), significant(cells, 0) {}
  std::vector<double> reconstruction;  // current decoded value
  std::vector<int16_t> since;          // exponent of the plane where it became significant
  std::vector<uint8_t> significant;
};

// Significance pass at threshold 2^exponent. For each coded, not yet significant coefficient
// `code(index, band, row, column, probability)` (row and column within subband `band`) codes
// (or decodes) its significance, sign and reconstruction and returns whether it is significant
// now. The probability estimate is the tarp filter, run per
// subband: forward along the row (p1) and down the columns (p2), then backwards along the row
// (p3). Positions outside the coefficient mask are never coded; p1 and p3 pass over them
// unchanged while p2 still decays and collects.
template <typename Code>
void SignificancePass(const WaveletLayout &layout, int exponent, CodingState *state, Code code) {
  const std::vector<uint8_t> &coded = layout.coefficient_mask;
  std::vector<double> p2;
  std::vector<uint8_t> row_significance;
  for (size_t b = 0; b < layout.subbands.size(); ++b) {
    const Subband &band = layout.subbands[b];
    p2.assign(band.width, 0.0);
    row_significance.assign(band.width, 0);
    for (int y = band.y0; y < band.y0 + band.height; ++y) {
      const size_t row = static_cast<size_t>(y) * layout.width + band.x0;
      double p1 = 0.0;
      for (int c = 0; c < band.width; ++c) {
        const size_t index = row + c;
        if (!coded[index]) {
          p2[c] = p1 + kAlpha * p2[c];
          continue;
        }
        bool significant = state->significant[index] != 0;
        if (!significant) {
          const double probability = kAlpha * (p1 + p2[c]);
          significant = code(index, b, y - band.y0, c, probability);
          if (significant) {
            state->significant[index] = 1;
            state->since[index] = static_cast<int16_t>(exponent);
          }
        }
        const double v = significant ? 1.0 : 0.0;
        row_significance[c] = significant;
        p1 = kAlpha * p1 + kBeta * v;
        p2[c] = p1 + kAlpha * p2[c];
      }
      double p3 = 0.0;
      for (int c = band.width - 1; c >= 0; --c) {
        p2[c] += kAlpha * p3;
        if (coded[row + c]) p3 = kAlpha * p3 + kBeta * (row_significance[c] ? 1.0 : 0.0);
      }
    }
  }
}

// Context modelling of the significance symbols. Tarp's estimate p alone ignores two things a
// wavelet coder can know: how well calibrated p is in each subband, and whether the parent
// coefficient (same orientation, next coarser level; the LL band for the coarsest level) is
// already significant. Each symbol therefore picks an adaptive model by (subband, parent
// significant, bin of p); a model starts at the bin's own probability (prior weight
// kPriorWeight) so that small patches pay nothing for learning. Integer-only, so both sides
// agree bit for bit.
class SignificanceContexts {
 public:
  static constexpr int kBins = 13;
  static constexpr uint32_t kPriorWeight = 6;
  static constexpr uint32_t kCountLimit = 512;
  static_assert(uint64_t{kCountLimit} * kProbabilityOne + 65536 * kPriorWeight < (uint64_t{1} << 26),
                "CountProbability()'s reciprocals are exact for numerators below 2^26");

  // The parent of every position, kept per subband as a row offset per row and a column per
  // column (parent = row_offset[y] + column[x]), not per position: the decoder builds one
  // model per patch plane, and the colour planes would each copy a W x H table.
  explicit SignificanceContexts(const WaveletLayout &layout)
      : parents_(layout.subbands.size()), counts_(layout.subbands.size() * 2 * kBins) {
    // Same relative position, scaled to the parent band's size.
    const std::vector<Subband> &bands = layout.subbands;
    for (size_t b = 1; b < bands.size(); ++b) {
      const Subband &band = bands[b];
      int parent = 0;  // LL unless a coarser band of the same orientation exists
      for (size_t c = 1; c < bands.size(); ++c) {
        if (bands[c].orientation == band.orientation && bands[c].level == band.level + 1) {
          parent = static_cast<int>(c);
        }
      }
      const Subband &pb = bands[parent];
      BandParents &p = parents_[b];
      p.row_offset.resize(static_cast<size_t>(band.height));
      p.column.resize(static_cast<size_t>(band.width));
      for (int y = 0; y < band.height; ++y) {
        const int py = pb.y0 + std::min(pb.height - 1, y * pb.height / band.height);
        p.row_offset[y] = static_cast<int32_t>(static_cast<size_t>(py) * layout.width);
      }
      for (int x = 0; x < band.width; ++x) {
        p.column[x] =
            static_cast<int32_t>(pb.x0 + std::min(pb.width - 1, x * pb.width / band.width));
      }
    }
  }

  // Position (row, column) of subband `band`: its parent's index, -1 for the LL band.
  int32_t Parent(size_t band, int row, int column) const {
    const BandParents &p = parents_[band];
    return p.row_offset.empty() ? -1 : p.row_offset[row] + p.column[column];
  }
  // The same split for a scan along a row: Parent() = ParentRowOffset() + ParentColumns()[column]
  // (nullptr for the LL band).
  int32_t ParentRowOffset(size_t band, int row) const {
    const BandParents &p = parents_[band];
    return p.row_offset.empty() ? 0 : p.row_offset[row];
  }
  const int32_t *ParentColumns(size_t band) const {
    const BandParents &p = parents_[band];
    return p.row_offset.empty() ? nullptr : p.column.data();
  }
  // The model's probability for a position of subband `band` whose parent is `parent`
  // (Parent(); -1: none), given tarp's estimate and the significance map; selects the model
  // that Update() then adapts.
  uint32_t ProbabilityWithParent(size_t band, int32_t parent, double tarp_probability,
                                 const uint8_t *significant) {
    int bin = 0;
    while (bin < kBins - 1 && tarp_probability >= BinEdge(bin)) ++bin;
    const int parent_significant = parent >= 0 && significant[parent] ? 1 : 0;
    current_ = (band * 2 + parent_significant) * kBins + bin;
    const Counts &c = counts_[current_];
    return CountProbability(c.zeros, c.ones, bin);
  }
  uint32_t Probability(size_t band, int row, int column, double tarp_probability,
                       const uint8_t *significant) {
    return ProbabilityWithParent(band, Parent(band, row, column), tarp_probability, significant);
  }

  // The model's probability for counts with zeros + ones < kCountLimit in bin `bin`:
  // ClampProbability((ones * 2^16 + prior * kPriorWeight) / (zeros + ones + kPriorWeight)),
  // the division done as a multiplication by the reciprocal (exact: Reciprocals(); tests check
  // every count pair).
  static uint32_t CountProbability(uint32_t zeros, uint32_t ones, int bin) {
    const uint64_t numerator = uint64_t{ones} * kProbabilityOne + BinPrior(bin) * kPriorWeight;
    const uint64_t reciprocal = Reciprocals()[zeros + ones + kPriorWeight];
    return ClampProbability(static_cast<uint32_t>((numerator * reciprocal) >> kReciprocalShift));
  }
  static uint32_t Prior(int bin) { return BinPrior(bin); }

  void Update(bool significant) {
    Counts &c = counts_[current_];
    if (significant) {
      ++c.ones;
    } else {
      ++c.zeros;
    }
    if (c.zeros + c.ones >= kCountLimit) {
      c.zeros = (c.zeros + 1) / 2;
      c.ones = (c.ones + 1) / 2;
    }
  }

 private:
  struct Counts {
    uint32_t zeros = 0, ones = 0;
  };
  // floor(n / d) = (n * ceil(2^40 / d)) >> 40 for every n < 2^26 and d < 2^10: with
  // m = ceil(2^40 / d) = (2^40 + e) / d, 0 <= e < d, the error n * e / (d * 2^40) stays below
  // 1 / d, so the quotient's integer part is exact. Denominators: zeros + ones + kPriorWeight,
  // from kPriorWeight = 6 (so n * m < 2^26 * 2^38 fits in 64 bits) to below kCountLimit +
  // kPriorWeight.
  static constexpr int kReciprocalShift = 40;
  static constexpr uint32_t kDenominators = kCountLimit + kPriorWeight;
  static_assert(kDenominators <= 1024, "the reciprocals are exact for denominators below 2^10");
  struct ReciprocalTable {
    uint64_t value[kDenominators] = {};
    constexpr ReciprocalTable() {
      for (uint32_t d = 1; d < kDenominators; ++d)
        value[d] = ((uint64_t{1} << kReciprocalShift) + d - 1) / d;
    }
  };
  static const uint64_t *Reciprocals() {
    static constexpr ReciprocalTable kTable;
    return kTable.value;
  }
  // Upper edges of the bins of tarp's estimate, and each bin's starting probability (2^-16).
  static double BinEdge(int bin) {
    static constexpr double kEdges[kBins - 1] = {0.003, 0.007, 0.015, 0.03, 0.05, 0.08,
                                                 0.12,  0.18,  0.25,  0.35, 0.5,  0.7};
    return kEdges[bin];
  }
  static uint32_t BinPrior(int bin) {
    static constexpr uint32_t kPriors[kBins] = {98,   328,  672,  1392, 2540,  4148, 6424,
                                                9632, 13940, 19390, 27440, 38800, 52430};
    return kPriors[bin];
  }

  struct BandParents {
    std::vector<int32_t> row_offset;  // per row of the band: the parent row's index offset
    std::vector<int32_t> column;      // per column: the parent column
  };
  std::vector<BandParents> parents_;  // empty for the LL band (no parent)
  std::vector<Counts> counts_;
  size_t current_ = 0;
};

// Refinement pass at threshold 2^exponent: `refine(index)` is called, in subband order, for
// every coefficient that became significant at a coarser plane.
template <typename Refine>
void RefinementPass(const WaveletLayout &layout, int exponent, const CodingState &state,
                    Refine refine) {
  for (const Subband &band : layout.subbands) {
    for (int y = band.y0; y < band.y0 + band.height; ++y) {
      const size_t row = static_cast<size_t>(y) * layout.width + band.x0;
      for (int c = 0; c < band.width; ++c) {
        const size_t index = row + c;
        if (state.significant[index] && state.since[index] > exponent) refine(index);
      }
    }
  }
}

}  // namespace tarp_internal
}  // namespace hf

#endif  // HFCORE_CODING_TARP_MODEL_H_

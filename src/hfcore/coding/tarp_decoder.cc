#include "hfcore/coding/tarp_decoder.h"

#include <cmath>
#include <string>

#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/grid.h"
#include "hfcore/coding/tarp_model.h"

namespace hf {

StatusOr<std::vector<double>> DecodeTarp(const WaveletLayout &layout, const uint8_t *data,
                                         size_t size, int max_exponent, int min_exponent,
                                         int num_passes) {
  HF_RETURN_IF_ERROR(
      ValidateGrid(layout.width, layout.height, layout.coefficient_mask.size(), "DecodeTarp"));
  if (layout.pixel_mask.size() != layout.coefficient_mask.size() ||
      layout.subband_index.size() != layout.coefficient_mask.size()) {
    return InvalidArgument("DecodeTarp: layout was not made by MakeWaveletLayout");
  }
  HF_RETURN_IF_ERROR(tarp_internal::ValidateExponents(max_exponent, min_exponent, "DecodeTarp"));
  const int available = TarpPassCount(max_exponent, min_exponent);
  if (num_passes < 0 || num_passes > available) {
    return CorruptData("DecodeTarp: " + std::to_string(num_passes) +
                       " passes requested, bit planes " + std::to_string(max_exponent) + " to " +
                       std::to_string(min_exponent) + " have " + std::to_string(available));
  }
  if (size > 0 && data == nullptr) return InvalidArgument("DecodeTarp: no data");

  tarp_internal::CodingState state(layout.coefficient_mask.size());
  tarp_internal::SignificanceContexts contexts(layout);
  ArithmeticDecoder decoder(data, size);
  for (int pass = 0; pass < num_passes; ++pass) {
    const tarp_internal::PassInfo info = tarp_internal::PassAt(pass, max_exponent);
    const double threshold = std::ldexp(1.0, info.exponent);
    if (info.refinement) {
      tarp_internal::RefinementPass(layout, info.exponent, state, [&](size_t index) {
        const double magnitude = std::fabs(state.reconstruction[index]);
        const bool up = decoder.DecodeRawBits(1) != 0;
        const double refined = up ? magnitude + 0.5 * threshold : magnitude - 0.5 * threshold;
        state.reconstruction[index] = state.reconstruction[index] < 0 ? -refined : refined;
      });
    } else {
      tarp_internal::SignificancePass(
          layout, info.exponent, &state,
          [&](size_t index, size_t band, int row, int column, double probability) {
            const bool significant = decoder.DecodeBit(contexts.Probability(
                band, row, column, probability, state.significant.data()));
            contexts.Update(significant);
            if (significant) {
              const bool negative = decoder.DecodeRawBits(1) != 0;
              state.reconstruction[index] = (negative ? -1.5 : 1.5) * threshold;
            }
            return significant;
          });
    }
  }
  return std::move(state.reconstruction);
}

}  // namespace hf

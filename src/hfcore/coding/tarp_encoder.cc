#include "hfcore/coding/tarp_encoder.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/grid.h"
#include "hfcore/coding/tarp_model.h"

namespace hf {
namespace {

// Height-domain squared error of `reconstruction` against `coefficients`, through the (linear)
// inverse transform of the coefficient error.
StatusOr<double> HeightDistortion(const WaveletLayout &layout,
                                  const std::vector<double> &coefficients,
                                  const std::vector<double> &reconstruction,
                                  std::vector<double> *scratch) {
  scratch->resize(coefficients.size());
  for (size_t i = 0; i < coefficients.size(); ++i) {
    (*scratch)[i] = coefficients[i] - reconstruction[i];
  }
  HF_RETURN_IF_ERROR(InverseWavelet(layout, scratch));
  double sum = 0.0;
  for (size_t i = 0; i < scratch->size(); ++i) {
    if (layout.pixel_mask[i]) sum += (*scratch)[i] * (*scratch)[i];
  }
  return sum;
}

}  // namespace

StatusOr<TarpEncoding> EncodeTarp(const WaveletLayout &layout,
                                  const std::vector<double> &coefficients, int min_exponent) {
  HF_RETURN_IF_ERROR(ValidateGrid(layout.width, layout.height, coefficients.size(), "EncodeTarp"));
  if (layout.coefficient_mask.size() != coefficients.size()) {
    return InvalidArgument("EncodeTarp: layout was not made by MakeWaveletLayout");
  }
  double max_magnitude = 0.0;
  for (size_t i = 0; i < coefficients.size(); ++i) {
    if (!layout.coefficient_mask[i]) continue;
    if (!std::isfinite(coefficients[i])) {
      return InvalidArgument("EncodeTarp: coefficient " + std::to_string(i) + " is not finite");
    }
    max_magnitude = std::max(max_magnitude, std::fabs(coefficients[i]));
  }

  TarpEncoding encoding;
  if (max_magnitude > 0.0) {
    encoding.max_exponent = std::ilogb(max_magnitude);
    HF_RETURN_IF_ERROR(
        tarp_internal::ValidateExponents(encoding.max_exponent, min_exponent, "EncodeTarp"));
    encoding.num_passes = TarpPassCount(encoding.max_exponent, min_exponent);
  } else {
    HF_RETURN_IF_ERROR(tarp_internal::ValidateExponents(min_exponent, min_exponent, "EncodeTarp"));
  }

  tarp_internal::CodingState state(coefficients.size());
  tarp_internal::SignificanceContexts contexts(layout);
  std::vector<double> scratch;
  HF_ASSIGN_OR_RETURN(const double initial,
                      HeightDistortion(layout, coefficients, state.reconstruction, &scratch));
  encoding.points.push_back({0, 0, initial});

  ArithmeticEncoder encoder;
  std::vector<double> distortions;
  for (int pass = 0; pass < encoding.num_passes; ++pass) {
    const tarp_internal::PassInfo info = tarp_internal::PassAt(pass, encoding.max_exponent);
    const double threshold = std::ldexp(1.0, info.exponent);
    if (info.refinement) {
      tarp_internal::RefinementPass(layout, info.exponent, state, [&](size_t index) {
        const double magnitude = std::fabs(state.reconstruction[index]);
        const bool up = std::fabs(coefficients[index]) >= magnitude;
        encoder.EncodeRawBits(up, 1);
        const double refined = up ? magnitude + 0.5 * threshold : magnitude - 0.5 * threshold;
        state.reconstruction[index] = state.reconstruction[index] < 0 ? -refined : refined;
      });
    } else {
      tarp_internal::SignificancePass(
          layout, info.exponent, &state,
          [&](size_t index, size_t band, int row, int column, double probability) {
            const bool significant = std::fabs(coefficients[index]) >= threshold;
            encoder.EncodeBit(significant, contexts.Probability(band, row, column, probability,
                                                                state.significant.data()));
            contexts.Update(significant);
            if (significant) {
              const bool negative = coefficients[index] < 0;
              encoder.EncodeRawBits(negative, 1);
              state.reconstruction[index] = (negative ? -1.5 : 1.5) * threshold;
            }
            return significant;
          });
    }
    encoder.Mark();
    HF_ASSIGN_OR_RETURN(const double distortion,
                        HeightDistortion(layout, coefficients, state.reconstruction, &scratch));
    distortions.push_back(distortion);
  }
  encoding.stream = encoder.Finish();
  for (int pass = 0; pass < encoding.num_passes; ++pass) {
    encoding.points.push_back({pass + 1, encoder.mark_lengths()[pass], distortions[pass]});
  }
  return encoding;
}

}  // namespace hf

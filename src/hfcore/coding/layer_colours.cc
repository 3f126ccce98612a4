#include "hfcore/coding/layer_colours.h"

#include <algorithm>
#include <cmath>

namespace hf {

int32_t QuantizeLayerColour(double value, int step_exponent) {
  const double q = std::round(std::ldexp(value - 128.0, -step_exponent));
  const double limit = std::ldexp(1.0, 9 - step_exponent);
  return static_cast<int32_t>(std::clamp(q, -limit, limit));
}

double DequantizeLayerColour(int32_t q, int step_exponent) {
  return 128.0 + std::ldexp(static_cast<double>(q), step_exponent);
}

}  // namespace hf

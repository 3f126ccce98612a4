#include <algorithm>

#include "hfcore/coding/arithmetic_decoder.h"
#include "hfcore/coding/layer_colours.h"

namespace hf {

PointList DecodeLayerColours(const uint8_t *data, size_t size, size_t count, int step_exponent) {
  ArithmeticDecoder coder(data, size);
  std::array<LayerColourModels, 3> models;
  std::array<int32_t, 3> previous = {0, 0, 0};
  const int32_t limit = static_cast<int32_t>(1) << (9 - step_exponent);
  PointList out(count);
  for (size_t i = 0; i < count; ++i) {
    for (int c = 0; c < 3; ++c) {
      LayerColourModels &m = models[c];
      int32_t r = 0;
      if (!coder.DecodeAdaptiveBit(&m.zero)) {
        const bool negative = coder.DecodeAdaptiveBit(&m.sign);
        int bits = 0;
        while (bits < kLayerColourMaxPrefix && coder.DecodeAdaptiveBit(&m.prefix[bits])) ++bits;
        const uint32_t v = (1u << bits) | coder.DecodeRawBits(bits);
        r = negative ? -static_cast<int32_t>(v) : static_cast<int32_t>(v);
      }
      // A damaged stream stays on the scale.
      previous[c] = std::clamp(previous[c] + r, -limit, limit);
      out[i][c] = DequantizeLayerColour(previous[c], step_exponent);
    }
  }
  return out;
}

}  // namespace hf

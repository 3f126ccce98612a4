#include <cstdlib>

#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/layer_colours.h"

namespace hf {

std::vector<uint8_t> EncodeLayerColours(const PointList &ycbcr, int step_exponent,
                                        PointList *decoded) {
  ArithmeticEncoder coder;
  std::array<LayerColourModels, 3> models;
  std::array<int32_t, 3> previous = {0, 0, 0};
  if (decoded) decoded->resize(ycbcr.size());
  for (size_t i = 0; i < ycbcr.size(); ++i) {
    for (int c = 0; c < 3; ++c) {
      const int32_t q = QuantizeLayerColour(ycbcr[i][c], step_exponent);
      const int32_t r = q - previous[c];
      previous[c] = q;
      if (decoded) (*decoded)[i][c] = DequantizeLayerColour(q, step_exponent);
      LayerColourModels &m = models[c];
      coder.EncodeAdaptiveBit(r == 0, &m.zero);
      if (r == 0) continue;
      coder.EncodeAdaptiveBit(r < 0, &m.sign);
      // Exp-Golomb of |r| - 1 with an adaptive unary prefix.
      const uint32_t v = static_cast<uint32_t>(std::abs(r));  // >= 1
      int bits = 0;
      while ((v >> (bits + 1)) != 0) ++bits;
      for (int k = 0; k < bits; ++k) coder.EncodeAdaptiveBit(true, &m.prefix[k]);
      if (bits < kLayerColourMaxPrefix) coder.EncodeAdaptiveBit(false, &m.prefix[bits]);
      coder.EncodeRawBits(v & ((1u << bits) - 1), bits);
    }
  }
  return coder.Finish();
}

}  // namespace hf

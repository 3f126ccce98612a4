// The point layer's colours (docs/bitstream.md section 4.3): the layer's points have no grid,
// so their Y'CbCr are quantized in steps of 2^step_exponent, predicted from the point before
// (the layer's order is a k-d tree walk, so neighbours in the stream are neighbours in space)
// and the differences coded with adaptive binary models per channel.
#ifndef HFCORE_CODING_LAYER_COLOURS_H_
#define HFCORE_CODING_LAYER_COLOURS_H_

#include <array>
#include <cstdint>
#include <vector>

#include "hfcore/coding/bit_model.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// Differences beyond 2^kLayerColourMaxPrefix steps cannot occur on the 8-bit scale.
constexpr int kLayerColourMaxPrefix = 10;

// The adaptive models of one channel, the same on both sides.
struct LayerColourModels {
  AdaptiveBitModel zero, sign;
  std::array<AdaptiveBitModel, kLayerColourMaxPrefix + 1> prefix;
};

// Centred on mid-grey, clamped to +-2^(9 - step_exponent) steps.
int32_t QuantizeLayerColour(double value, int step_exponent);
double DequantizeLayerColour(int32_t q, int step_exponent);

// layer_colour_encoder.cc. Returns the stream; `decoded` (optional) receives the colours the decoder reconstructs.
std::vector<uint8_t> EncodeLayerColours(const PointList &ycbcr, int step_exponent,
                                        PointList *decoded = nullptr);

// layer_colour_decoder.cc. `count` colours from `size` bytes (zeros are read past the end: a damaged stream decodes to
// bounded colours, not an error).
PointList DecodeLayerColours(const uint8_t *data, size_t size, size_t count, int step_exponent);

}  // namespace hf

#endif  // HFCORE_CODING_LAYER_COLOURS_H_

// BT.709 Y'CbCr on the 8-bit scale, the space colours are measured (colour_metrics.h) and
// coded (colour_encoder.h) in.
#ifndef HFCORE_COLOUR_SPACE_H_
#define HFCORE_COLOUR_SPACE_H_

#include <cstdint>

#include "hfcore/types.h"

namespace hf {

// 8-bit R'G'B' (0..255 each, as doubles) to BT.709 Y'CbCr on the same scale (Cb, Cr offset by
// 128): Y = 0.2126 R + 0.7152 G + 0.0722 B, Cb = (B - Y) / 1.8556 + 128,
// Cr = (R - Y) / 1.5748 + 128.
Vec3 Bt709YCbCr(const Vec3 &rgb);

// The inverse, rounded and clamped to 0..255 (non-finite values give 0).
void Bt709ToRgb8(const Vec3 &ycbcr, uint8_t rgb[3]);

}  // namespace hf

#endif  // HFCORE_COLOUR_SPACE_H_

// The colour section's encoder (docs/bitstream.md section 4; the decoder is colour_decoder.h).
// Colours are coded on the patch grids like the heights: per patch three planes (Y', Cb, Cr
// of the cells, from colour_resampling.h), each transformed by the patch's shape-adaptive
// wavelet on its mask and coded by the embedded tarp coder, all planes in one interleaved
// stream that can be cut anywhere. The point layer's colours, which have no grid, are
// quantized and coded point by point before it.
//
// Distortion is weighted by channel as MPEG's combined YUV PSNR: (6 Y + Cb + Cr) / 8.
#ifndef HFCORE_COLOUR_ENCODER_H_
#define HFCORE_COLOUR_ENCODER_H_

#include <array>
#include <vector>

#include "hfcore/coding/tarp_encoder.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

constexpr std::array<double, 3> kColourChannelWeights = {0.75, 0.125, 0.125};
// Finest bit plane coded: half a level of the 8-bit scale (every pass: a rounded colour off
// by at most one level).
constexpr int kColourMinExponent = -1;

// Everything that does not depend on the colour rate.
struct PreparedColours {
  std::vector<const WaveletLayout *> layouts;     // 3 per patch: the patch's layout
  std::vector<std::vector<double>> coefficients;  // 3 per patch
  std::vector<TarpEncoding> encodings;            // 3 per patch; distortions weighted
  PointList layer_ycbcr;                          // the point layer's colours
  uint64_t mask_bytes = 0;                        // the geometry's (the decoder's cap)
  size_t grid_points = 0;
};

// `grid_ycbcr`: the Y'CbCr of every patch point in ReconstructPoints order; `layouts`: the
// patches' wavelet layouts (they must outlive the result). Planes run on up to `threads`.
StatusOr<PreparedColours> PrepareColours(const PatchSet &patches,
                                         const std::vector<WaveletLayout> &layouts,
                                         const PointList &grid_ycbcr,
                                         const PointList &layer_ycbcr, uint64_t mask_bytes,
                                         int threads = 0);

struct ColourTarget {
  enum class Kind {
    kSectionBytes,      // the whole section in at most `value` bytes
    kMeanSquaredError,  // weighted squared error per point at most `value`
    kLossless,          // every pass, the layer at the finest step
  };
  Kind kind = Kind::kSectionBytes;
  double value = 0;
};

struct ColourSection {
  std::vector<uint8_t> bytes;
  // Weighted squared error summed over every point: the planes' coding error (the encoder's
  // count, against the resampled colours) and the layer's quantization error.
  double distortion = 0;
  double lambda = 0;  // bits per unit of distortion at the planes' cut (0: all or nothing)
  size_t header_bytes = 0, layer_bytes = 0, stream_bytes = 0;
  int layer_step_exponent = 0;
  bool target_met = true;
};

StatusOr<ColourSection> EncodeColourSection(const PreparedColours &prepared,
                                            const ColourTarget &target);

// The least weighted distortion of the grid planes (summed over points) within `bytes` of
// tarp stream, from the truncation points alone (no stream is written): the colour's
// rate-distortion curve, for sharing a file's bits with the geometry.
double ColourPlanesDistortion(const PreparedColours &prepared, double bytes);

}  // namespace hf

#endif  // HFCORE_COLOUR_ENCODER_H_

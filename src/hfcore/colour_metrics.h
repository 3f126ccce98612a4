// Colour error of a decoded point set against the original: MPEG's colour PSNR (as in its
// pc_error tool), per channel of BT.709 Y'CbCr, with each point's colour compared with that of
// its nearest neighbour in the other set, both ways. Defined in docs/metrics.md.
#ifndef HFCORE_COLOUR_METRICS_H_
#define HFCORE_COLOUR_METRICS_H_

#include <array>

#include "hfcore/colour_space.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

struct ColourErrors {
  // Mean squared error per channel (Y, Cb, Cr) of the decoded points against their nearest
  // original points, and the other way.
  std::array<double, 3> mse_decoded_to_original = {0, 0, 0};
  std::array<double, 3> mse_original_to_decoded = {0, 0, 0};
  // Per channel, the worse direction: PSNR = 10 log10(255^2 / max(mse)); +infinity for equal
  // colours.
  std::array<double, 3> psnr = {0, 0, 0};
};

// Colours are per point, R'G'B' in 0..255. Errors: InvalidArgument for an empty set, colours
// whose count does not match their points, or a non-finite coordinate or colour.
StatusOr<ColourErrors> ComputeColourErrors(const PointList &original,
                                           const PointList &original_rgb,
                                           const PointList &decoded, const PointList &decoded_rgb,
                                           int threads = 0);

// The colour error the decoded positions allow when every decoded point takes the colour of
// its nearest original point (the "exact-colour bound" of a geometry: colour coding against it
// shows what the colour bits buy). Errors as ComputeColourErrors.
StatusOr<ColourErrors> ComputeExactColourBound(const PointList &original,
                                              const PointList &original_rgb,
                                              const PointList &decoded, int threads = 0);

}  // namespace hf

#endif  // HFCORE_COLOUR_METRICS_H_

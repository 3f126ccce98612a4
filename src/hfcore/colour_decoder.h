// The colour section's decoder (docs/bitstream.md section 4); mirrors colour_encoder.h.
#ifndef HFCORE_COLOUR_DECODER_H_
#define HFCORE_COLOUR_DECODER_H_

#include <cstdint>
#include <functional>
#include <vector>

#include "hfcore/decoder.h"
#include "hfcore/status.h"

namespace hf {

struct ColourDecodeInfo {
  bool absent = false;       // no colour bytes at all (a file cut before them): all grey
  bool truncated = false;    // the planes' stream, or the layer's, cut short
  size_t units_planned = 0;  // the planes' coding passes the header declares
  size_t units_decoded = 0;
};

// Decodes the colours of the geometry's patch points (ReconstructPoints order), then of
// `layer_points` layer points, as 8-bit R'G'B' into rgb[0, 3 * (points)). A section cut short
// (the end of a truncated file) gives coarser colours: the passes its bytes determine, grey
// where nothing is left; a damaged header is an error. The three channel streams, each with
// its planes' inverse transforms, are tasks on up to `threads` threads, with the same result
// for any count. `beside` (optional): other work, run exactly once as one more task after the
// first stream (the caller's position decoding, so that both share the threads), or on the
// calling thread when the section fails before its streams.
Status DecodeColourSection(const GeometrySection &geometry, size_t layer_points,
                           const uint8_t *data, size_t size, size_t *consumed, uint8_t *rgb,
                           ColourDecodeInfo *info = nullptr, int threads = 0,
                           std::function<void()> beside = nullptr);

}  // namespace hf

#endif  // HFCORE_COLOUR_DECODER_H_

// The height-field decoder: parses the geometry section (frames and masks, which fix the
// number of points) and decodes the position section (heights) into points. Mirrors
// encoder.h. Every count read from the stream is checked against the caps of syntax.h and
// against the bytes that remain before anything is allocated.
#ifndef HFCORE_DECODER_H_
#define HFCORE_DECODER_H_

#include <cstdint>
#include <vector>

#include "hfcore/coding/syntax.h"
#include "hfcore/coding/wavelet.h"
#include "hfcore/patch.h"
#include "hfcore/status.h"

namespace hf {

struct GeometrySection {
  StreamHeader stream;
  std::vector<PatchHeader> headers;
  PatchSet patches;                    // frames and masks; heights zero until decoded
  std::vector<WaveletLayout> layouts;  // derived from the masks
  size_t num_points = 0;               // masked cells = decoded points
  size_t mask_bytes = 0;               // length of the mask stream
};

// Parses a geometry section at the start of [data, data + size); `consumed` receives its
// length in bytes. `threads` (<= 0: all cores) build the per-patch parts (wavelet layouts);
// the masks are decoded in order. The result does not depend on `threads`.
StatusOr<GeometrySection> ParseGeometrySection(const uint8_t *data, size_t size,
                                               size_t *consumed, int threads = 0);

// How much of a position section was decoded.
struct PositionDecodeInfo {
  bool truncated = false;     // fewer stream bytes present than the header declares
  size_t units_planned = 0;   // coding passes the header declares, all patches
  size_t units_decoded = 0;   // of those, decoded (all unless truncated)
  std::vector<int> passes;    // per patch, passes decoded
};

// Decodes the position section into the heights of `geometry->patches` and returns the
// points (patch by patch, row-major within a patch: patch.h ReconstructPoints order). A
// section whose stream is cut short (the end of a truncated file) decodes to the passes that
// the bytes present determine exactly (tarp_interleave.h): a coarser result, not an error;
// a damaged or cut header is an error. The tarp stream is decoded in order; the inverse
// transforms and the points of the patches on up to `threads` threads (<= 0: all cores),
// with the same result for any count.
StatusOr<PointList> DecodePositionSection(GeometrySection *geometry, const uint8_t *data,
                                          size_t size, size_t *consumed,
                                          PositionDecodeInfo *info = nullptr, int threads = 0);

// What DecodePositionSection does after the tarp stream: the heights of `geometry`'s patches
// from their decoded Mallat coefficients (one array per patch, its layout's size; `passes`
// per patch, 0 = none decoded: the array holds zeros) and the points. For the encoder, which
// knows the coefficients its own whole section decodes to (TarpReconstruction).
StatusOr<PointList> PointsFromCoefficients(GeometrySection *geometry,
                                           std::vector<std::vector<double>> coefficients,
                                           const std::vector<int> &passes, int threads = 0);

// The same, with the points rounded to float32 into xyz[0, 3 * *points) (room for
// `max_points` points), without the binary64 point list.
Status DecodePositionSectionToFloats(GeometrySection *geometry, const uint8_t *data, size_t size,
                                     size_t *consumed, float *xyz, size_t max_points,
                                     size_t *points, PositionDecodeInfo *info = nullptr,
                                     int threads = 0);

}  // namespace hf

#endif  // HFCORE_DECODER_H_

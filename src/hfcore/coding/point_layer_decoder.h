// Decoder of the point layer (point_layer_encoder.h).
#ifndef HFCORE_CODING_POINT_LAYER_DECODER_H_
#define HFCORE_CODING_POINT_LAYER_DECODER_H_

#include <cstddef>
#include <cstdint>

#include "hfcore/coding/syntax.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// Decodes the layer at the start of [data, data + size) in kd-tree order (lower halves
// first); `consumed` receives its length. Streams before syntax 4 have none: empty, 0 bytes.
StatusOr<PointList> DecodePointLayer(const StreamHeader &stream, const uint8_t *data,
                                     size_t size, size_t *consumed);

}  // namespace hf

#endif  // HFCORE_CODING_POINT_LAYER_DECODER_H_

// The point layer (syntax 4, docs/bitstream.md section 2.4): points that no patch carries,
// coded on their own. They are quantized to a grid of cells of side 2^step_exponent (duplicates
// in a cell become one point) and placed by a kd-tree of split counts, as Draco's kd-tree coder
// does: every node splits its box in half along its longest axis and codes how many of its
// points lie in the lower half, until each point is alone, whose remaining coordinate bits
// are then coded plainly. Clusters cost little: a half that is empty costs a context-coded
// flag, not a count. Mirrors point_layer_decoder.h.
#ifndef HFCORE_CODING_POINT_LAYER_ENCODER_H_
#define HFCORE_CODING_POINT_LAYER_ENCODER_H_

#include <cstdint>
#include <vector>

#include "hfcore/coding/syntax.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

// The whole layer (header and stream) for `points` at cell side 2^step_exponent, relative to
// the stream's box corner. An empty list writes the one-byte empty layer. Fails if the
// points span more than 2^kMaxLayerAxisBits cells on an axis (a coarser step is needed).
StatusOr<std::vector<uint8_t>> EncodePointLayer(const StreamHeader &stream,
                                                const PointList &points, int step_exponent);

}  // namespace hf

#endif  // HFCORE_CODING_POINT_LAYER_ENCODER_H_

// What the point layer's encoder and decoder share (point_layer_encoder.h): the contexts of
// the split counts and the coding of a count that is uniform over a range.
#ifndef HFCORE_CODING_POINT_LAYER_MODEL_H_
#define HFCORE_CODING_POINT_LAYER_MODEL_H_

#include <array>
#include <cstdint>

#include "hfcore/coding/bit_model.h"

namespace hf {

// A node of n >= 2 points whose halves could each hold all of them: is one half empty, and
// which. Contexts by n (2, 3, 4-7, 8-31, 32-255, more): small nodes in sparse regions are
// mostly one-sided, large ones rarely.
struct PointLayerModels {
  static constexpr int kBuckets = 6;
  std::array<AdaptiveBitModel, kBuckets> one_sided, all_in_upper;
  static int Bucket(uint64_t n) {
    return n <= 2 ? 0 : n <= 3 ? 1 : n <= 7 ? 2 : n <= 31 ? 3 : n <= 255 ? 4 : 5;
  }
};

// Cells a node with `total_bits` of coordinates left can hold, saturated above the largest
// layer.
inline uint64_t LayerCapacity(int total_bits) {
  return total_bits >= 32 ? uint64_t{1} << 32 : uint64_t{1} << total_bits;
}

// Axis a node splits: the one with the most bits left (the first of equals), so that cells
// stay near cubes.
inline int LayerSplitAxis(const std::array<int, 3> &bits) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (bits[a] > bits[axis]) axis = a;
  return axis;
}

// Value v of a uniform range of `size` values, as binary decisions: the range is halved (lower
// part the larger) and each decision is coded with the exact probability of the upper part.
// Integer-only, so both sides agree.
inline uint32_t UpperPartProbability(uint64_t size, uint64_t lower) {
  return ClampProbability(static_cast<uint32_t>(((size - lower) << kProbabilityBits) / size));
}

}  // namespace hf

#endif  // HFCORE_CODING_POINT_LAYER_MODEL_H_

// Removal of exact duplicate positions before the geometry pipeline. Duplicates are legal
// input but carry no surface information, and many of them break what the pipeline
// estimates from nearest neighbours: the k nearest points of a point repeated more than k
// times are its own copies (local spacing 0, no surface), and radius searches around a
// heavily repeated position return every copy (quadratic time).
#ifndef HFCORE_GEOMETRY_UNIQUE_POINTS_H_
#define HFCORE_GEOMETRY_UNIQUE_POINTS_H_

#include <cstdint>
#include <vector>

#include "hfcore/types.h"

namespace hf {

// Indices of the first occurrence of every distinct position, in increasing order (so a set
// without duplicates gives 0..n-1). Positions must be finite. O(n log n).
std::vector<uint32_t> UniquePointIndices(const PointList &points);

// points[indices[0]], points[indices[1]], ...
PointList SelectPoints(const PointList &points, const std::vector<uint32_t> &indices);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_UNIQUE_POINTS_H_

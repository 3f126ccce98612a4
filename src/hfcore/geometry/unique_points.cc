#include "hfcore/geometry/unique_points.h"

#include <algorithm>
#include <numeric>

namespace hf {

std::vector<uint32_t> UniquePointIndices(const PointList &points) {
  std::vector<uint32_t> order(points.size());
  std::iota(order.begin(), order.end(), 0u);
  auto less = [&points](uint32_t a, uint32_t b) {
    const Vec3 &p = points[a], &q = points[b];
    if (p.x() != q.x()) return p.x() < q.x();
    if (p.y() != q.y()) return p.y() < q.y();
    if (p.z() != q.z()) return p.z() < q.z();
    return a < b;  // the first occurrence leads its run
  };
  std::sort(order.begin(), order.end(), less);
  std::vector<uint8_t> keep(points.size(), 0);
  for (size_t k = 0; k < order.size(); ++k) {
    keep[order[k]] = k == 0 || points[order[k]] != points[order[k - 1]];
  }
  std::vector<uint32_t> unique;
  unique.reserve(points.size());
  for (uint32_t i = 0; i < points.size(); ++i) {
    if (keep[i]) unique.push_back(i);
  }
  return unique;
}

PointList SelectPoints(const PointList &points, const std::vector<uint32_t> &indices) {
  PointList out;
  out.reserve(indices.size());
  for (uint32_t i : indices) out.push_back(points[i]);
  return out;
}

}  // namespace hf

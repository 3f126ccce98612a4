// k-nearest-neighbour and radius queries: the one place that talks to nanoflann.
// nanoflann 1.4.x (Debian 12) API: SearchParams, std::pair results, squared distances.
// Version 1.5 renamed these; only neighbours.cc needs to change then.
#ifndef HFCORE_GEOMETRY_NEIGHBOURS_H_
#define HFCORE_GEOMETRY_NEIGHBOURS_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <utility>
#include <vector>

#include "hfcore/types.h"

namespace hf {

// A neighbour: point index and squared Euclidean distance to the query.
struct Neighbour {
  uint32_t index;
  double sq_dist;
};

// Static k-d tree over a point list in DIM = 2 or 3 dimensions. The point list must
// outlive the tree and must not change. Queries are const and thread-safe.
template <int DIM>
class KdTree {
 public:
  using Point = Eigen::Matrix<double, DIM, 1>;
  using Points = std::vector<Point>;

  explicit KdTree(const Points &points);
  ~KdTree();
  KdTree(const KdTree &) = delete;
  KdTree &operator=(const KdTree &) = delete;

  size_t size() const { return points_.size(); }
  const Points &points() const { return points_; }

  // The min(k, size()) nearest points to q, nearest first (ties in index order of the tree).
  // `out` is resized; the query point itself is included if it belongs to the set.
  void Knn(const Point &q, size_t k, std::vector<Neighbour> *out) const;

  // Every point closer than `radius` to q, nearest first.
  void Radius(const Point &q, double radius, std::vector<Neighbour> *out) const;

  // Radius's points in the tree's order, without collecting or sorting them: `visit` gets
  // each until it returns false (then the search stops and this returns false).
  bool VisitWithin(const Point &q, double radius,
                   const std::function<bool(const Neighbour &)> &visit) const;

  // The nearest point; size() must be > 0.
  Neighbour Nearest(const Point &q) const;

 private:
  struct Impl;
  const Points &points_;
  std::unique_ptr<Impl> impl_;
};

using KdTree2 = KdTree<2>;
using KdTree3 = KdTree<3>;

}  // namespace hf

#endif  // HFCORE_GEOMETRY_NEIGHBOURS_H_

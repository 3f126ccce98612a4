#include "hfcore/geometry/neighbours.h"

#include <algorithm>

#include <nanoflann.hpp>

namespace hf {
namespace {

// nanoflann dataset adaptor over std::vector<Eigen vector>.
template <int DIM>
struct PointsAdaptor {
  const std::vector<Eigen::Matrix<double, DIM, 1>> &pts;
  size_t kdtree_get_point_count() const { return pts.size(); }
  double kdtree_get_pt(size_t idx, size_t dim) const { return pts[idx][static_cast<int>(dim)]; }
  template <class BBOX>
  bool kdtree_get_bbox(BBOX &) const { return false; }
};

// nanoflann's radius search handing each point found to a visitor (nanoflann tests
// `distance < radius²` before it calls addPoint, as for RadiusResultSet).
class VisitingResultSet {
 public:
  using DistanceType = double;
  VisitingResultSet(double radius_sq, const std::function<bool(const Neighbour &)> &visit)
      : radius_sq_(radius_sq), visit_(visit) {}
  double worstDist() const { return radius_sq_; }
  bool full() const { return true; }
  bool addPoint(double dist, uint32_t index) {
    stopped_ = !visit_(Neighbour{index, dist});
    return !stopped_;
  }
  bool stopped() const { return stopped_; }

 private:
  double radius_sq_;
  const std::function<bool(const Neighbour &)> &visit_;
  bool stopped_ = false;
};

}  // namespace

template <int DIM>
struct KdTree<DIM>::Impl {
  using Adaptor = PointsAdaptor<DIM>;
  using Index = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, Adaptor>,
                                                    Adaptor, DIM, uint32_t>;
  Adaptor adaptor;
  Index index;
  explicit Impl(const Points &p)
      : adaptor{p}, index(DIM, adaptor, nanoflann::KDTreeSingleIndexAdaptorParams(16)) {}
  // (nanoflann 1.4 builds the index in its constructor.)
};

template <int DIM>
KdTree<DIM>::KdTree(const Points &points) : points_(points), impl_(new Impl(points)) {}

template <int DIM>
KdTree<DIM>::~KdTree() = default;

template <int DIM>
void KdTree<DIM>::Knn(const Point &q, size_t k, std::vector<Neighbour> *out) const {
  out->clear();
  k = std::min(k, points_.size());
  if (k == 0) return;
  // Per-thread buffers: the MLS fits query millions of times per encode.
  thread_local std::vector<uint32_t> idx;
  thread_local std::vector<double> d2;
  if (idx.size() < k) {
    idx.resize(k);
    d2.resize(k);
  }
  nanoflann::KNNResultSet<double, uint32_t> result(k);
  result.init(idx.data(), d2.data());
  impl_->index.findNeighbors(result, q.data(), nanoflann::SearchParams());
  const size_t found = result.size();
  out->resize(found);
  for (size_t i = 0; i < found; ++i) (*out)[i] = Neighbour{idx[i], d2[i]};
}

template <int DIM>
void KdTree<DIM>::Radius(const Point &q, double radius, std::vector<Neighbour> *out) const {
  out->clear();
  if (points_.empty() || !(radius >= 0.0)) return;
  std::vector<std::pair<uint32_t, double>> matches;
  nanoflann::SearchParams params;
  params.sorted = true;
  impl_->index.radiusSearch(q.data(), radius * radius, matches, params);
  out->reserve(matches.size());
  for (const auto &m : matches) out->push_back(Neighbour{m.first, m.second});
}

template <int DIM>
bool KdTree<DIM>::VisitWithin(const Point &q, double radius,
                              const std::function<bool(const Neighbour &)> &visit) const {
  if (points_.empty() || !(radius >= 0.0)) return true;
  VisitingResultSet result(radius * radius, visit);
  impl_->index.findNeighbors(result, q.data(), nanoflann::SearchParams());
  return !result.stopped();
}

template <int DIM>
Neighbour KdTree<DIM>::Nearest(const Point &q) const {
  uint32_t idx = 0;
  double d2 = 0.0;
  nanoflann::KNNResultSet<double, uint32_t> result(1);
  result.init(&idx, &d2);
  impl_->index.findNeighbors(result, q.data(), nanoflann::SearchParams());
  return Neighbour{idx, d2};
}

template class KdTree<2>;
template class KdTree<3>;

}  // namespace hf

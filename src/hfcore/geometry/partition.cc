#include "hfcore/geometry/partition.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <numeric>
#include <queue>
#include <string>

#include <Eigen/Eigenvalues>

#include "hfcore/geometry/rectangle.h"
#include "hfcore/parallel.h"

namespace hf {
namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

class UnionFind {
 public:
  explicit UnionFind(size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  uint32_t Find(uint32_t x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }
  // The smaller root becomes the root: components are named by their smallest member.
  void Union(uint32_t a, uint32_t b) {
    a = Find(a);
    b = Find(b);
    if (a == b) return;
    if (a < b)
      parent_[b] = a;
    else
      parent_[a] = b;
  }

 private:
  std::vector<uint32_t> parent_;
};

// ---------------------------------------------------------------------------------------------
// Split phase.

struct SplitOutcome {
  bool leaf = false;
  bool unsplittable = false;
  std::vector<uint32_t> first, second;
};

// Cuts `indices` by the plane through the centroid of `vectors[indices]` orthogonal to their
// first principal axis. False if one side would be empty.
bool PcaCut(const PointList &vectors, const std::vector<uint32_t> &indices,
            std::vector<uint32_t> *first, std::vector<uint32_t> *second) {
  Vec3 mean = Vec3::Zero();
  for (uint32_t i : indices) mean += vectors[i];
  mean /= static_cast<double>(indices.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (uint32_t i : indices) {
    const Vec3 d = vectors[i] - mean;
    AddOuterLower(d, &cov);  // computeDirect reads the lower triangle only
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Vec3 axis = solver.eigenvectors().col(2);  // largest eigenvalue
  first->clear();
  second->clear();
  for (uint32_t i : indices) {
    if ((vectors[i] - mean).dot(axis) < 0.0)
      first->push_back(i);
    else
      second->push_back(i);
  }
  return !first->empty() && !second->empty();
}

SplitOutcome SplitNode(const PointList &points, const PointList &normals,
                       const std::vector<uint32_t> &indices, double c0) {
  SplitOutcome out;
  if (indices.size() <= 1 || ComputeNormalCone(normals, indices).min_dot >= c0) {
    out.leaf = true;
    return out;
  }
  if (PcaCut(points, indices, &out.first, &out.second)) return out;
  // All points at one position (duplicates with different normals): cut by the normals.
  if (PcaCut(normals, indices, &out.first, &out.second)) return out;
  out.leaf = true;
  out.unsplittable = true;
  return out;
}

// ---------------------------------------------------------------------------------------------
// Height-field check: the cone condition does not exclude two sheets of a cluster lying over
// each other along the axis (non-manifold junctions, parts with inconsistent normals, winding
// surfaces). Over the base plane, neighbours in projection on one sheet differ in height by at
// most slope * distance (+ noise); much larger differences mean a second sheet.

// Points of `indices` that have a projected neighbour (within 1.5 mu) too far above or below,
// counted until there are more than `stop_above` (the count then returned).
size_t HeightFieldConflicts(const PointList &points, const std::vector<uint32_t> &indices,
                            const NormalCone &cone, double tolerance, size_t stop_above) {
  const size_t n = indices.size();
  if (n < 3 || !(cone.min_dot > 0.0)) return 0;
  const Vec3 axis = cone.axis;
  const Vec3 e1 = axis.unitOrthogonal();
  const Vec3 e2 = axis.cross(e1);
  PointList2 projected(n);
  std::vector<double> height(n);
  for (size_t k = 0; k < n; ++k) {
    const Vec3 &p = points[indices[k]];
    projected[k] = Vec2(p.dot(e1), p.dot(e2));
    height[k] = p.dot(axis);
  }
  const KdTree2 tree(projected);
  std::vector<Neighbour> found;
  double mu_sum = 0.0;
  for (size_t k = 0; k < n; ++k) {
    tree.Knn(projected[k], 4, &found);
    double local = 0.0;
    for (size_t f = 1; f < found.size(); ++f) local += std::sqrt(found[f].sq_dist);
    mu_sum += found.size() > 1 ? local / static_cast<double>(found.size() - 1) : 0.0;
  }
  const double mu = mu_sum / static_cast<double>(n);
  if (!(mu > 0.0)) return 0;
  // Slope bound: the cone angle plus a margin for PCA-normal error, capped below vertical.
  const double angle = std::min(std::acos(std::clamp(cone.min_dot, -1.0, 1.0)) + 0.1745, 1.48);
  const double slope = std::tan(angle);
  const double allowance = tolerance * mu;
  size_t conflicts = 0;
  for (size_t k = 0; k < n && conflicts <= stop_above; ++k) {
    const double h = height[k];
    // Stops at the first neighbour too far above or below.
    const bool none = tree.VisitWithin(projected[k], 1.5 * mu, [&](const Neighbour &nb) {
      return !(std::abs(height[nb.index] - h) > slope * std::sqrt(nb.sq_dist) + allowance);
    });
    conflicts += !none;
  }
  return conflicts;
}

bool PassesHeightFieldCheck(const PointList &points, const PointList &normals,
                            const std::vector<uint32_t> &indices, double tolerance) {
  if (!(tolerance > 0.0)) return true;
  const NormalCone cone = ComputeNormalCone(normals, indices);
  // A few isolated conflicts are noise (outliers); sheets give many.
  const size_t allowed = std::max<size_t>(2, indices.size() / 1000);
  return HeightFieldConflicts(points, indices, cone, tolerance, allowed) <= allowed;
}

// Connected pieces of `indices` in the kb-neighbour graph restricted to them, each sorted, in
// order of their smallest index.
std::vector<std::vector<uint32_t>> ConnectedPieces(const std::vector<uint32_t> &indices,
                                                   const KnnGraph &graph, int kb) {
  std::vector<uint32_t> sorted = indices;
  std::sort(sorted.begin(), sorted.end());
  auto local = [&](uint32_t i) -> int64_t {
    auto it = std::lower_bound(sorted.begin(), sorted.end(), i);
    return it != sorted.end() && *it == i ? it - sorted.begin() : -1;
  };
  UnionFind uf(sorted.size());
  for (size_t a = 0; a < sorted.size(); ++a) {
    const uint32_t i = sorted[a];
    const uint32_t count = graph.count(i, kb);
    for (uint32_t e = 0; e < count; ++e) {
      const int64_t b = local(graph.neighbours[graph.begin(i) + e]);
      if (b >= 0) uf.Union(static_cast<uint32_t>(a), static_cast<uint32_t>(b));
    }
  }
  std::vector<std::vector<uint32_t>> pieces;
  std::vector<int64_t> piece_of_root(sorted.size(), -1);
  for (size_t a = 0; a < sorted.size(); ++a) {
    const uint32_t root = uf.Find(static_cast<uint32_t>(a));
    if (piece_of_root[root] < 0) {
      piece_of_root[root] = static_cast<int64_t>(pieces.size());
      pieces.emplace_back();
    }
    pieces[piece_of_root[root]].push_back(sorted[a]);
  }
  return pieces;
}

// ---------------------------------------------------------------------------------------------
// Merge phase.

// Vertices of the spherical convex hull of unit vectors that all lie strictly on the positive
// side of `axis` (central projection onto the tangent plane at the axis maps great circles to
// lines, so the planar hull of the projections gives the spherical hull). Every cap smaller
// than a hemisphere that contains these vertices contains all the vectors.
PointList SphericalHullVertices(const PointList &vectors, const Vec3 &axis) {
  if (vectors.size() <= 3) return vectors;
  const Vec3 e1 = axis.unitOrthogonal();
  const Vec3 e2 = axis.cross(e1);
  PointList2 projected(vectors.size());
  for (size_t k = 0; k < vectors.size(); ++k) {
    const double height = vectors[k].dot(axis);
    if (!(height > 1e-9)) return vectors;  // not in the open hemisphere: no reduction
    projected[k] = Vec2(vectors[k].dot(e1), vectors[k].dot(e2)) / height;
  }
  PointList hull;
  for (uint32_t k : ConvexHullIndices2(projected)) hull.push_back(vectors[k]);
  return hull;
}

struct MergeCluster {
  uint32_t size = 0;
  Vec3 normal_sum = Vec3::Zero();
  NormalCone cone;
  PointList hull;  // spherical hull vertices of the cluster's normals
  uint32_t version = 0;
  bool alive = true;
  std::vector<std::pair<uint32_t, uint32_t>> neighbours;  // (cluster, boundary links), by id
  std::vector<uint32_t> members;                          // point indices (unordered)
};

// Height-field test of the union of two clusters that are each a height field, over the base
// plane of the union, restricted to where they meet: the points of the larger cluster near the
// smaller one in projection against the smaller one's points, with the criterion of
// HeightFieldConflicts. mu is estimated from the smaller cluster (its own projected neighbour
// distances; `spacing`, the per-point 3D sample spacing, when it has fewer than 4 points).
bool UnionIsHeightField(const PointList &points, const std::vector<double> &spacing,
                        const MergeCluster &a, const MergeCluster &b, const NormalCone &cone,
                        double tolerance) {
  if (!(tolerance > 0.0) || !(cone.min_dot > 0.0)) return true;
  const MergeCluster &small = a.members.size() <= b.members.size() ? a : b;
  const MergeCluster &large = &small == &a ? b : a;
  const Vec3 axis = cone.axis;
  const Vec3 e1 = axis.unitOrthogonal();
  const Vec3 e2 = axis.cross(e1);
  const size_t ns = small.members.size();
  PointList2 projected(ns);
  std::vector<double> height(ns);
  Vec2 lo = Vec2::Constant(1e300), hi = Vec2::Constant(-1e300);
  for (size_t k = 0; k < ns; ++k) {
    const Vec3 &p = points[small.members[k]];
    projected[k] = Vec2(p.dot(e1), p.dot(e2));
    height[k] = p.dot(axis);
    lo = lo.cwiseMin(projected[k]);
    hi = hi.cwiseMax(projected[k]);
  }
  const KdTree2 tree(projected);
  std::vector<Neighbour> found;
  double mu = 0.0;
  if (ns >= 4) {
    for (size_t k = 0; k < ns; ++k) {
      tree.Knn(projected[k], 4, &found);
      double local = 0.0;
      for (size_t f = 1; f < found.size(); ++f) local += std::sqrt(found[f].sq_dist);
      mu += local / static_cast<double>(found.size() - 1);
    }
  } else {
    for (uint32_t i : small.members) mu += spacing[i];
  }
  mu /= static_cast<double>(ns);
  if (!(mu > 0.0)) return true;
  const double radius = 1.5 * mu;
  lo -= Vec2::Constant(radius);
  hi += Vec2::Constant(radius);
  const double angle = std::min(std::acos(std::clamp(cone.min_dot, -1.0, 1.0)) + 0.1745, 1.48);
  const double slope = std::tan(angle);
  const double allowance = tolerance * mu;
  const size_t limit = std::max<size_t>(2, (a.members.size() + b.members.size()) / 1000);
  std::vector<uint8_t> small_conflict(ns, 0);
  size_t conflicts = 0;
  for (uint32_t i : large.members) {
    const Vec3 &p = points[i];
    const Vec2 g(p.dot(e1), p.dot(e2));
    if (g.x() < lo.x() || g.y() < lo.y() || g.x() > hi.x() || g.y() > hi.y()) continue;
    const double h = p.dot(axis);
    bool conflict = false;
    tree.VisitWithin(g, radius, [&](const Neighbour &nb) {
      if (std::abs(height[nb.index] - h) > slope * std::sqrt(nb.sq_dist) + allowance) {
        conflict = true;
        if (!small_conflict[nb.index]) {
          small_conflict[nb.index] = 1;
          ++conflicts;
        }
      }
      return true;
    });
    conflicts += conflict;
    if (conflicts > limit) return false;
  }
  return true;
}

struct UnionEvaluation {
  bool valid = false;
  double cost_increase = 0.0;
  NormalCone cone;
};

UnionEvaluation EvaluateUnion(const MergeCluster &a, const MergeCluster &b, double c1) {
  UnionEvaluation eval;
  PointList combined = a.hull;
  combined.insert(combined.end(), b.hull.begin(), b.hull.end());
  eval.cone = ComputeNormalCone(combined);
  if (!(eval.cone.min_dot >= c1)) return eval;
  eval.valid = true;
  const Vec3 sum = a.normal_sum + b.normal_sum;
  eval.cost_increase = ConeCost(a.size + b.size, sum, eval.cone.axis) -
                       ConeCost(a.size, a.normal_sum, a.cone.axis) -
                       ConeCost(b.size, b.normal_sum, b.cone.axis);
  return eval;
}

struct QueueEntry {
  double cost;
  uint32_t a, b;  // a < b
  uint32_t version_a, version_b;
};
struct QueueOrder {  // min-heap on (cost, a, b)
  bool operator()(const QueueEntry &x, const QueueEntry &y) const {
    if (x.cost != y.cost) return x.cost > y.cost;
    if (x.a != y.a) return x.a > y.a;
    return x.b > y.b;
  }
};

// Adds `count` links to `other` in a sorted neighbour list.
void AddLinks(std::vector<std::pair<uint32_t, uint32_t>> *list, uint32_t other, uint32_t count) {
  auto it = std::lower_bound(list->begin(), list->end(), std::make_pair(other, 0u));
  if (it != list->end() && it->first == other) {
    it->second += count;
  } else {
    list->insert(it, {other, count});
  }
}

void RemoveLinks(std::vector<std::pair<uint32_t, uint32_t>> *list, uint32_t other) {
  auto it = std::lower_bound(list->begin(), list->end(), std::make_pair(other, 0u));
  if (it != list->end() && it->first == other) list->erase(it);
}

class Merger {
 public:
  Merger(std::vector<MergeCluster> clusters, const PointList &points,
         const std::vector<double> &spacing, double tolerance, int threads)
      : clusters_(std::move(clusters)),
        points_(points),
        spacing_(&spacing),
        tolerance_(tolerance),
        threads_(threads) {
    alive_ = clusters_.size();
    node_of_cluster_.resize(clusters_.size());
    std::iota(node_of_cluster_.begin(), node_of_cluster_.end(), 0u);
  }

  void set_threads(int threads) { threads_ = threads; }
  void set_spacing(const std::vector<double> *spacing) { spacing_ = spacing; }
  // A merger kept for later (PartitionStart) holds no members: they follow from the merge
  // tree and the pieces, and are set again before it runs.
  void DropMembers() {
    for (MergeCluster &c : clusters_) std::vector<uint32_t>().swap(c.members);
  }
  void SetMembers(uint32_t c, std::vector<uint32_t> members) {
    clusters_[c].members = std::move(members);
  }
  size_t alive() const { return alive_; }
  size_t merges() const { return merges_; }
  size_t refused() const { return refused_; }
  bool is_alive(uint32_t c) const { return clusters_[c].alive; }
  size_t cluster_count() const { return clusters_.size(); }
  // Merge tree: nodes 0..cluster_count()-1 are the initial clusters, node cluster_count() + m
  // is the m-th merge with children children(node).
  uint32_t node_of_cluster(uint32_t c) const { return node_of_cluster_[c]; }
  const std::pair<uint32_t, uint32_t> &children(uint32_t node) const {
    return children_[node - clusters_.size()];
  }

  // Collapses edges whose union meets `c1`, cheapest first, until none is left or only
  // `target` clusters remain. With small_limit > 0 only edges with a side of fewer than
  // small_limit points qualify.
  void Run(double c1, size_t target, uint32_t small_limit = 0) {
    auto qualifies = [&](uint32_t a, uint32_t b) {
      return small_limit == 0 || std::min(clusters_[a].size, clusters_[b].size) < small_limit;
    };
    // Evaluate every current edge (in parallel: this is the bulk of the work).
    std::vector<std::pair<uint32_t, uint32_t>> edges;
    for (uint32_t a = 0; a < clusters_.size(); ++a) {
      if (!clusters_[a].alive) continue;
      for (const auto &[b, links] : clusters_[a].neighbours)
        if (a < b && qualifies(a, b)) edges.emplace_back(a, b);
    }
    std::vector<UnionEvaluation> evals(edges.size());
    ParallelForRange(edges.size(), threads_, 64, [&](size_t begin, size_t end) {
      for (size_t e = begin; e < end; ++e)
        evals[e] = EvaluateUnion(clusters_[edges[e].first], clusters_[edges[e].second], c1);
    });
    std::priority_queue<QueueEntry, std::vector<QueueEntry>, QueueOrder> queue;
    for (size_t e = 0; e < edges.size(); ++e) {
      if (!evals[e].valid) continue;
      const auto [a, b] = edges[e];
      queue.push({evals[e].cost_increase, a, b, clusters_[a].version, clusters_[b].version});
    }
    while (!queue.empty() && alive_ > std::max<size_t>(target, 1)) {
      const QueueEntry top = queue.top();
      queue.pop();
      MergeCluster &a = clusters_[top.a];
      MergeCluster &b = clusters_[top.b];
      if (!a.alive || !b.alive || a.version != top.version_a || b.version != top.version_b)
        continue;  // stale: one side changed since this entry was made
      const UnionEvaluation eval = EvaluateUnion(a, b, c1);
      if (!eval.valid) continue;
      // The expensive test last, only for the pair about to be collapsed. A refused pair stays
      // refused until one side changes.
      if (!UnionIsHeightField(points_, *spacing_, a, b, eval.cone, tolerance_)) {
        ++refused_;
        continue;
      }
      Collapse(top.a, top.b, eval.cone);
      for (const auto &[c, links] : clusters_[top.a].neighbours) {
        if (!qualifies(top.a, c)) continue;
        const UnionEvaluation next = EvaluateUnion(clusters_[top.a], clusters_[c], c1);
        if (!next.valid) continue;
        const uint32_t lo = std::min(top.a, c), hi = std::max(top.a, c);
        queue.push({next.cost_increase, lo, hi, clusters_[lo].version, clusters_[hi].version});
      }
    }
  }

 private:
  // Merges b into a (a < b).
  void Collapse(uint32_t a_id, uint32_t b_id, const NormalCone &cone) {
    MergeCluster &a = clusters_[a_id];
    MergeCluster &b = clusters_[b_id];
    a.size += b.size;
    a.normal_sum += b.normal_sum;
    a.cone = cone;
    PointList combined = std::move(a.hull);
    combined.insert(combined.end(), b.hull.begin(), b.hull.end());
    a.hull = SphericalHullVertices(combined, cone.axis);
    for (const auto &[c, links] : b.neighbours) {
      if (c == a_id) continue;
      AddLinks(&a.neighbours, c, links);
      RemoveLinks(&clusters_[c].neighbours, b_id);
      AddLinks(&clusters_[c].neighbours, a_id, links);
    }
    RemoveLinks(&a.neighbours, b_id);
    if (a.members.size() < b.members.size()) a.members.swap(b.members);
    a.members.insert(a.members.end(), b.members.begin(), b.members.end());
    b.members.clear();
    b.members.shrink_to_fit();
    b.alive = false;
    b.neighbours.clear();
    b.neighbours.shrink_to_fit();
    b.hull.clear();
    ++a.version;
    children_.emplace_back(node_of_cluster_[a_id], node_of_cluster_[b_id]);
    node_of_cluster_[a_id] = static_cast<uint32_t>(clusters_.size() + children_.size() - 1);
    --alive_;
    ++merges_;
  }

  std::vector<MergeCluster> clusters_;
  const PointList &points_;
  const std::vector<double> *spacing_;
  const double tolerance_;
  size_t refused_ = 0;
  std::vector<uint32_t> node_of_cluster_;
  std::vector<std::pair<uint32_t, uint32_t>> children_;
  int threads_;
  size_t alive_ = 0;
  size_t merges_ = 0;
};

Status ValidateOptions(const PartitionOptions &o) {
  auto bad_angle = [](double a) { return !(a > 0.0 && a < 90.0); };
  if (bad_angle(o.split_angle_degrees) || bad_angle(o.merge_angle_degrees) ||
      bad_angle(o.max_merge_angle_degrees)) {
    return InvalidArgument("partition cone angles must be in (0, 90) degrees");
  }
  if (o.merge_angle_degrees < o.split_angle_degrees) {
    return InvalidArgument("partition merge angle (c1) must not be smaller than the split angle");
  }
  if (o.max_merge_angle_degrees < o.merge_angle_degrees) {
    return InvalidArgument("partition max merge angle must not be smaller than the merge angle");
  }
  if (o.boundary_neighbours < 1) {
    return InvalidArgument("partition boundary_neighbours must be at least 1");
  }
  return Status::Ok();
}

}  // namespace

double ConeCost(size_t count, const Vec3 &normal_sum, const Vec3 &axis) {
  return 2.0 * static_cast<double>(count) - 2.0 * normal_sum.dot(axis);
}

// What StartPartition makes: the partition up to the merge of small clusters.
class PartitionStart {
 public:
  PartitionStart(const PointList &points, const PointList &normals,
                 const PartitionOptions &options)
      : points(points), normals(normals), options(options) {}
  const PointList &points;
  const PointList &normals;
  const KnnGraph *graph = nullptr;
  PartitionOptions options;
  Partition result;  // leaves and stats so far; no clusters yet
  // The pieces' points, piece by piece: piece p's from piece_points[piece_begin[p]] up to
  // piece_points[piece_begin[p + 1]].
  std::vector<uint32_t> piece_points, piece_begin;
  std::unique_ptr<Merger> merger;  // after the merges within the cone, without members
  double angle = 0.0;              // the merge cone reached
  size_t regular_merges = 0;
  double merge_seconds = 0.0;  // of the merges so far
  // The final check's verdict on a node of the merge tree made here (its points, hence its
  // verdict, are the same in every finish): 0 not known yet, 1 passes, 2 fails. Every grid
  // candidate of dragon at 2 bpp checks the same 4.6 k merges (0.18 s each time).
  size_t node_count = 0;
  std::unique_ptr<std::atomic<uint8_t>[]> verdicts;
  template <typename Check>
  bool NodePasses(uint32_t node, Check check) const {
    if (node >= node_count) return check();
    const uint8_t known = verdicts[node].load(std::memory_order_relaxed);
    if (known != 0) return known == 1;
    const bool passes = check();
    verdicts[node].store(passes ? 1 : 2, std::memory_order_relaxed);
    return passes;
  }
};

void PartitionStartDeleter::operator()(const PartitionStart *start) const { delete start; }

const PartitionOptions &StartOptions(const PartitionStart &start) { return start.options; }

bool SameStart(const PartitionOptions &a, const PartitionOptions &b) {
  // The fields of PartitionOptions in order, so that the sizes agree on every target (size_t
  // is 4 bytes in WebAssembly).
  struct Fields {
    double split, merge;
    int boundary;
    size_t target, max;
    double max_merge;
    size_t min_points;
    double tolerance;
    int threads;
  };
  static_assert(sizeof(PartitionOptions) == sizeof(Fields),
                "a new PartitionOptions field: compare it here");
  return a.split_angle_degrees == b.split_angle_degrees &&
         a.merge_angle_degrees == b.merge_angle_degrees &&
         a.boundary_neighbours == b.boundary_neighbours && a.target_patches == b.target_patches &&
         a.max_patches == b.max_patches && a.max_merge_angle_degrees == b.max_merge_angle_degrees &&
         a.height_field_tolerance == b.height_field_tolerance;
}

StatusOr<Partition> PartitionPointSet(const PointList &points, const PointList &normals,
                                      const KnnGraph &graph, const PartitionOptions &options) {
  HF_ASSIGN_OR_RETURN(PartitionStartPtr start, StartPartition(points, normals, graph, options));
  return FinishPartition(*start, options);
}

StatusOr<PartitionStartPtr> StartPartition(const PointList &points, const PointList &normals,
                                           const KnnGraph &graph, const PartitionOptions &options) {
  HF_RETURN_IF_ERROR(ValidateOptions(options));
  const size_t n = points.size();
  if (normals.size() != n) return InvalidArgument("partition: need one normal per point");
  if (graph.size() != n) return InvalidArgument("partition: neighbour graph size mismatch");
  if (n > 0xfffffff0u) return InvalidArgument("partition: too many points");
  for (const Vec3 &nrm : normals) {
    const double len2 = nrm.squaredNorm();
    if (!(len2 > 0.98 && len2 < 1.02)) {
      return InvalidArgument("partition: normals must be finite unit vectors");
    }
  }
  auto start = std::make_unique<PartitionStart>(points, normals, options);
  start->graph = &graph;
  Partition &result = start->result;
  result.leaf_of_point.assign(n, 0);
  if (n == 0) return PartitionStartPtr(start.release());
  const double c0 = CosineOfDegrees(options.split_angle_degrees);
  const int kb = std::min(options.boundary_neighbours, graph.k);

  // --- Split, level by level; nodes of one level are independent. ---
  auto t_split = std::chrono::steady_clock::now();
  std::vector<std::vector<uint32_t>> frontier(1);
  frontier[0].resize(n);
  std::iota(frontier[0].begin(), frontier[0].end(), 0u);
  std::vector<std::vector<uint32_t>> leaves;
  while (!frontier.empty()) {
    std::vector<SplitOutcome> outcomes(frontier.size());
    ParallelForRange(frontier.size(), options.threads, 1, [&](size_t begin, size_t end) {
      for (size_t k = begin; k < end; ++k)
        outcomes[k] = SplitNode(points, normals, frontier[k], c0);
    });
    std::vector<std::vector<uint32_t>> next;
    for (size_t k = 0; k < frontier.size(); ++k) {
      if (outcomes[k].leaf) {
        result.stats.unsplittable_leaves += outcomes[k].unsplittable;
        leaves.push_back(std::move(frontier[k]));
      } else {
        next.push_back(std::move(outcomes[k].first));
        next.push_back(std::move(outcomes[k].second));
      }
    }
    frontier = std::move(next);
  }
  result.leaf_count = leaves.size();
  result.stats.split_leaves = leaves.size();
  for (size_t l = 0; l < leaves.size(); ++l)
    for (uint32_t i : leaves[l]) result.leaf_of_point[i] = static_cast<uint32_t>(l);
  leaves.clear();
  leaves.shrink_to_fit();

  // --- Connected pieces of the leaves (kb-neighbour graph, symmetrized). ---
  UnionFind components(n);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t count = graph.count(i, kb);
    for (uint32_t e = 0; e < count; ++e) {
      const uint32_t j = graph.neighbours[graph.begin(i) + e];
      if (result.leaf_of_point[i] == result.leaf_of_point[j])
        components.Union(static_cast<uint32_t>(i), j);
    }
  }
  std::vector<uint32_t> piece_of_point(n);
  std::vector<uint32_t> piece_of_root(n, UINT32_MAX);
  std::vector<std::vector<uint32_t>> pieces;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t root = components.Find(i);
    if (piece_of_root[root] == UINT32_MAX) {
      piece_of_root[root] = static_cast<uint32_t>(pieces.size());
      pieces.emplace_back();
    }
    piece_of_point[i] = piece_of_root[root];
    pieces[piece_of_point[i]].push_back(i);
  }
  piece_of_root.clear();
  piece_of_root.shrink_to_fit();

  // Pieces with two sheets over their base plane are cut further (PCA cut, then connected
  // pieces of each half) until every piece is a height field.
  if (options.height_field_tolerance > 0.0) {
    std::vector<uint8_t> passes(pieces.size(), 1);
    ParallelForRange(pieces.size(), options.threads, 1, [&](size_t begin, size_t end) {
      for (size_t p = begin; p < end; ++p)
        passes[p] =
            PassesHeightFieldCheck(points, normals, pieces[p], options.height_field_tolerance);
    });
    std::vector<std::vector<uint32_t>> refined;
    for (size_t p = 0; p < pieces.size(); ++p) {
      if (passes[p]) {
        refined.push_back(std::move(pieces[p]));
        continue;
      }
      std::vector<std::vector<uint32_t>> work = {std::move(pieces[p])};
      while (!work.empty()) {
        std::vector<uint32_t> piece = std::move(work.back());
        work.pop_back();
        if (piece.size() <= 2 ||
            PassesHeightFieldCheck(points, normals, piece, options.height_field_tolerance)) {
          refined.push_back(std::move(piece));
          continue;
        }
        ++result.stats.height_field_cuts;
        std::vector<uint32_t> first, second;
        if (!PcaCut(points, piece, &first, &second)) {
          refined.push_back(std::move(piece));
          continue;
        }
        for (auto *half : {&second, &first}) {
          auto parts = ConnectedPieces(*half, graph, kb);
          for (auto it = parts.rbegin(); it != parts.rend(); ++it) work.push_back(std::move(*it));
        }
      }
    }
    pieces = std::move(refined);
    for (size_t p = 0; p < pieces.size(); ++p)
      for (uint32_t i : pieces[p]) piece_of_point[i] = static_cast<uint32_t>(p);
  }
  result.stats.connected_pieces = pieces.size();

  std::vector<MergeCluster> merge_clusters(pieces.size());
  ParallelForRange(pieces.size(), options.threads, 16, [&](size_t begin, size_t end) {
    PointList piece_normals;
    for (size_t p = begin; p < end; ++p) {
      MergeCluster &mc = merge_clusters[p];
      piece_normals.clear();
      for (uint32_t i : pieces[p]) piece_normals.push_back(normals[i]);
      mc.size = static_cast<uint32_t>(pieces[p].size());
      mc.members = pieces[p];
      for (const Vec3 &v : piece_normals) mc.normal_sum += v;
      mc.cone = ComputeNormalCone(piece_normals);
      mc.hull = mc.cone.min_dot > 1e-6 ? SphericalHullVertices(piece_normals, mc.cone.axis)
                                       : piece_normals;
    }
  });
  result.stats.split_seconds = Seconds(t_split);

  // --- Neighbourhood graph of the pieces. ---
  auto t_merge = std::chrono::steady_clock::now();
  std::vector<std::pair<uint32_t, uint32_t>> links;
  for (size_t i = 0; i < n; ++i) {
    const uint32_t count = graph.count(i, kb);
    for (uint32_t e = 0; e < count; ++e) {
      const uint32_t pa = piece_of_point[i];
      const uint32_t pb = piece_of_point[graph.neighbours[graph.begin(i) + e]];
      if (pa != pb) links.emplace_back(std::min(pa, pb), std::max(pa, pb));
    }
  }
  std::sort(links.begin(), links.end());
  for (size_t s = 0; s < links.size();) {
    size_t t = s;
    while (t < links.size() && links[t] == links[s]) ++t;
    const auto [a, b] = links[s];
    const uint32_t count = static_cast<uint32_t>(t - s);
    merge_clusters[a].neighbours.emplace_back(b, count);
    merge_clusters[b].neighbours.emplace_back(a, count);
    s = t;
  }
  links.clear();
  links.shrink_to_fit();
  for (MergeCluster &mc : merge_clusters) std::sort(mc.neighbours.begin(), mc.neighbours.end());

  // --- Merge, widening the cone only if the cap on the cluster count requires it. ---
  // Sample spacing per point (mean distance to its 3 nearest neighbours) for the merge-time
  // height-field test.
  std::vector<double> spacing(n, 0.0);
  for (size_t i = 0; i < n; ++i) spacing[i] = graph.MeanDistance(points, i, 3);
  start->merger = std::make_unique<Merger>(std::move(merge_clusters), points, spacing,
                                           options.height_field_tolerance, options.threads);
  Merger &merger = *start->merger;
  double angle = options.merge_angle_degrees;
  merger.Run(CosineOfDegrees(angle), options.target_patches);
  while (options.max_patches > 0 && merger.alive() > options.max_patches) {
    if (angle >= options.max_merge_angle_degrees) {
      return InvalidArgument(
          "partition: cannot get at most " + std::to_string(options.max_patches) +
          " height-field patches within a normal cone of " +
          std::to_string(options.max_merge_angle_degrees) + " degrees (" +
          std::to_string(merger.alive()) + " remain); the normals are too noisy or inconsistent");
    }
    angle = std::min(angle + 5.0, options.max_merge_angle_degrees);
    merger.Run(CosineOfDegrees(angle), std::max(options.target_patches, options.max_patches));
  }
  start->angle = angle;
  start->regular_merges = merger.merges();
  start->node_count = merger.cluster_count() + merger.merges();
  start->verdicts.reset(new std::atomic<uint8_t>[start->node_count]);
  for (size_t k = 0; k < start->node_count; ++k) start->verdicts[k].store(0);
  // Kept compact, in few blocks: it stands beside every grid's resampling.
  merger.DropMembers();
  merger.set_spacing(nullptr);
  start->piece_begin.reserve(pieces.size() + 1);
  start->piece_points.reserve(n);
  for (const std::vector<uint32_t> &piece : pieces) {
    start->piece_begin.push_back(static_cast<uint32_t>(start->piece_points.size()));
    start->piece_points.insert(start->piece_points.end(), piece.begin(), piece.end());
  }
  start->piece_begin.push_back(static_cast<uint32_t>(start->piece_points.size()));
  start->merge_seconds = Seconds(t_merge);
  return PartitionStartPtr(start.release());
}

StatusOr<Partition> FinishPartition(const PartitionStart &start, const PartitionOptions &options) {
  if (!SameStart(start.options, options))
    return InvalidArgument("partition: the start was made with other options");
  Partition result = start.result;
  if (start.merger == nullptr) return result;  // no points
  const auto t_merge = std::chrono::steady_clock::now();
  const PointList &points = start.points;
  const PointList &normals = start.normals;
  const size_t n = points.size();
  result.cluster_of_point.assign(n, 0);
  // The small merges change the merger: a copy of the start's, with its members and spacings.
  std::vector<double> spacing(n, 0.0);
  for (size_t i = 0; i < n; ++i) spacing[i] = start.graph->MeanDistance(points, i, 3);
  Merger merger = *start.merger;
  merger.set_threads(options.threads);
  merger.set_spacing(&spacing);
  const size_t piece_count = merger.cluster_count();
  // The points of a node of the merge tree, increasing.
  auto gather = [&](uint32_t node, std::vector<uint32_t> *out) {
    std::vector<uint32_t> stack = {node};
    while (!stack.empty()) {
      const uint32_t x = stack.back();
      stack.pop_back();
      if (x < piece_count) {
        out->insert(out->end(), start.piece_points.begin() + start.piece_begin[x],
                    start.piece_points.begin() + start.piece_begin[x + 1]);
      } else {
        stack.push_back(merger.children(x).second);
        stack.push_back(merger.children(x).first);
      }
    }
    std::sort(out->begin(), out->end());
  };
  for (uint32_t c = 0; c < piece_count; ++c) {
    if (!merger.is_alive(c)) continue;
    std::vector<uint32_t> members;
    gather(merger.node_of_cluster(c), &members);
    merger.SetMembers(c, std::move(members));
  }
  const double angle = start.angle;
  const size_t regular_merges = start.regular_merges;
  if (options.min_patch_points > 1) {
    merger.Run(CosineOfDegrees(std::max(angle, options.max_merge_angle_degrees)),
               options.target_patches, static_cast<uint32_t>(options.min_patch_points));
  }
  result.stats.small_merges = merger.merges() - regular_merges;
  result.stats.merges = merger.merges();
  result.stats.merges_refused = merger.refused();
  result.stats.final_merge_angle_degrees = angle;

  // --- Final clusters. Each is checked to be a height field; one that is not is taken apart
  // into the two clusters of its last merge, recursively (initial pieces passed already). ---
  std::vector<uint32_t> roots;
  for (uint32_t c = 0; c < piece_count; ++c)
    if (merger.is_alive(c)) roots.push_back(merger.node_of_cluster(c));
  std::vector<std::vector<std::vector<uint32_t>>> accepted(roots.size());
  std::vector<size_t> undone(roots.size(), 0);
  ParallelForRange(roots.size(), options.threads, 1, [&](size_t begin, size_t end) {
    for (size_t r = begin; r < end; ++r) {
      std::vector<uint32_t> stack = {roots[r]};
      while (!stack.empty()) {
        const uint32_t node = stack.back();
        stack.pop_back();
        std::vector<uint32_t> members;
        gather(node, &members);
        if (node < piece_count || options.height_field_tolerance <= 0.0 ||
            start.NodePasses(node, [&] {
              return PassesHeightFieldCheck(points, normals, members,
                                            options.height_field_tolerance);
            })) {
          accepted[r].push_back(std::move(members));
        } else {
          ++undone[r];
          stack.push_back(merger.children(node).second);
          stack.push_back(merger.children(node).first);
        }
      }
    }
  });
  std::vector<Cluster> clusters;
  for (size_t r = 0; r < roots.size(); ++r) {
    result.stats.merges_undone += undone[r];
    for (auto &members : accepted[r]) {
      clusters.emplace_back();
      clusters.back().points = std::move(members);
    }
  }
  ParallelForRange(clusters.size(), options.threads, 1, [&](size_t begin, size_t end) {
    for (size_t c = begin; c < end; ++c) {
      Cluster &cluster = clusters[c];
      cluster.cone = ComputeNormalCone(normals, cluster.points);
      for (uint32_t i : cluster.points) cluster.normal_sum += normals[i];
    }
  });
  std::sort(clusters.begin(), clusters.end(), [](const Cluster &x, const Cluster &y) {
    if (x.points.size() != y.points.size()) return x.points.size() > y.points.size();
    return x.points.front() < y.points.front();
  });
  for (size_t c = 0; c < clusters.size(); ++c)
    for (uint32_t i : clusters[c].points) result.cluster_of_point[i] = static_cast<uint32_t>(c);
  result.clusters = std::move(clusters);
  result.stats.merge_seconds = start.merge_seconds + Seconds(t_merge);
  return result;
}

}  // namespace hf

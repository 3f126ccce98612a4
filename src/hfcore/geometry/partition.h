// Split-and-merge partition of a point set into clusters whose surface patches are height
// fields (paper Section 2.2).
//
// Split: starting from one cluster, a cluster that fails the normal-cone condition
// <n, n_c> >= c0 is cut by the plane through its centroid orthogonal to its first principal
// axis (points with identical positions are cut by their normals instead). Leaves are then
// cut into their connected pieces of the k-neighbour graph, so that no cluster consists of
// separate surface parts whose projections could overlap.
// Merge: clusters are neighbours when a point of one has one of its k nearest neighbours in
// the other. Neighbour pairs whose union meets the relaxed cone c1 < c0 are collapsed, the
// smallest increase of J = sum ||n - n_c||^2 first (J = 2|P| - 2 <sum n, n_c>), updating the
// graph after each collapse (lazy priority queue). Clusters still below min_patch_points are
// then merged the same way within a wider cone (max_merge_angle_degrees). The cone test on a
// union needs only the vertices of the spherical convex hull of each cluster's normals, which
// keeps merging cheap on large clusters.
#ifndef HFCORE_GEOMETRY_PARTITION_H_
#define HFCORE_GEOMETRY_PARTITION_H_

#include <cstdint>
#include <memory>
#include <vector>

#include "hfcore/geometry/knn_graph.h"
#include "hfcore/geometry/miniball.h"
#include "hfcore/status.h"
#include "hfcore/types.h"

namespace hf {

struct PartitionOptions {
  // Half apex angles of the normal cones, degrees, 0 < split < merge < 90:
  // c0 = cos(split_angle_degrees), c1 = cos(merge_angle_degrees).
  double split_angle_degrees = 60.0;
  double merge_angle_degrees = 75.0;
  // k of the neighbourhood graph (boundary points, connectivity of leaves). <= graph.k.
  int boundary_neighbours = 5;
  // Stop merging when this many clusters remain (0: merge while any pair qualifies).
  size_t target_patches = 0;
  // Cap on the number of clusters. If merging within c1 leaves more, the merge cone is
  // widened in 5-degree steps up to max_merge_angle_degrees; if that is not enough the
  // partition fails (the input is then too noisy or its normals inconsistent).
  size_t max_patches = 65535;
  double max_merge_angle_degrees = 80.0;
  // Clusters of fewer points than this are, after the regular merge, merged into a neighbour
  // if the union fits within max_merge_angle_degrees (tiny patches cost a frame each and
  // make ragged boundaries). 0 or 1: off.
  size_t min_patch_points = 32;
  // Height-field check of pieces and final clusters: projected neighbours (within 1.5 mu) may
  // differ in height by slope * distance + height_field_tolerance * mu, slope from the cone
  // angle + 10 degrees; a cluster with more conflicting points than max(2, 0.1%) has a second
  // sheet over its base plane and is cut (pieces), not merged (merge candidates, checked where
  // the two meet) or un-merged (final clusters, checked whole). 0: no check.
  double height_field_tolerance = 1.0;
  int threads = 0;
};

struct Cluster {
  std::vector<uint32_t> points;  // point indices, increasing
  NormalCone cone;               // of the normals of `points` (exact, from all of them)
  Vec3 normal_sum = Vec3::Zero();
};

struct PartitionStats {
  size_t split_leaves = 0;         // leaves of the PCA split
  size_t unsplittable_leaves = 0;  // leaves that fail c0 but cannot be cut (identical points
                                   // with identical normals never fail; should stay 0)
  size_t connected_pieces = 0;     // clusters after cutting leaves into connected pieces
  size_t height_field_cuts = 0;    // extra cuts of pieces that failed the height-field check
  size_t merges_refused = 0;       // collapses refused because the union failed the check
  size_t merges_undone = 0;        // merges taken back because the final check failed
  size_t merges = 0;               // all merges, small_merges included
  size_t small_merges = 0;         // merges of clusters below min_patch_points
  double final_merge_angle_degrees = 0.0;  // > merge_angle_degrees if the cap forced it
  double split_seconds = 0.0;
  double merge_seconds = 0.0;
};

struct Partition {
  // Final clusters, largest first (ties: smallest first point index).
  std::vector<Cluster> clusters;
  std::vector<uint32_t> cluster_of_point;
  // The split leaves (before cutting into pieces and merging), for inspection and tests.
  std::vector<uint32_t> leaf_of_point;
  size_t leaf_count = 0;
  PartitionStats stats;
};

// `normals` must be oriented unit vectors, one per point; `graph` the KnnGraph of `points`.
StatusOr<Partition> PartitionPointSet(const PointList &points, const PointList &normals,
                                      const KnnGraph &graph, const PartitionOptions &options);

// The same partition in two steps, for a caller that partitions one point set for several
// minimum patch sizes (the encoder's grid candidates): everything up to the merge of small
// clusters (split, pieces, merges within the cone) does not depend on min_patch_points and is
// made once by StartPartition; FinishPartition then merges the small clusters and checks the
// final ones. FinishPartition(StartPartition(o), o') equals PartitionPointSet(o') for any o'
// that differs from o in min_patch_points and threads only (SameStart tells). The points and
// normals must outlive the start.
class PartitionStart;
struct PartitionStartDeleter {
  void operator()(const PartitionStart *start) const;
};
using PartitionStartPtr = std::unique_ptr<const PartitionStart, PartitionStartDeleter>;
StatusOr<PartitionStartPtr> StartPartition(const PointList &points, const PointList &normals,
                                           const KnnGraph &graph, const PartitionOptions &options);
StatusOr<Partition> FinishPartition(const PartitionStart &start, const PartitionOptions &options);
// Whether a start made with `a` serves a partition with `b`, and what a start was made with.
bool SameStart(const PartitionOptions &a, const PartitionOptions &b);
const PartitionOptions &StartOptions(const PartitionStart &start);

// J = sum over the cluster of ||n - axis||^2, from the cluster's size and normal sum.
double ConeCost(size_t count, const Vec3 &normal_sum, const Vec3 &axis);

}  // namespace hf

#endif  // HFCORE_GEOMETRY_PARTITION_H_

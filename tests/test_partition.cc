#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include <gtest/gtest.h>

#include "hfcore/geometry/knn_graph.h"
#include "hfcore/geometry/miniball.h"
#include "hfcore/geometry/normals.h"
#include "hfcore/geometry/orientation.h"
#include "hfcore/geometry/partition.h"
#include "util/surfaces.h"

namespace {

using hf::PointList;
using hf::Vec3;

struct Input {
  PointList points, normals;
  std::unique_ptr<hf::KdTree3> tree;
  hf::KnnGraph graph;
};

// Points with exact normals, or with PCA normals oriented by the orientation stage.
Input MakeInput(const hftest::SampledSurface &s, bool estimate_normals) {
  Input in;
  in.points = s.points;
  in.tree.reset(new hf::KdTree3(in.points));
  in.graph = hf::BuildKnnGraph(in.points, *in.tree, 11, 2);
  if (estimate_normals) {
    in.normals = hf::EstimateUnorientedNormals(in.points, *in.tree, 12, 2);
    EXPECT_TRUE(hf::OrientNormals(in.points, in.graph, {}, &in.normals).ok());
  } else {
    in.normals = s.normals;
  }
  return in;
}

// Everything a partition must satisfy, whatever the input.
void CheckPartition(const Input &in, const hf::Partition &p, const hf::PartitionOptions &o) {
  const size_t n = in.points.size();
  ASSERT_EQ(p.cluster_of_point.size(), n);
  ASSERT_EQ(p.leaf_of_point.size(), n);
  // Clusters partition the points, each list sorted, consistent with cluster_of_point.
  std::vector<int> seen(n, 0);
  for (size_t c = 0; c < p.clusters.size(); ++c) {
    const auto &pts = p.clusters[c].points;
    ASSERT_FALSE(pts.empty());
    EXPECT_TRUE(std::is_sorted(pts.begin(), pts.end()));
    for (uint32_t i : pts) {
      ++seen[i];
      EXPECT_EQ(p.cluster_of_point[i], c);
    }
    if (c > 0) {
      EXPECT_GE(p.clusters[c - 1].points.size(), pts.size());  // largest first
    }
  }
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(seen[i], 1) << "point " << i;

  // Every split leaf met c0.
  std::vector<std::vector<uint32_t>> leaves(p.leaf_count);
  for (size_t i = 0; i < n; ++i) leaves[p.leaf_of_point[i]].push_back(static_cast<uint32_t>(i));
  const double c0 = hf::CosineOfDegrees(o.split_angle_degrees);
  for (const auto &leaf : leaves) {
    ASSERT_FALSE(leaf.empty());
    EXPECT_GE(hf::ComputeNormalCone(in.normals, leaf).min_dot, c0 - 1e-12);
  }
  // Every final cluster meets c1 (small ones the wider cone), with an exact cone.
  const double c1 = hf::CosineOfDegrees(p.stats.final_merge_angle_degrees);
  const double c_small = hf::CosineOfDegrees(o.max_merge_angle_degrees);
  for (const hf::Cluster &cluster : p.clusters) {
    const hf::NormalCone cone = hf::ComputeNormalCone(in.normals, cluster.points);
    EXPECT_NEAR(cone.min_dot, cluster.cone.min_dot, 1e-12);
    const bool small = cluster.points.size() < o.min_patch_points;
    EXPECT_GE(cone.min_dot, (small ? c_small : c1) - 1e-9) << cluster.points.size() << " points";
    Vec3 sum = Vec3::Zero();
    for (uint32_t i : cluster.points) sum += in.normals[i];
    EXPECT_LT((sum - cluster.normal_sum).norm(), 1e-9 * cluster.points.size());
  }
  // Every cluster is connected in the (symmetrized) boundary-neighbour graph.
  const int kb = std::min(o.boundary_neighbours, in.graph.k);
  std::vector<std::vector<uint32_t>> adjacency(n);
  for (size_t i = 0; i < n; ++i) {
    for (uint32_t e = in.graph.begin(i); e < in.graph.begin(i) + in.graph.count(i, kb); ++e) {
      adjacency[i].push_back(in.graph.neighbours[e]);
      adjacency[in.graph.neighbours[e]].push_back(static_cast<uint32_t>(i));
    }
  }
  for (const hf::Cluster &cluster : p.clusters) {
    std::vector<uint8_t> reached(n, 0);
    std::vector<uint32_t> stack = {cluster.points[0]};
    reached[cluster.points[0]] = 1;
    size_t count = 0;
    while (!stack.empty()) {
      const uint32_t i = stack.back();
      stack.pop_back();
      ++count;
      for (uint32_t j : adjacency[i]) {
        if (reached[j] || p.cluster_of_point[j] != p.cluster_of_point[i]) continue;
        reached[j] = 1;
        stack.push_back(j);
      }
    }
    EXPECT_EQ(count, cluster.points.size()) << "cluster is not connected";
  }
}

hf::Partition PartitionOrFail(const Input &in, const hf::PartitionOptions &o) {
  auto result = hf::PartitionPointSet(in.points, in.normals, in.graph, o);
  EXPECT_TRUE(result.ok()) << result.status().message();
  return result.ok() ? std::move(result).value() : hf::Partition();
}

TEST(Partition, SphereWithExactNormals) {
  const Input in = MakeInput(hftest::SampleSphere(1.0, 0.04), false);
  hf::PartitionOptions o;
  o.min_patch_points = 0;  // so that every cluster must meet c1 itself
  const hf::Partition p = PartitionOrFail(in, o);
  CheckPartition(in, p, o);
  EXPECT_GE(p.leaf_count, p.clusters.size());
  // A sphere needs at least 4 caps below 90 degrees; few and large patches.
  EXPECT_GE(p.clusters.size(), 4u);
  EXPECT_LE(p.clusters.size(), 10u);
  EXPECT_EQ(p.stats.final_merge_angle_degrees, o.merge_angle_degrees);
}

TEST(Partition, TorusWithEstimatedNormals) {
  const Input in = MakeInput(hftest::SampleTorus(1.0, 0.35, 0.03), true);
  const hf::PartitionOptions o;
  const hf::Partition p = PartitionOrFail(in, o);
  CheckPartition(in, p, o);
  EXPECT_LE(p.clusters.size(), 24u);
}

TEST(Partition, FlatAndGentleSurfacesAreOnePatch) {
  const hf::PartitionOptions o;
  const Input plane = MakeInput(hftest::SamplePlane(1.0, 0.01, 0.002), true);
  const hf::Partition p = PartitionOrFail(plane, o);
  CheckPartition(plane, p, o);
  EXPECT_EQ(p.clusters.size(), 1u);
  EXPECT_EQ(p.leaf_count, 1u);
  // Terrain with slopes up to atan(0.3) ~ 17 degrees.
  const Input terrain = MakeInput(hftest::SampleTerrain(2.0, 0.02, 0.1, 3.0), true);
  const hf::Partition t = PartitionOrFail(terrain, o);
  CheckPartition(terrain, t, o);
  EXPECT_EQ(t.clusters.size(), 1u);
}

TEST(Partition, BoxFacesGroupAroundCorners) {
  // Three faces of a box fit in a cone of 54.7 degrees around their corner's diagonal, so a box
  // is a few patches (at most one per corner), never a patch with opposite faces.
  const auto s = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 1, 1), 0.03);
  const Input in = MakeInput(s, false);
  hf::PartitionOptions o;
  const hf::Partition p = PartitionOrFail(in, o);
  CheckPartition(in, p, o);
  EXPECT_LE(p.clusters.size(), 8u);
  for (const hf::Cluster &c : p.clusters) {
    for (uint32_t i : c.points)
      for (uint32_t j : {c.points.front(), c.points.back()})
        EXPECT_GT(in.normals[i].dot(in.normals[j]), -0.5);
  }
}

TEST(Partition, TouchingBoxesKeepOpposedFacesApart) {
  // Two unit boxes sharing the face x = 1: there the points of both boxes coincide in space
  // with opposite normals. They must end in different clusters.
  auto a = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 1, 1), 0.04, 3);
  const auto b = hftest::SampleBox(Vec3(1, 0, 0), Vec3(2, 1, 1), 0.04, 4);
  const size_t first_of_b = a.points.size();
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  const Input in = MakeInput(a, false);
  const hf::PartitionOptions o;
  const hf::Partition p = PartitionOrFail(in, o);
  CheckPartition(in, p, o);
  for (const hf::Cluster &c : p.clusters) {
    bool plus_x = false, minus_x = false;
    for (uint32_t i : c.points) {
      if (std::abs(in.points[i].x() - 1.0) > 1e-12) continue;
      (i < first_of_b ? plus_x : minus_x) = true;
    }
    EXPECT_FALSE(plus_x && minus_x);
  }
}

TEST(Partition, SameResultForAnyThreadCount) {
  const Input in = MakeInput(hftest::SampleTorus(1.0, 0.3, 0.035), true);
  hf::PartitionOptions o;
  o.threads = 1;
  const hf::Partition one = PartitionOrFail(in, o);
  o.threads = 2;
  const hf::Partition two = PartitionOrFail(in, o);
  EXPECT_EQ(one.cluster_of_point, two.cluster_of_point);
  EXPECT_EQ(one.leaf_of_point, two.leaf_of_point);
  ASSERT_EQ(one.clusters.size(), two.clusters.size());
  for (size_t c = 0; c < one.clusters.size(); ++c)
    EXPECT_EQ(one.clusters[c].cone.axis, two.clusters[c].cone.axis);
}

TEST(Partition, TargetAndCapOnThePatchCount) {
  const Input in = MakeInput(hftest::SampleSphere(1.0, 0.05), false);
  hf::PartitionOptions o;
  o.split_angle_degrees = 20.0;
  o.merge_angle_degrees = 25.0;
  o.min_patch_points = 0;
  const hf::Partition natural = PartitionOrFail(in, o);
  ASSERT_GT(natural.clusters.size(), 12u);
  // Stop merging early at a target.
  o.target_patches = natural.clusters.size() + 10;
  EXPECT_EQ(PartitionOrFail(in, o).clusters.size(), o.target_patches);
  o.target_patches = 0;
  // A cap below the natural count widens the merge cone, within max_merge_angle_degrees.
  o.max_patches = 10;
  const hf::Partition capped = PartitionOrFail(in, o);
  CheckPartition(in, capped, o);
  EXPECT_LE(capped.clusters.size(), 10u);
  EXPECT_GT(capped.stats.final_merge_angle_degrees, 25.0);
  // An impossible cap is an error, not a wrong partition.
  o.max_patches = 1;
  const auto impossible = hf::PartitionPointSet(in.points, in.normals, in.graph, o);
  ASSERT_FALSE(impossible.ok());
  EXPECT_NE(impossible.status().message().find("at most 1 height-field patches"),
            std::string::npos);
}

TEST(Partition, SmallClustersAreMergedWithinTheWiderCone) {
  const Input in = MakeInput(hftest::SampleTorus(1.0, 0.3, 0.03), true);
  hf::PartitionOptions o;
  o.min_patch_points = 0;
  const hf::Partition plain = PartitionOrFail(in, o);
  o.min_patch_points = 200;
  const hf::Partition merged = PartitionOrFail(in, o);
  CheckPartition(in, merged, o);
  size_t small_plain = 0, small_merged = 0;
  for (const auto &c : plain.clusters) small_plain += c.points.size() < 200;
  for (const auto &c : merged.clusters) small_merged += c.points.size() < 200;
  EXPECT_LE(small_merged, small_plain);
  EXPECT_LE(merged.clusters.size(), plain.clusters.size());
  EXPECT_EQ(merged.stats.small_merges > 0, small_plain > small_merged);
}

TEST(Partition, OneStartServesEveryMinimumSize) {
  // The encoder's grid candidates finish one start with their own minimum sizes, in any
  // order: each gets the partition a fresh PartitionPointSet gives.
  const Input in = MakeInput(hftest::SampleTorus(1.0, 0.3, 0.03), true);
  hf::PartitionOptions o;
  o.split_angle_degrees = 20.0;  // many clusters, some small
  o.merge_angle_degrees = 25.0;
  o.min_patch_points = 0;
  o.threads = 2;
  auto start = hf::StartPartition(in.points, in.normals, in.graph, o);
  ASSERT_TRUE(start.ok()) << start.status().message();
  size_t small_merges = 0;
  for (const size_t min_points : {200u, 0u, 50u, 200u}) {
    o.min_patch_points = min_points;
    o.threads = min_points == 50 ? 1 : 2;
    auto finished = hf::FinishPartition(*start.value(), o);
    ASSERT_TRUE(finished.ok()) << finished.status().message();
    const hf::Partition fresh = PartitionOrFail(in, o);
    const hf::Partition &p = finished.value();
    EXPECT_EQ(p.cluster_of_point, fresh.cluster_of_point) << min_points;
    EXPECT_EQ(p.leaf_of_point, fresh.leaf_of_point);
    EXPECT_EQ(p.stats.small_merges, fresh.stats.small_merges);
    EXPECT_EQ(p.stats.merges_undone, fresh.stats.merges_undone);
    ASSERT_EQ(p.clusters.size(), fresh.clusters.size());
    for (size_t c = 0; c < p.clusters.size(); ++c) {
      EXPECT_EQ(p.clusters[c].points, fresh.clusters[c].points);
      EXPECT_EQ(p.clusters[c].cone.axis, fresh.clusters[c].cone.axis);
    }
    small_merges += p.stats.small_merges;
  }
  EXPECT_GT(small_merges, 0u);  // the minimum sizes made a difference
  // Any other option needs a start of its own.
  o.merge_angle_degrees += 5.0;
  EXPECT_FALSE(hf::SameStart(hf::StartOptions(*start.value()), o));
  const auto refused = hf::FinishPartition(*start.value(), o);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.status().message().find("other options"), std::string::npos);
}

TEST(Partition, SpiralRampIsCutIntoSingleSheets) {
  // Two turns of a helicoid ramp z = c * theta, 1 <= r <= 2: connected, normals within 6 degrees
  // of z (the cone condition holds everywhere), yet it lies over itself after one turn.
  constexpr double kPi = 3.14159265358979323846;
  const double c = 0.08, spacing = 0.03;
  Input in;
  for (double r = 1.0; r <= 2.0; r += spacing) {
    const double step = spacing / r;
    for (double theta = 0.0; theta < 4.0 * kPi; theta += step) {
      in.points.push_back(Vec3(r * std::cos(theta), r * std::sin(theta), c * theta));
      in.normals.push_back(Vec3(c * std::sin(theta), -c * std::cos(theta), r).normalized());
    }
  }
  in.tree.reset(new hf::KdTree3(in.points));
  in.graph = hf::BuildKnnGraph(in.points, *in.tree, 11, 2);
  const hf::PartitionOptions o;
  const hf::Partition p = PartitionOrFail(in, o);
  CheckPartition(in, p, o);
  EXPECT_EQ(p.leaf_count, 1u);  // the cone alone would keep it in one piece
  EXPECT_GE(p.clusters.size(), 2u);
  // No cluster has points over each other: projected along its axis, points closer than one
  // spacing are less than half a turn apart in height.
  const double pitch = 2.0 * kPi * c;
  for (const hf::Cluster &cluster : p.clusters) {
    const Vec3 e1 = cluster.cone.axis.unitOrthogonal(), e2 = cluster.cone.axis.cross(e1);
    hf::PointList2 projected;
    for (uint32_t i : cluster.points)
      projected.push_back(hf::Vec2(in.points[i].dot(e1), in.points[i].dot(e2)));
    hf::KdTree2 tree(projected);
    std::vector<hf::Neighbour> near;
    size_t overlaps = 0;
    for (size_t k = 0; k < projected.size(); ++k) {
      tree.Radius(projected[k], spacing, &near);
      for (const hf::Neighbour &nb : near) {
        const double dz = (in.points[cluster.points[nb.index]] - in.points[cluster.points[k]])
                              .dot(cluster.cone.axis);
        overlaps += std::abs(dz) > 0.5 * pitch;
      }
    }
    EXPECT_EQ(overlaps, 0u) << "cluster of " << cluster.points.size() << " points";
  }
}

TEST(Partition, CoincidentPointsWithDifferentNormals) {
  // All positions equal: the spatial cut is impossible, the normal cut must take over.
  Input in;
  for (int i = 0; i < 40; ++i) {
    in.points.push_back(Vec3(1, 1, 1));
    in.normals.push_back(i % 2 ? Vec3::UnitZ() : Vec3(0.3, 0, -1).normalized());
  }
  in.tree.reset(new hf::KdTree3(in.points));
  in.graph = hf::BuildKnnGraph(in.points, *in.tree, 6, 1);
  hf::PartitionOptions o;
  const hf::Partition p = PartitionOrFail(in, o);
  CheckPartition(in, p, o);
  EXPECT_EQ(p.stats.unsplittable_leaves, 0u);
  EXPECT_EQ(p.clusters.size(), 2u);
}

TEST(Partition, BadInputGivesClearErrors) {
  const Input in = MakeInput(hftest::SampleSphere(1.0, 0.2), false);
  hf::PartitionOptions o;
  o.split_angle_degrees = 95.0;
  auto r = hf::PartitionPointSet(in.points, in.normals, in.graph, o);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("(0, 90)"), std::string::npos);
  o = hf::PartitionOptions();
  o.merge_angle_degrees = o.split_angle_degrees - 1.0;
  EXPECT_FALSE(hf::PartitionPointSet(in.points, in.normals, in.graph, o).ok());
  PointList fewer(in.normals.begin(), in.normals.end() - 1);
  r = hf::PartitionPointSet(in.points, fewer, in.graph, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("one normal per point"), std::string::npos);
  PointList zero = in.normals;
  zero[3] = Vec3::Zero();
  r = hf::PartitionPointSet(in.points, zero, in.graph, {});
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.status().message().find("unit vectors"), std::string::npos);
  // Empty input is a valid, empty partition.
  PointList none;
  hf::KdTree3 empty_tree(none);
  r = hf::PartitionPointSet(none, none, hf::BuildKnnGraph(none, empty_tree, 5, 1), {});
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE(r.value().clusters.empty());
}

TEST(Partition, ConeCostIsTheSumOfSquaredDeviations) {
  const auto s = hftest::SampleSphere(1.0, 0.3);
  const Vec3 axis = Vec3(0.2, -0.4, 1.0).normalized();
  double direct = 0.0;
  Vec3 sum = Vec3::Zero();
  for (const Vec3 &n : s.normals) {
    direct += (n - axis).squaredNorm();
    sum += n;
  }
  EXPECT_NEAR(hf::ConeCost(s.normals.size(), sum, axis), direct, 1e-9 * direct);
}

}  // namespace

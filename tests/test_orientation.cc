#include <cmath>

#include <gtest/gtest.h>

#include "hfcore/geometry/knn_graph.h"
#include "hfcore/geometry/normals.h"
#include "hfcore/geometry/orientation.h"
#include "util/surfaces.h"

namespace {

using hf::PointList;
using hf::Vec3;

// PCA normals (unoriented) + orientation; returns the oriented normals.
PointList EstimateAndOrient(const PointList &points, hf::OrientationStats *stats, int threads = 2) {
  hf::KdTree3 tree(points);
  const hf::KnnGraph graph = hf::BuildKnnGraph(points, tree, 11, threads);
  PointList normals = hf::EstimateUnorientedNormals(points, tree, 12, threads);
  hf::OrientationOptions options;
  options.threads = threads;
  EXPECT_TRUE(hf::OrientNormals(points, graph, options, &normals, stats).ok());
  return normals;
}

size_t CountInward(const PointList &normals, const PointList &truth) {
  size_t inward = 0;
  for (size_t i = 0; i < normals.size(); ++i) inward += normals[i].dot(truth[i]) <= 0.0;
  return inward;
}

TEST(KnnGraph, ExcludesSelfEvenWithDuplicates) {
  PointList pts = hftest::SamplePlane(1.0, 0.1, 0.0).points;
  pts.push_back(pts[5]);
  pts.push_back(pts[5]);
  hf::KdTree3 tree(pts);
  const hf::KnnGraph graph = hf::BuildKnnGraph(pts, tree, 6, 2);
  ASSERT_EQ(graph.size(), pts.size());
  for (size_t i = 0; i < pts.size(); ++i) {
    ASSERT_EQ(graph.end(i) - graph.begin(i), 6u);
    for (uint32_t e = graph.begin(i); e < graph.end(i); ++e) {
      EXPECT_NE(graph.neighbours[e], i);
      EXPECT_NEAR(hf::KnnGraph::Distance(pts, i, graph.neighbours[e]),
                  (pts[graph.neighbours[e]] - pts[i]).norm(), 1e-6);
    }
  }
  // The copies of point 5 see each other at distance 0.
  EXPECT_EQ(hf::KnnGraph::Distance(pts, pts.size() - 1, graph.neighbours[graph.begin(pts.size() - 1)]),
            0.0f);
  // Fewer points than k: every other point.
  PointList three = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  hf::KdTree3 small(three);
  const hf::KnnGraph g3 = hf::BuildKnnGraph(three, small, 6, 1);
  EXPECT_EQ(g3.end(0) - g3.begin(0), 2u);
}

TEST(Orientation, SphereNormalsPointOutward) {
  const auto s = hftest::SampleSphere(1.0, 0.04);
  hf::OrientationStats stats;
  const PointList normals = EstimateAndOrient(s.points, &stats);
  EXPECT_EQ(stats.components, 1u);
  EXPECT_EQ(CountInward(normals, s.normals), 0u);
}

TEST(Orientation, TorusNormalsPointOutward) {
  const auto s = hftest::SampleTorus(1.0, 0.35, 0.03);
  hf::OrientationStats stats;
  const PointList normals = EstimateAndOrient(s.points, &stats);
  EXPECT_EQ(stats.components, 1u);
  EXPECT_EQ(CountInward(normals, s.normals), 0u);
}

TEST(Orientation, BoxNormalsPointOutwardExceptAtEdges) {
  const auto s = hftest::SampleBox(Vec3(0, 0, 0), Vec3(1, 0.6, 0.4), 0.025);
  hf::OrientationStats stats;
  const PointList normals = EstimateAndOrient(s.points, &stats);
  // On the edges PCA normals are diagonal; only there may the sign be ambiguous, and then the
  // normal must still be consistent with the faces: it never points into the box.
  size_t inward = 0;
  for (size_t i = 0; i < normals.size(); ++i) {
    const Vec3 to_centre = Vec3(0.5, 0.3, 0.2) - s.points[i];
    inward += normals[i].dot(to_centre) > 0.0;
  }
  EXPECT_EQ(inward, 0u);
}

TEST(Orientation, SeparateComponentsAreEachOutward) {
  auto a = hftest::SampleSphere(1.0, 0.06);
  const auto b = hftest::SampleSphere(0.5, 0.06, Vec3(5, 0, 0));
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.normals.insert(a.normals.end(), b.normals.begin(), b.normals.end());
  hf::OrientationStats stats;
  const PointList normals = EstimateAndOrient(a.points, &stats);
  EXPECT_EQ(stats.components, 2u);
  EXPECT_EQ(CountInward(normals, a.normals), 0u);
}

TEST(Orientation, RepairsRandomSignsAndIsThreadIndependent) {
  const auto s = hftest::SampleTorus(1.0, 0.4, 0.04);
  hf::KdTree3 tree(s.points);
  const hf::KnnGraph graph = hf::BuildKnnGraph(s.points, tree, 10, 2);
  PointList scrambled = s.normals;
  for (size_t i = 0; i < scrambled.size(); i += 3) scrambled[i] = -scrambled[i];
  PointList one = scrambled, two = scrambled;
  hf::OrientationOptions options;
  options.threads = 1;
  ASSERT_TRUE(hf::OrientNormals(s.points, graph, options, &one).ok());
  options.threads = 2;
  ASSERT_TRUE(hf::OrientNormals(s.points, graph, options, &two).ok());
  EXPECT_EQ(one, two);
  EXPECT_EQ(CountInward(one, s.normals), 0u);
}

TEST(Orientation, OpenSurfaceIsConsistent) {
  // A plane has no outside: the signs must only agree with each other.
  const auto s = hftest::SampleTerrain(2.0, 0.03, 0.2, 3.0);
  hf::OrientationStats stats;
  const PointList normals = EstimateAndOrient(s.points, &stats);
  const size_t inward = CountInward(normals, s.normals);
  EXPECT_TRUE(inward == 0 || inward == normals.size()) << inward;
}

TEST(Orientation, RejectsMismatchedInput) {
  const auto s = hftest::SampleSphere(1.0, 0.2);
  hf::KdTree3 tree(s.points);
  const hf::KnnGraph graph = hf::BuildKnnGraph(s.points, tree, 8, 1);
  PointList normals(s.points.size() - 1, Vec3::UnitZ());
  const hf::Status status = hf::OrientNormals(s.points, graph, {}, &normals);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("one normal per point"), std::string::npos);
  PointList empty_points, empty_normals;
  hf::KdTree3 empty_tree(empty_points);
  EXPECT_TRUE(hf::OrientNormals(empty_points, hf::BuildKnnGraph(empty_points, empty_tree, 8, 1), {},
                                &empty_normals)
                  .ok());
}

}  // namespace

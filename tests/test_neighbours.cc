#include <algorithm>
#include <random>

#include <gtest/gtest.h>

#include "hfcore/geometry/neighbours.h"
#include "hfcore/geometry/normals.h"
#include "util/surfaces.h"

namespace {

// Brute-force reference for the k-d tree wrapper.
std::vector<hf::Neighbour> BruteKnn(const hf::PointList &pts, const hf::Vec3 &q, size_t k) {
  std::vector<hf::Neighbour> all;
  for (size_t i = 0; i < pts.size(); ++i) {
    // Summed in coordinate order, as nanoflann does (Eigen's own reduction order is its own).
    const hf::Vec3 d = pts[i] - q;
    all.push_back({static_cast<uint32_t>(i), d.x() * d.x() + d.y() * d.y() + d.z() * d.z()});
  }
  std::sort(all.begin(), all.end(), [](const hf::Neighbour &a, const hf::Neighbour &b) {
    return a.sq_dist < b.sq_dist || (a.sq_dist == b.sq_dist && a.index < b.index);
  });
  all.resize(std::min(k, all.size()));
  return all;
}

TEST(Neighbours, KnnMatchesBruteForce) {
  std::mt19937 rng(7);
  hf::PointList pts;
  for (int i = 0; i < 500; ++i)
    pts.emplace_back(rng() % 1000 * 1e-3, rng() % 1000 * 1e-3, rng() % 1000 * 1e-3);
  hf::KdTree3 tree(pts);
  std::vector<hf::Neighbour> nb;
  for (int t = 0; t < 50; ++t) {
    const hf::Vec3 q(rng() % 1000 * 1e-3, rng() % 1000 * 1e-3, rng() % 1000 * 1e-3);
    tree.Knn(q, 7, &nb);
    const auto ref = BruteKnn(pts, q, 7);
    ASSERT_EQ(nb.size(), ref.size());
    for (size_t i = 0; i < nb.size(); ++i) EXPECT_DOUBLE_EQ(nb[i].sq_dist, ref[i].sq_dist);
    EXPECT_EQ(tree.Nearest(q).sq_dist, ref[0].sq_dist);
  }
}

TEST(Neighbours, RadiusIsSortedAndComplete) {
  const auto s = hftest::SamplePlane(1.0, 0.05, 0.0);
  hf::KdTree3 tree(s.points);
  std::vector<hf::Neighbour> nb;
  const hf::Vec3 q(0.5, 0.5, 0.0);
  tree.Radius(q, 0.12, &nb);
  size_t expected = 0;
  for (const auto &p : s.points) expected += (p - q).norm() <= 0.12;
  EXPECT_EQ(nb.size(), expected);
  EXPECT_TRUE(std::is_sorted(nb.begin(), nb.end(), [](const auto &a, const auto &b) {
    return a.sq_dist < b.sq_dist;
  }));
}

TEST(Neighbours, VisitWithinSeesRadiusPointsAndStopsWhenAsked) {
  const auto s = hftest::SamplePlane(1.0, 0.05, 0.0);
  hf::KdTree3 tree(s.points);
  const hf::Vec3 q(0.5, 0.5, 0.01);
  std::vector<hf::Neighbour> radius, visited;
  tree.Radius(q, 0.12, &radius);
  ASSERT_GT(radius.size(), 10u);
  EXPECT_TRUE(tree.VisitWithin(q, 0.12, [&](const hf::Neighbour &nb) {
    visited.push_back(nb);
    return true;
  }));
  auto by_index = [](const hf::Neighbour &a, const hf::Neighbour &b) { return a.index < b.index; };
  std::sort(radius.begin(), radius.end(), by_index);
  std::sort(visited.begin(), visited.end(), by_index);
  ASSERT_EQ(visited.size(), radius.size());
  for (size_t i = 0; i < radius.size(); ++i) {
    EXPECT_EQ(visited[i].index, radius[i].index);
    EXPECT_EQ(visited[i].sq_dist, radius[i].sq_dist);
  }
  // The visitor ends the search: no point after the third.
  size_t seen = 0;
  EXPECT_FALSE(tree.VisitWithin(q, 0.12, [&](const hf::Neighbour &) { return ++seen < 3; }));
  EXPECT_EQ(seen, 3u);
  hf::PointList none;
  hf::KdTree3 empty(none);
  EXPECT_TRUE(empty.VisitWithin(q, 1.0, [&](const hf::Neighbour &) { return false; }));
}

TEST(Neighbours, EmptyTreeAnswersNothing) {
  hf::PointList none;
  hf::KdTree3 tree(none);
  std::vector<hf::Neighbour> nb;
  tree.Knn(hf::Vec3::Zero(), 5, &nb);
  EXPECT_TRUE(nb.empty());
  tree.Radius(hf::Vec3::Zero(), 1.0, &nb);
  EXPECT_TRUE(nb.empty());
}

TEST(Normals, PcaNormalsOfSphereAreRadial) {
  const auto s = hftest::SampleSphere(1.0, 0.05);
  hf::KdTree3 tree(s.points);
  const hf::PointList normals = hf::EstimateUnorientedNormals(s.points, tree, 12, 2);
  ASSERT_EQ(normals.size(), s.points.size());
  double worst = 1.0;
  for (size_t i = 0; i < normals.size(); ++i)
    worst = std::min(worst, std::abs(normals[i].dot(s.normals[i])));
  EXPECT_GT(worst, 0.999);
}

}  // namespace

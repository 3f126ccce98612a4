// The MLS projection operator: second-order accuracy on curved surfaces, normals, idempotence,
// determinism under threads, and robustness on degenerate input.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "hfcore/geometry/mls.h"
#include "hfcore/parallel.h"
#include "util/surfaces.h"

namespace {

using hf::MlsProjection;
using hf::MlsSurface;
using hf::PointList;
using hf::Vec3;

constexpr double kPi = 3.14159265358979323846;

bool Finite(const Vec3 &v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]);
}

// Angle between two lines (normals have an arbitrary sign).
double LineAngle(const Vec3 &a, const Vec3 &b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized()))));
}

// Uniform random points on the unit sphere (not the sample positions).
PointList RandomDirections(int count, uint32_t seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  PointList dirs;
  while (static_cast<int>(dirs.size()) < count) {
    const Vec3 d(gauss(rng), gauss(rng), gauss(rng));
    if (d.norm() > 1e-3) dirs.push_back(d.normalized());
  }
  return dirs;
}

class SphereTest : public ::testing::Test {
 protected:
  static constexpr double kRadius = 1.0;
  static constexpr double kSpacing = 0.02;
  static void SetUpTestSuite() {
    sphere_ = new hftest::SampledSurface(hftest::SampleSphere(kRadius, kSpacing));
    surface_ = new MlsSurface(sphere_->points);
  }
  static void TearDownTestSuite() {
    delete surface_;
    delete sphere_;
  }
  static hftest::SampledSurface *sphere_;
  static MlsSurface *surface_;
};
hftest::SampledSurface *SphereTest::sphere_ = nullptr;
MlsSurface *SphereTest::surface_ = nullptr;

// A plane-only MLS is off by ~h²/(2R) = 0.08 s here; the quadratic fit must be 80x better.
TEST_F(SphereTest, ProjectsBackOntoSphereToSecondOrder) {
  const double tolerance = 1e-3 * kSpacing;
  double worst = 0.0, worst_angle = 0.0;
  const PointList directions = RandomDirections(3000, 11);
  for (double offset : {0.0, 0.3 * kSpacing, -0.3 * kSpacing}) {
    for (const Vec3 &d : directions) {
      const Vec3 q = (kRadius + offset) * d;
      const MlsProjection p = surface_->Project(q);
      ASSERT_TRUE(p.ok) << "q = " << q.transpose() << " offset " << offset;
      worst = std::max(worst, std::abs(p.point.norm() - kRadius));
      worst_angle = std::max(worst_angle, LineAngle(p.normal, p.point));
      // Orthogonal projection: the foot point lies on the ray through q.
      EXPECT_LT((p.point - kRadius * d).norm(), tolerance);
    }
  }
  EXPECT_LT(worst, tolerance);
  EXPECT_LT(worst_angle, 1e-4);
  RecordProperty("worst_radial_error_in_spacings", std::to_string(worst / kSpacing));
}

TEST_F(SphereTest, SamplesProjectOntoSphere) {
  for (size_t i = 0; i < sphere_->points.size(); i += 7) {
    const MlsProjection p = surface_->Project(sphere_->points[i]);
    ASSERT_TRUE(p.ok);
    EXPECT_NEAR(p.point.norm(), kRadius, 1e-3 * kSpacing);
    EXPECT_LT(LineAngle(p.normal, sphere_->normals[i]), 1e-4);
  }
}

TEST_F(SphereTest, ProjectionIsIdempotent) {
  for (const Vec3 &d : RandomDirections(300, 5)) {
    const MlsProjection first = surface_->Project((kRadius + 0.2 * kSpacing) * d);
    ASSERT_TRUE(first.ok);
    const MlsProjection second = surface_->Project(first.point);
    ASSERT_TRUE(second.ok);
    EXPECT_LT((second.point - first.point).norm(), 1e-5 * kSpacing);
    EXPECT_LE(second.iterations, 2);
  }
}

TEST_F(SphereTest, SpacingMatchesSampling) {
  // Mean distance to the 8 nearest neighbours of a near-uniform sampling at spacing s is
  // between s and 1.5 s; the interpolated spacing between samples agrees.
  EXPECT_GT(surface_->median_spacing(), 0.9 * kSpacing);
  EXPECT_LT(surface_->median_spacing(), 1.5 * kSpacing);
  for (const Vec3 &d : RandomDirections(50, 3)) {
    const double s = surface_->SpacingAt(kRadius * d);
    EXPECT_GT(s, 0.9 * kSpacing);
    EXPECT_LT(s, 1.5 * kSpacing);
  }
}

TEST_F(SphereTest, ThreadedProjectionIsBitIdentical) {
  const PointList directions = RandomDirections(2000, 9);
  auto project_all = [&](int threads) {
    PointList out(directions.size());
    hf::ParallelFor(directions.size(), threads, [&](size_t i) {
      out[i] = surface_->Project((kRadius + 0.1 * kSpacing) * directions[i]).point;
    });
    return out;
  };
  const PointList one = project_all(1);
  const PointList four = project_all(4);
  for (size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], four[i]) << i;
}

// A call that continues the previous one (the next step of a line search) may reuse its
// candidates: the same neighbours, so the result of a fresh call up to rounding (distances
// computed by us rather than by the tree); exactly a fresh call's where the previous call was
// on another surface or far away (then the candidates must not be used).
TEST_F(SphereTest, ContinuedProjectionEqualsFreshOne) {
  const MlsSurface shifted(sphere_->points);  // same points, another surface object
  const PointList directions = RandomDirections(500, 21);
  size_t continued = 0;
  for (size_t k = 0; k + 1 < directions.size(); ++k) {
    const Vec3 q = (kRadius + 0.3 * kSpacing) * directions[k];
    const MlsProjection first = surface_->Project(q);
    ASSERT_TRUE(first.ok);
    // Near: the foot point, nudged off the surface, as the resampler's next step.
    const Vec3 near = first.point + 0.05 * kSpacing * first.normal;
    const MlsProjection fresh = surface_->Project(near);
    surface_->Project(q);
    const MlsProjection reused = surface_->Project(near, /*continue_previous=*/true);
    ASSERT_TRUE(reused.ok);
    ASSERT_LT((fresh.point - reused.point).norm(), 1e-9 * kSpacing) << k;
    ASSERT_LT((fresh.normal - reused.normal).norm(), 1e-9) << k;
    ++continued;
    // Far, and after a call on another surface: nothing stale may serve.
    const Vec3 far = (kRadius + 0.3 * kSpacing) * directions[k + 1];
    const MlsProjection far_fresh = surface_->Project(far);
    surface_->Project(q);
    EXPECT_EQ(far_fresh.point, surface_->Project(far, true).point) << k;
    shifted.Project(far);
    EXPECT_EQ(fresh.point, surface_->Project(near, true).point) << k;
  }
  EXPECT_EQ(continued, directions.size() - 1);
}

TEST(MlsTorus, ProjectsOntoTorusWithAccurateNormals) {
  const double major = 1.0, minor = 0.35, spacing = 0.02;
  const hftest::SampledSurface torus = hftest::SampleTorus(major, minor, spacing);
  const MlsSurface surface(torus.points);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> angle(0.0, 2.0 * kPi);
  double worst = 0.0, worst_angle = 0.0;
  for (int i = 0; i < 3000; ++i) {
    const double u = angle(rng), v = angle(rng);
    const Vec3 ring(std::cos(u), std::sin(u), 0.0);
    const Vec3 normal = std::cos(v) * ring + std::sin(v) * Vec3(0, 0, 1);
    for (double offset : {0.0, 0.3 * spacing, -0.3 * spacing}) {
      const Vec3 q = major * ring + (minor + offset) * normal;
      const MlsProjection p = surface.Project(q);
      ASSERT_TRUE(p.ok);
      const Vec3 axis_point = major * Vec3(p.point.x(), p.point.y(), 0.0).normalized();
      const Vec3 radial = p.point - axis_point;
      worst = std::max(worst, std::abs(radial.norm() - minor));
      worst_angle = std::max(worst_angle, LineAngle(p.normal, radial));
    }
  }
  EXPECT_LT(worst, 1e-3 * spacing);
  EXPECT_LT(worst_angle, 2e-3);
}

TEST(MlsPlane, NoisyPlaneGivesSmootherSurface) {
  const hftest::SampledSurface plane = hftest::SamplePlane(40.0, 1.0, 0.1);
  const MlsSurface surface(plane.points);
  double surface_sq = 0.0, sample_sq = 0.0;
  int count = 0;
  for (size_t i = 0; i < plane.points.size(); ++i) {
    const Vec3 &p = plane.points[i];
    if (p.x() < 5 || p.x() > 35 || p.y() < 5 || p.y() > 35) continue;
    const MlsProjection proj = surface.Project(Vec3(p.x(), p.y(), 0.0));
    ASSERT_TRUE(proj.ok);
    surface_sq += proj.point.z() * proj.point.z();
    sample_sq += p.z() * p.z();
    EXPECT_LT(LineAngle(proj.normal, Vec3(0, 0, 1)), 0.2);
    ++count;
  }
  // The surface keeps well under the sample noise (about 0.45 of it here).
  EXPECT_LT(std::sqrt(surface_sq / count), 0.7 * std::sqrt(sample_sq / count));
}

TEST(MlsRobustness, DuplicatePointsKeepAccuracy) {
  hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.03);
  PointList doubled = sphere.points;
  doubled.insert(doubled.end(), sphere.points.begin(), sphere.points.end());
  const MlsSurface surface(doubled);
  for (const Vec3 &d : RandomDirections(500, 21)) {
    const MlsProjection p = surface.Project(1.01 * d);
    ASSERT_TRUE(p.ok);
    EXPECT_NEAR(p.point.norm(), 1.0, 1e-3 * 0.03);
  }
}

// Spacings made on demand give the same surface: the projections to the bit (made first,
// while the spacings are still partial), then every spacing and the median; also where
// clusters of duplicates (12 copies: more than the neighbours counted) have no spacing of their
// own and the median stands in.
TEST(MlsRobustness, SpacingOnDemandIsTheSame) {
  hf::MlsOptions on_demand;
  on_demand.spacing_on_demand = true;
  on_demand.threads = 2;
  const PointList sphere = hftest::SampleSphere(1.0, 0.04).points;
  PointList duplicated = sphere;
  for (size_t i = 0; i < 40; ++i) duplicated.insert(duplicated.end(), 11, sphere[i * 97]);
  for (const PointList *points : std::vector<const PointList *>{&sphere, &duplicated}) {
    const MlsSurface all(*points), lazy(*points, on_demand);
    EXPECT_TRUE(hf::SameMlsSurface(all.options(), lazy.options()));
    const PointList directions = RandomDirections(300, 5);
    std::vector<MlsProjection> projected(directions.size());
    hf::ParallelFor(directions.size(), 2, [&](size_t k) {
      projected[k] = lazy.Project(1.02 * directions[k]);
    });
    for (size_t k = 0; k < directions.size(); ++k) {
      const MlsProjection a = all.Project(1.02 * directions[k]);
      ASSERT_EQ(a.ok, projected[k].ok);
      ASSERT_EQ(a.point, projected[k].point);
      ASSERT_EQ(a.normal, projected[k].normal);
    }
    size_t median_stands_in = 0;
    for (size_t i = 0; i < points->size(); ++i) {
      ASSERT_EQ(all.spacing(i), lazy.spacing(i)) << i;
      median_stands_in += all.spacing(i) == all.median_spacing();
    }
    ASSERT_EQ(all.median_spacing(), lazy.median_spacing());
    if (points == &duplicated) {
      EXPECT_GE(median_stands_in, 40u * 12);
    }
  }
  // All points coincident: no spacing anywhere, every projection fails in both.
  const PointList same(30, Vec3(1, 2, 3));
  const MlsSurface all(same), lazy(same, on_demand);
  EXPECT_FALSE(lazy.Project(Vec3(1, 2, 3.1)).ok);
  EXPECT_EQ(lazy.median_spacing(), 0.0);
  EXPECT_EQ(all.median_spacing(), 0.0);
}

TEST(MlsRobustness, SpacingsMadeBesideOtherWorkAreTheSame) {
  // The encoder's analysis makes the surface's tree, then its spacings on a thread of their
  // own while the neighbour graph's normals are oriented: the same surface as at once.
  hf::MlsOptions options;
  options.threads = 2;
  const PointList sphere = hftest::SampleSphere(1.0, 0.04).points;
  const MlsSurface whole(sphere, options);
  MlsSurface split(sphere, options, MlsSurface::TreeOnly{});
  std::vector<hf::Neighbour> nb;
  split.tree().Knn(sphere[3], 5, &nb);  // the tree serves before the spacings are made
  EXPECT_EQ(nb.size(), 5u);
  std::thread spacings([&split] { split.MakeSpacings(); });
  spacings.join();
  for (size_t i = 0; i < sphere.size(); ++i) ASSERT_EQ(whole.spacing(i), split.spacing(i)) << i;
  EXPECT_EQ(whole.median_spacing(), split.median_spacing());
  for (const Vec3 &d : RandomDirections(50, 9)) {
    const MlsProjection a = whole.Project(1.03 * d), b = split.Project(1.03 * d);
    ASSERT_EQ(a.ok, b.ok);
    ASSERT_EQ(a.point, b.point);
  }
}

// The spacings of a set of several of the constructor's blocks (2^16 points), in an order where
// many neighbours lie in later blocks, with duplicates: the definition (mean distance to the 8
// nearest others, then averaged over the same neighbourhood, positive values only), computed
// here point by point.
TEST(MlsRobustness, SpacingsOverManyBlocksFollowTheDefinition) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  hf::PointList points;
  const int side = 420;  // 176,400 grid points on a wavy sheet, then shuffled
  for (int i = 0; i < side; ++i)
    for (int j = 0; j < side; ++j)
      points.emplace_back(i * 0.01, j * 0.01, 0.02 * std::sin(0.05 * i) * std::cos(0.07 * j));
  std::shuffle(points.begin() + side * side / 2, points.end(), rng);  // the second half only
  for (int d = 0; d < 200; ++d) points.push_back(points[static_cast<size_t>(u(rng) * 1000)]);
  const hf::MlsSurface surface(points);
  const hf::KdTree3 tree(points);
  const size_t k = hf::MlsOptions().spacing_neighbours + 1;
  std::vector<double> raw(points.size());
  std::vector<hf::Neighbour> nb;
  for (size_t i = 0; i < points.size(); ++i) {
    tree.Knn(points[i], k, &nb);
    double sum = 0.0;
    for (size_t j = 1; j < nb.size(); ++j) sum += std::sqrt(nb[j].sq_dist);
    raw[i] = sum / static_cast<double>(nb.size() - 1);
  }
  size_t differing = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    tree.Knn(points[i], k, &nb);
    double sum = 0.0;
    int used = 0;
    for (const hf::Neighbour &n : nb)
      if (raw[n.index] > 0.0) sum += raw[n.index], ++used;
    const double expected = used > 0 ? sum / used : surface.median_spacing();
    differing += surface.spacing(i) != expected;
  }
  EXPECT_EQ(differing, 0u);
}

TEST(MlsRobustness, DegenerateInputFailsCleanly) {
  const PointList empty;
  const MlsSurface empty_surface(empty);
  EXPECT_FALSE(empty_surface.Project(Vec3(0, 0, 0)).ok);

  const PointList single = {Vec3(1, 2, 3)};
  const MlsSurface single_surface(single);
  const MlsProjection s = single_surface.Project(Vec3(0, 0, 0));
  EXPECT_FALSE(s.ok);
  EXPECT_TRUE(Finite(s.point));

  const PointList same(50, Vec3(1, 1, 1));
  const MlsSurface same_surface(same);
  const MlsProjection c = same_surface.Project(Vec3(1.1, 1, 1));
  EXPECT_FALSE(c.ok);
  EXPECT_TRUE(Finite(c.point));

  PointList line;
  for (int i = 0; i < 200; ++i) line.emplace_back(0.01 * i, 0.0, 0.0);
  const MlsSurface line_surface(line);
  const MlsProjection l = line_surface.Project(Vec3(1.0, 0.001, 0.0));
  EXPECT_FALSE(l.ok);
  EXPECT_TRUE(Finite(l.point));
  EXPECT_TRUE(Finite(l.normal));
}

TEST(MlsRobustness, NonFiniteAndFarQueriesTerminate) {
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.05);
  const MlsSurface surface(sphere.points);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_FALSE(surface.Project(Vec3(nan, 0, 0)).ok);
  EXPECT_FALSE(surface.Project(Vec3(0, inf, 0)).ok);
  for (const Vec3 &q : {Vec3(1e3, 0, 0), Vec3(0, 0, -1e6), Vec3(0, 0, 0), Vec3(1e-9, 0, 0)}) {
    const MlsProjection p = surface.Project(q);
    EXPECT_TRUE(Finite(p.point));
    EXPECT_TRUE(Finite(p.normal));
    EXPECT_LE(p.iterations, surface.options().max_iterations);
    if (p.ok) {
      EXPECT_NEAR(p.point.norm(), 1.0, 0.05);
    }
  }
}

// Two separated clusters: queries near the isolated one fail (too sparse) or land on it, but
// never produce NaN, and queries on the dense part are unaffected.
TEST(MlsRobustness, IsolatedPointsDoNotDisturbDenseSurface) {
  hftest::SampledSurface plane = hftest::SamplePlane(20.0, 1.0, 0.0);
  PointList points = plane.points;
  points.emplace_back(100.0, 100.0, 50.0);
  points.emplace_back(100.5, 100.0, 50.0);
  const MlsSurface surface(points);
  const MlsProjection far = surface.Project(Vec3(100.2, 100.1, 50.3));
  EXPECT_TRUE(Finite(far.point));
  const MlsProjection near = surface.Project(Vec3(10.0, 10.0, 0.4));
  ASSERT_TRUE(near.ok);
  EXPECT_NEAR(near.point.z(), 0.0, 1e-9);
  EXPECT_NEAR(near.point.x(), 10.0, 1e-9);
}

}  // namespace

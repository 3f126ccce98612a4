#include "hfcore/geometry/normals.h"

#include <Eigen/Eigenvalues>

#include "hfcore/parallel.h"

namespace hf {

Vec3 PcaNormal(const PointList &points, const std::vector<Neighbour> &neighbours,
               double *planarity) {
  if (planarity) *planarity = 0.0;
  if (neighbours.size() < 3) return Vec3(0, 0, 1);
  Vec3 mean = Vec3::Zero();
  for (const Neighbour &n : neighbours) mean += points[n.index];
  mean /= static_cast<double>(neighbours.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Neighbour &n : neighbours) {
    const Vec3 d = points[n.index] - mean;
    AddOuterLower(d, &cov);  // computeDirect reads the lower triangle only
  }
  // Closed-form 3x3 solver: fast, and eigenvalues come in increasing order.
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
  solver.computeDirect(cov);
  const Vec3 eval = solver.eigenvalues();
  if (planarity) {
    const double sum = eval.sum();
    *planarity = sum > 0.0 ? eval[0] / sum : 0.0;
  }
  Vec3 normal = solver.eigenvectors().col(0);
  const double len = normal.norm();
  if (!(len > 0.0)) return Vec3(0, 0, 1);
  return normal / len;
}

PointList EstimateUnorientedNormals(const PointList &points, const KdTree3 &tree, int k,
                                    int threads) {
  PointList normals(points.size());
  ParallelForRange(points.size(), threads, 1024, [&](size_t begin, size_t end) {
    std::vector<Neighbour> nb;
    for (size_t i = begin; i < end; ++i) {
      tree.Knn(points[i], static_cast<size_t>(k), &nb);
      normals[i] = PcaNormal(points, nb);
    }
  });
  return normals;
}

}  // namespace hf

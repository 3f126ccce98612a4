// Basic geometric types shared by every hfcore stage.
#ifndef HFCORE_TYPES_H_
#define HFCORE_TYPES_H_

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross(), unitOrthogonal(), quaternions: needed almost everywhere

namespace hf {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using PointList = std::vector<Vec3>;    // positions (or normals), index = point id
using PointList2 = std::vector<Vec2>;   // 2D positions, e.g. projections on a base plane

// Axis-aligned bounding box of a point list; diagonal() is the paper's d_B.
struct BoundingBox {
  Vec3 min = Vec3::Constant(0.0);
  Vec3 max = Vec3::Constant(0.0);
  double diagonal() const { return (max - min).norm(); }
};
BoundingBox ComputeBoundingBox(const PointList &points);

// m's lower triangle += w x x^T, entry (r, c) as (w x_r) x_c: the operations of Eigen's
// m += w * (x * x.transpose()) on the triangle that symmetric solvers (LLT, computeDirect)
// read, in plain loops that stay inlined where Eigen's expressions do not (sanitized builds).
template <int N>
void AddWeightedOuterLower(double w, const Eigen::Matrix<double, N, 1> &x,
                           Eigen::Matrix<double, N, N> *m) {
  for (int r = 0; r < N; ++r) {
    const double wr = w * x[r];
    for (int c = 0; c <= r; ++c) (*m)(r, c) += wr * x[c];
  }
}
// m's lower triangle += x x^T, entry (r, c) as x_r x_c.
template <int N>
void AddOuterLower(const Eigen::Matrix<double, N, 1> &x, Eigen::Matrix<double, N, N> *m) {
  for (int r = 0; r < N; ++r) {
    for (int c = 0; c <= r; ++c) (*m)(r, c) += x[r] * x[c];
  }
}

}  // namespace hf

#endif  // HFCORE_TYPES_H_

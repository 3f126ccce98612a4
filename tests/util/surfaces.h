// Point sets sampled on analytic surfaces, for tests. All deterministic (fixed seeds).
#ifndef TESTS_UTIL_SURFACES_H_
#define TESTS_UTIL_SURFACES_H_

#include <cstdint>
#include <functional>

#include "hfcore/mesh_distance.h"
#include "hfcore/types.h"

namespace hftest {

struct SampledSurface {
  hf::PointList points;
  hf::PointList normals;  // exact outward unit normals
};

// Near-uniform (Fibonacci) sampling of a sphere of `radius` at about `spacing`.
SampledSurface SampleSphere(double radius, double spacing, const hf::Vec3 &centre = hf::Vec3::Zero());
// Torus around the z axis (major radius R, minor r), grid sampling at about `spacing`.
SampledSurface SampleTorus(double major_radius, double minor_radius, double spacing);
// Square [0,size]^2 of the plane z = 0 on a jittered grid of `spacing`, plus Gaussian noise of
// standard deviation `noise` along z.
SampledSurface SamplePlane(double size, double spacing, double noise, uint32_t seed = 1);
// Height field z = amplitude * sin(x*f) * cos(y*f) over [0,size]^2, jittered grid.
SampledSurface SampleTerrain(double size, double spacing, double amplitude, double frequency,
                             uint32_t seed = 2);
// Surface of the axis-aligned box [lo, hi], jittered grids on all six faces.
SampledSurface SampleBox(const hf::Vec3 &lo, const hf::Vec3 &hi, double spacing, uint32_t seed = 3);

// An n x n grid of vertices `spacing` apart in x and y at heights height(i, j) (called once
// per vertex, row by row: j outer, i inner), two triangles per cell wound counter-clockwise
// seen from +z, every diagonal from (i, j) to (i + 1, j + 1).
hf::TriangleMesh GridMesh(int n, double spacing, const std::function<double(int, int)> &height);

}  // namespace hftest

#endif  // TESTS_UTIL_SURFACES_H_

// The generated test surface of hfdraco_make_surface and hfdraco_bench -scaling: a bumpy sphere
// (radius 1 +- 0.15) sampled by a Fibonacci spiral, optionally with outliers off the surface.
#ifndef TOOLS_BUMPY_SPHERE_H_
#define TOOLS_BUMPY_SPHERE_H_

#include <memory>

#include "draco/point_cloud/point_cloud.h"

namespace hftools {

// `count` surface points, then `outliers` points scattered through the shell of radius 1.3 to 2
// (a fixed quasi-random sequence). Float32 positions only; the same points for the same counts.
std::unique_ptr<draco::PointCloud> MakeBumpySphere(long count, long outliers = 0);

// Replaces the colours of `pc` by generated 8-bit RGB ones (a COLOR attribute, uint8 x 3), from
// each point's place in the bounding box: a smooth gradient over the half x < centre, a
// checkerboard of 8 x 8 x 8 cells over the other half (colour tests of smooth and sharp
// content on any model). False if `pc` has no positions.
bool PaintColours(draco::PointCloud *pc);

}  // namespace hftools

#endif  // TOOLS_BUMPY_SPHERE_H_

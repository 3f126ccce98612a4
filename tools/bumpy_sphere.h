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

}  // namespace hftools

#endif  // TOOLS_BUMPY_SPHERE_H_

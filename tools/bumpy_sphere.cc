#include "bumpy_sphere.h"

#include <algorithm>
#include <cmath>

#include "draco/point_cloud/point_cloud_builder.h"

namespace hftools {

std::unique_ptr<draco::PointCloud> MakeBumpySphere(long count, long outliers) {
  const double pi = 3.14159265358979323846;
  const double golden = pi * (3.0 - std::sqrt(5.0));
  draco::PointCloudBuilder builder;
  builder.Start(static_cast<draco::PointIndex::ValueType>(count + outliers));
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  for (long i = 0; i < count; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / count;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const double phi = golden * i;
    const double theta = std::acos(z);
    const double radius = 1.0 + 0.1 * std::sin(5 * theta) * std::sin(4 * phi) +
                          0.05 * std::cos(9 * theta + 2 * phi);
    const float p[3] = {static_cast<float>(radius * r * std::cos(phi)),
                        static_cast<float>(radius * r * std::sin(phi)),
                        static_cast<float>(radius * z)};
    builder.SetAttributeValueForPoint(pos, draco::PointIndex(static_cast<uint32_t>(i)), p);
  }
  // Outliers: golden-ratio steps, so that the points are reproducible.
  for (long k = 0; k < outliers; ++k) {
    const double a = std::fmod(0.5 + k * 0.6180339887498949, 1.0);
    const double b = std::fmod(0.5 + k * 0.7548776662466927, 1.0);
    const double c = std::fmod(0.5 + k * 0.5698402909980532, 1.0);
    const double z = 2.0 * a - 1.0, phi = 2.0 * pi * b, radius = 1.3 + 0.7 * c;
    const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
    const float p[3] = {static_cast<float>(radius * r * std::cos(phi)),
                        static_cast<float>(radius * r * std::sin(phi)),
                        static_cast<float>(radius * z)};
    builder.SetAttributeValueForPoint(pos, draco::PointIndex(static_cast<uint32_t>(count + k)), p);
  }
  return builder.Finalize(false);
}

}  // namespace hftools

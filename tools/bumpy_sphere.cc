#include "bumpy_sphere.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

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

bool PaintColours(draco::PointCloud *pc) {
  const draco::PointAttribute *pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (pos == nullptr || pc->num_points() == 0) return false;
  while (pc->NumNamedAttributes(draco::GeometryAttribute::COLOR) > 0)
    pc->DeleteAttribute(pc->GetNamedAttributeId(draco::GeometryAttribute::COLOR));
  pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  std::vector<std::array<float, 3>> xyz(pc->num_points());
  std::array<float, 3> lo = {INFINITY, INFINITY, INFINITY}, hi = {-INFINITY, -INFINITY, -INFINITY};
  for (draco::PointIndex i(0); i < pc->num_points(); ++i) {
    pos->ConvertValue<float, 3>(pos->mapped_index(i), xyz[i.value()].data());
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], xyz[i.value()][a]);
      hi[a] = std::max(hi[a], xyz[i.value()][a]);
    }
  }
  draco::GeometryAttribute colour;
  colour.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, true, 3, 0);
  const int id = pc->AddAttribute(colour, true, pc->num_points());
  if (id < 0) return false;
  for (uint32_t i = 0; i < pc->num_points(); ++i) {
    double t[3];
    for (int a = 0; a < 3; ++a)
      t[a] = hi[a] > lo[a] ? (xyz[i][a] - lo[a]) / static_cast<double>(hi[a] - lo[a]) : 0.5;
    uint8_t rgb[3];
    if (t[0] < 0.5) {
      for (int a = 0; a < 3; ++a)
        rgb[a] = static_cast<uint8_t>(std::lround(30.0 + 195.0 * (a == 0 ? 2.0 * t[0] : t[a])));
    } else {
      int cells = 0;
      for (int a = 0; a < 3; ++a) cells += static_cast<int>(std::floor(std::min(t[a], 0.999) * 8));
      const bool dark = cells % 2 != 0;
      rgb[0] = dark ? 40 : 230;
      rgb[1] = dark ? 50 : 200;
      rgb[2] = dark ? 120 : 60;
    }
    pc->attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i), rgb);
  }
  return true;
}

}  // namespace hftools

// Encodes a generated sphere with the height-field method through the installed public API,
// decodes it again and checks the point count.
#include <cmath>
#include <cstdio>

#include "draco/point_cloud/point_cloud_builder.h"
#include "hfdraco/hfdraco.h"

int main() {
  const int n = 4000;
  draco::PointCloudBuilder builder;
  builder.Start(n);
  const int pos = builder.AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32);
  const double golden = 3.14159265358979323846 * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (2.0 * i + 1.0) / n, r = std::sqrt(1.0 - z * z);
    const float p[3] = {static_cast<float>(r * std::cos(golden * i)),
                        static_cast<float>(r * std::sin(golden * i)), static_cast<float>(z)};
    builder.SetAttributeValueForPoint(pos, draco::PointIndex(i), p);
  }
  std::unique_ptr<draco::PointCloud> pc = builder.Finalize(false);
  draco::EncoderBuffer buffer;
  hfdraco::HeightFieldEncoderOptions options;
  options.bits_per_point = 4;  // below 3 bpp the grid is sparser than the input
  const draco::Status status = hfdraco::EncodeHeightField(*pc, options, &buffer);
  if (!status.ok()) {
    std::fprintf(stderr, "encode failed: %s\n", status.error_msg());
    return 1;
  }
  auto decoded = hfdraco::DecodeBuffer(buffer.data(), buffer.size());
  if (!decoded.ok() || decoded.value()->num_points() < n * 9 / 10) {
    std::fprintf(stderr, "decode failed\n");
    return 1;
  }
  std::printf("consumer: %d points -> %zu bytes -> %u points\n", n, buffer.size(),
              decoded.value()->num_points());
  return 0;
}

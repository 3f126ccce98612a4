// hfdraco_make_surface: writes a point-sampled test surface (a bumpy sphere) as a PLY point
// cloud. The README's main job falls back to it where the default model cannot be fetched.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "draco/point_cloud/point_cloud_builder.h"
#include "draco_ext/geometry_io.h"

int main(int argc, char **argv) {
  std::string output;
  long count = 100000;
  long outliers = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) {
      output = argv[++i];
    } else if (a == "-n" && i + 1 < argc) {
      char *end = nullptr;
      count = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || count < 100 || count > 50000000) {
        std::fprintf(stderr, "Error: -n needs a point count in 100..50000000.\n");
        return 2;
      }
    } else if (a == "-outliers" && i + 1 < argc) {
      char *end = nullptr;
      outliers = std::strtol(argv[++i], &end, 10);
      if (*end != '\0' || outliers < 0 || outliers > 1000000) {
        std::fprintf(stderr, "Error: -outliers needs a point count in 0..1000000.\n");
        return 2;
      }
    } else if (a == "-h" || a == "--help") {
      std::printf("Usage: hfdraco_make_surface -o OUT.ply [-n POINTS] [-outliers K]\n"
                  "Writes a bumpy sphere (radius 1 +- 0.15) sampled by a Fibonacci spiral,\n"
                  "POINTS points (default 100000), as a PLY point cloud; -outliers adds K\n"
                  "points scattered through the shell of radius 1.3 to 2 (no surface).\n");
      return 0;
    } else {
      std::fprintf(stderr, "Error: unknown option '%s' (see -h).\n", a.c_str());
      return 2;
    }
  }
  if (output.empty()) {
    std::fprintf(stderr, "Error: no output file (-o).\n");
    return 2;
  }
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
  // Outliers: a fixed quasi-random sequence (golden-ratio steps), so the file is reproducible.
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
  std::unique_ptr<draco::PointCloud> pc = builder.Finalize(false);
  const draco::Status status = hfdraco::WriteGeometryFile(*pc, output);
  if (!status.ok()) {
    std::fprintf(stderr, "Error: %s\n", status.error_msg());
    return 1;
  }
  std::printf("%s: %ld points\n", output.c_str(), count + outliers);
  return 0;
}

// hfdraco_make_surface: writes a point-sampled test surface (a bumpy sphere) as a PLY point
// cloud. The README's main job falls back to it where the default model cannot be fetched.
#include <cstdio>
#include <cstdlib>
#include <string>

#include "bumpy_sphere.h"
#include "draco_ext/geometry_io.h"

int main(int argc, char **argv) {
  std::string output;
  long count = 100000;
  long outliers = 0;
  bool colours = false;
  std::string paint;  // -paint IN: that model's points, with generated colours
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
    } else if (a == "-paint" && i + 1 < argc) {
      paint = argv[++i];
    } else if (a == "-colors") {
      colours = true;
    } else if (a == "-h" || a == "--help") {
      std::printf("Usage: hfdraco_make_surface -o OUT.ply [-n POINTS] [-outliers K] [-colors]\n"
                  "       hfdraco_make_surface -o OUT.ply -paint MODEL (its points, painted as -colors)\n"
                  "Writes a bumpy sphere (radius 1 +- 0.15) sampled by a Fibonacci spiral,\n"
                  "POINTS points (default 100000), as a PLY point cloud; -outliers adds K\n"
                  "points scattered through the shell of radius 1.3 to 2 (no surface);\n"
                  "-colors adds 8-bit RGB colours: a gradient on one half, a checkerboard\n"
                  "on the other.\n");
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
  std::unique_ptr<draco::PointCloud> pc;
  if (!paint.empty()) {
    hfdraco::GeometryReadOptions read;
    read.as_point_cloud = true;
    auto model = hfdraco::ReadGeometryFile(paint, read);
    if (!model.ok()) {
      std::fprintf(stderr, "Error: cannot read %s: %s\n", paint.c_str(), model.status().error_msg());
      return 1;
    }
    pc = std::move(model).value();
    count = pc->num_points();
    outliers = 0;
    colours = true;
  } else {
    pc = hftools::MakeBumpySphere(count, outliers);
  }
  if (colours && !hftools::PaintColours(pc.get())) {
    std::fprintf(stderr, "Error: no points to paint.\n");
    return 1;
  }
  const draco::Status status = hfdraco::WriteGeometryFile(*pc, output);
  if (!status.ok()) {
    std::fprintf(stderr, "Error: %s\n", status.error_msg());
    return 1;
  }
  std::printf("%s: %ld points\n", output.c_str(), count + outliers);
  return 0;
}

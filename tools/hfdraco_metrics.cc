// hfdraco_metrics: geometry error of a decoded point set against the original.
//   hfdraco_metrics [-json] [-threads N] [-raw_points] ORIGINAL DECODED
// Reports the paper's symmetric MLS error E_rms (Ochotta & Saupe 2004, Section 2.1), MPEG D1/D2,
// the Hausdorff distance, where ORIGINAL has faces the exact mesh error e_mesh, and where both
// sets have colours MPEG's colour PSNR (BT.709 Y, Cb, Cr).
// Definitions: docs/metrics.md.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "draco/attributes/geometry_attribute.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/point_conversion.h"
#include "draco/point_cloud/point_cloud.h"
#include "hfcore/colour_metrics.h"
#include "hfcore/metrics.h"

namespace {

void PrintUsage() {
  std::fprintf(stderr,
               "Usage: hfdraco_metrics [-json] [-threads N] [-raw_points] ORIGINAL DECODED\n"
               "  ORIGINAL, DECODED  point sets (.ply, .obj, .las or .drc); their normals, if any, serve D2;\n"
               "                     an ORIGINAL with faces also gives the exact mesh error,\n"
               "                     colours in both the colour PSNR (Y, Cb, Cr)\n"
               "  -json              print one JSON object instead of the report\n"
               "  -threads N         worker threads (default: all cores)\n"
               "  -raw_points        MLS terms from the points themselves instead of their\n"
               "                     projections onto their own surface (docs/metrics.md)\n");
}

struct LoadedSet {
  hf::PointList points;
  hf::PointList normals;  // empty if the file has none
  hf::PointList colours;  // R'G'B' 0..255 per point; empty if the file has none
};

// Reads `path` with Draco's reader and copies POSITION (and NORMAL, if any) to hf lists.
// Reads PLY/OBJ (Draco's readers) or any .drc, stock or height-field (the decode dispatch).
bool LoadPointSet(const std::string &path, LoadedSet *out, std::string *error) {
  hfdraco::GeometryReadOptions read_options;
  read_options.as_point_cloud = true;
  auto read = hfdraco::ReadGeometryFile(path, read_options);
  if (!read.ok()) {
    *error = "cannot read '" + path + "': " + read.status().error_msg_string();
    return false;
  }
  const std::unique_ptr<draco::PointCloud> cloud = std::move(read).value();
  auto points = hfdraco::ExtractPositions(*cloud);
  if (!points.ok()) {
    *error = "'" + path + "': " + points.status().error_msg_string();
    return false;
  }
  out->points = std::move(points).value();
  out->normals = hfdraco::ExtractVec3Attribute(*cloud, draco::GeometryAttribute::NORMAL);
  out->colours = hfdraco::ExtractColours(*cloud);
  return true;
}

// The faces of ORIGINAL, read as a mesh (its point positions for the other measures stay those
// of the point-cloud reading). No faces is not an error: `note` then says why there is no e_mesh.
bool LoadMesh(const std::string &path, hf::TriangleMesh *mesh, std::string *note,
              std::string *error) {
  mesh->vertices.clear();
  mesh->faces.clear();
  auto read = hfdraco::ReadGeometryFile(path);
  if (!read.ok()) {
    *note = "ORIGINAL could not be read as a mesh (" + read.status().error_msg_string() +
            "): no exact mesh error";
    return true;
  }
  auto extracted = hfdraco::ExtractTriangleMesh(*read.value());
  if (!extracted.ok()) {
    *error = "'" + path + "': " + extracted.status().error_msg_string();
    return false;
  }
  *mesh = std::move(extracted).value();
  if (mesh->faces.empty()) *note = "ORIGINAL has no faces: no exact mesh error (e_mesh)";
  return true;
}

// JSON has no infinity: an infinite PSNR (identical sets) is written as null.
std::string JsonNumber(double v) {
  if (!std::isfinite(v)) return "null";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.17g", v);
  return buffer;
}

std::string JsonString(const std::string &s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buffer[8];
      std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
      out += buffer;
    } else {
      out += c;
    }
  }
  return out + "\"";
}

std::string Db(double v) {
  if (!std::isfinite(v)) return "inf";
  char buffer[32];
  std::snprintf(buffer, sizeof(buffer), "%.2f", v);
  return buffer;
}

// Colour: measured where both sets have colours (`colour` non-null), else why not.
struct ColourReport {
  const hf::ColourErrors *errors = nullptr;
  // Where ORIGINAL has colours: DECODED's positions with the nearest original colours.
  const hf::ColourErrors *bound = nullptr;
  std::string note;
};

void PrintJson(const std::string &original_path, const std::string &decoded_path, bool raw_points,
               const hf::GeometryErrors &e, const std::string &mesh_note,
               const ColourReport &colour, double seconds) {
  std::printf("{\"original\": %s, \"decoded\": %s, ", JsonString(original_path).c_str(),
              JsonString(decoded_path).c_str());
  std::printf("\"original_points\": %zu, \"decoded_points\": %zu, ", e.original_points,
              e.decoded_points);
  std::printf("\"bbox_diagonal\": %s, ", JsonNumber(e.bbox_diagonal).c_str());
  std::printf("\"rms_decoded_to_original\": %s, \"rms_original_to_decoded\": %s, ",
              JsonNumber(e.rms_decoded_to_original).c_str(),
              JsonNumber(e.rms_original_to_decoded).c_str());
  std::printf("\"mls_sampling\": \"%s\", ", raw_points ? "raw_points" : "surface_samples");
  std::printf("\"e_rms\": %s, \"e_units\": %s, \"psnr\": %s, ", JsonNumber(e.e_rms).c_str(),
              JsonNumber(e.e_units).c_str(), JsonNumber(e.psnr).c_str());
  std::printf("\"mls_failures_decoded\": %zu, \"mls_failures_original\": %zu, ",
              e.mls_failures_decoded, e.mls_failures_original);
  std::printf("\"d1_mse_decoded_to_original\": %s, \"d1_mse_original_to_decoded\": %s, ",
              JsonNumber(e.d1_mse_decoded_to_original).c_str(),
              JsonNumber(e.d1_mse_original_to_decoded).c_str());
  std::printf("\"d1_rms\": %s, \"d1_psnr\": %s, ", JsonNumber(e.d1_rms).c_str(),
              JsonNumber(e.d1_psnr).c_str());
  std::printf("\"d2_mse_decoded_to_original\": %s, \"d2_mse_original_to_decoded\": %s, ",
              JsonNumber(e.d2_mse_decoded_to_original).c_str(),
              JsonNumber(e.d2_mse_original_to_decoded).c_str());
  std::printf("\"d2_rms\": %s, \"d2_psnr\": %s, ", JsonNumber(e.d2_rms).c_str(),
              JsonNumber(e.d2_psnr).c_str());
  std::printf("\"hausdorff_decoded_to_original\": %s, \"hausdorff_original_to_decoded\": %s, ",
              JsonNumber(e.hausdorff_decoded_to_original).c_str(),
              JsonNumber(e.hausdorff_original_to_decoded).c_str());
  std::printf("\"hausdorff\": %s, ", JsonNumber(e.hausdorff).c_str());
  std::printf("\"has_mesh\": %s, ", e.has_mesh ? "true" : "false");
  if (e.has_mesh) {
    std::printf("\"mesh_faces\": %zu, \"mesh_faces_skipped\": %zu, ", e.mesh_faces,
                e.mesh_faces_skipped);
    std::printf("\"e_mesh_rms\": %s, \"e_mesh_max\": %s, \"e_mesh_reverse\": %s, \"e_mesh_sym\": %s, ",
                JsonNumber(e.e_mesh_rms).c_str(), JsonNumber(e.e_mesh_max).c_str(),
                JsonNumber(e.e_mesh_reverse).c_str(), JsonNumber(e.e_mesh_sym).c_str());
    std::printf("\"e_mesh_reverse_units\": %s, ", JsonNumber(e.e_mesh_reverse_units).c_str());
    std::printf("\"e_mesh_rms_units\": %s, \"e_mesh_max_units\": %s, \"e_mesh_sym_units\": %s, ",
                JsonNumber(e.e_mesh_rms_units).c_str(), JsonNumber(e.e_mesh_max_units).c_str(),
                JsonNumber(e.e_mesh_sym_units).c_str());
    std::printf("\"e_mesh_rms_psnr\": %s, \"e_mesh_sym_psnr\": %s, ",
                JsonNumber(e.e_mesh_rms_psnr).c_str(), JsonNumber(e.e_mesh_sym_psnr).c_str());
    std::printf("\"e_mesh_border_points\": %zu, \"e_mesh_border_fraction\": %s, ",
                e.e_mesh_border_points, JsonNumber(e.e_mesh_border_fraction).c_str());
  } else {
    std::printf("\"mesh_note\": %s, ", JsonString(mesh_note).c_str());
  }
  std::printf("\"has_color\": %s, ", colour.errors ? "true" : "false");
  if (colour.errors) {
    const hf::ColourErrors &c = *colour.errors;
    const char *names[3] = {"y", "cb", "cr"};
    for (int k = 0; k < 3; ++k) {
      std::printf("\"color_mse_%s_decoded_to_original\": %s, \"color_mse_%s_original_to_decoded\": %s, ",
                  names[k], JsonNumber(c.mse_decoded_to_original[k]).c_str(), names[k],
                  JsonNumber(c.mse_original_to_decoded[k]).c_str());
      std::printf("\"color_psnr_%s\": %s, ", names[k], JsonNumber(c.psnr[k]).c_str());
    }
  } else {
    std::printf("\"color_note\": %s, ", JsonString(colour.note).c_str());
  }
  if (colour.bound) {
    const char *names[3] = {"y", "cb", "cr"};
    for (int k = 0; k < 3; ++k)
      std::printf("\"color_bound_psnr_%s\": %s, ", names[k], JsonNumber(colour.bound->psnr[k]).c_str());
  }
  std::printf("\"seconds\": %s}\n", JsonNumber(seconds).c_str());
}

void PrintReport(const std::string &original_path, const std::string &decoded_path, bool raw_points,
                 const hf::GeometryErrors &e, const std::string &mesh_note,
                 const ColourReport &colour, double seconds) {
  const double unit = 1e-4 * e.bbox_diagonal;
  std::printf("original: %s (%zu points)\n", original_path.c_str(), e.original_points);
  std::printf("decoded:  %s (%zu points)\n", decoded_path.c_str(), e.decoded_points);
  std::printf("d_B (bbox diagonal of the original): %.9g; errors in units of 1e-4 d_B\n",
              e.bbox_diagonal);
  std::printf("MLS surface error (Ochotta & Saupe 2004, 2.1; samples: %s):\n",
              raw_points ? "raw points" : "points projected onto their own MLS surface");
  std::printf("  d(decoded -> MLS of original):  %.6e  (%.4f units)\n", e.rms_decoded_to_original,
              e.rms_decoded_to_original / unit);
  std::printf("  d(original -> MLS of decoded):  %.6e  (%.4f units)\n", e.rms_original_to_decoded,
              e.rms_original_to_decoded / unit);
  std::printf("  E_rms:                          %.6e  (%.4f units)  PSNR %s dB\n", e.e_rms,
              e.e_units, Db(e.psnr).c_str());
  if (e.mls_failures_decoded + e.mls_failures_original > 0) {
    std::printf("  failed projections (counted point-to-point): %zu decoded, %zu original\n",
                e.mls_failures_decoded, e.mls_failures_original);
  }
  std::printf("MPEG (symmetric = max of both directions, peak d_B, 20 log10(d_B/rms)):\n");
  std::printf("  D1 point-to-point  rms %.6e  (%.4f units)  PSNR %s dB\n", e.d1_rms,
              e.d1_rms / unit, Db(e.d1_psnr).c_str());
  std::printf("  D2 point-to-plane  rms %.6e  (%.4f units)  PSNR %s dB\n", e.d2_rms,
              e.d2_rms / unit, Db(e.d2_psnr).c_str());
  std::printf(
      "  Hausdorff          %.6e  (%.4f units; decoded->original %.6e, "
      "original->decoded %.6e)\n",
      e.hausdorff, e.hausdorff / unit, e.hausdorff_decoded_to_original,
      e.hausdorff_original_to_decoded);
  if (e.has_mesh) {
    std::printf("Exact mesh error (decoded points to the original's %zu triangles", e.mesh_faces);
    if (e.mesh_faces_skipped > 0) std::printf("; %zu degenerate skipped", e.mesh_faces_skipped);
    std::printf("):\n");
    std::printf("  e_mesh rms:                     %.6e  (%.4f units)  PSNR %s dB\n", e.e_mesh_rms,
                e.e_mesh_rms_units, Db(e.e_mesh_rms_psnr).c_str());
    std::printf("  e_mesh max:                     %.6e  (%.4f units)\n", e.e_mesh_max,
                e.e_mesh_max_units);
    std::printf("  beyond open borders: %zu decoded points (%.2f%%), %.1f%% of the squared e_mesh\n",
                e.e_mesh_border_points,
                100.0 * static_cast<double>(e.e_mesh_border_points) /
                    static_cast<double>(e.decoded_points),
                100.0 * e.e_mesh_border_fraction);
    std::printf("  reverse (original vertices -> MLS of decoded):\n");
    std::printf("                                  %.6e  (%.4f units)\n", e.e_mesh_reverse,
                e.e_mesh_reverse_units);
    std::printf("  e_mesh_sym = max(e_mesh rms, reverse):\n");
    std::printf("                                  %.6e  (%.4f units)  PSNR %s dB\n", e.e_mesh_sym,
                e.e_mesh_sym_units, Db(e.e_mesh_sym_psnr).c_str());
  } else if (!mesh_note.empty()) {
    std::printf("note: %s\n", mesh_note.c_str());
  }
  if (colour.errors) {
    const hf::ColourErrors &c = *colour.errors;
    std::printf("Colour (BT.709 Y'CbCr of the nearest point both ways; the worse, 10 log10(255^2/mse)):\n");
    const char *names[3] = {"Y ", "Cb", "Cr"};
    for (int k = 0; k < 3; ++k)
      std::printf("  %s PSNR %s dB  (mse decoded->original %.4g, original->decoded %.4g)\n",
                  names[k], Db(c.psnr[k]).c_str(), c.mse_decoded_to_original[k],
                  c.mse_original_to_decoded[k]);
  } else {
    std::printf("note: %s\n", colour.note.c_str());
  }
  if (colour.bound)
    std::printf("Exact-colour bound (DECODED's points with the nearest original colours): "
                "Y %s, Cb %s, Cr %s dB\n",
                Db(colour.bound->psnr[0]).c_str(), Db(colour.bound->psnr[1]).c_str(),
                Db(colour.bound->psnr[2]).c_str());
  std::printf("time: %.3f s\n", seconds);
}

}  // namespace

int main(int argc, char **argv) {
  bool json = false;
  bool raw_points = false;
  int threads = 0;
  std::string paths[2];
  int path_count = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "-json") {
      json = true;
    } else if (arg == "-raw_points") {
      raw_points = true;
    } else if (arg == "-threads") {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "Error: -threads needs a value\n");
        return 1;
      }
      char *end = nullptr;
      const long value = std::strtol(argv[++i], &end, 10);
      if (end == argv[i] || *end != '\0' || value < 1 || value > 1024) {
        std::fprintf(stderr, "Error: -threads must be an integer in [1, 1024], got '%s'\n",
                     argv[i]);
        return 1;
      }
      threads = static_cast<int>(value);
    } else if (arg == "-h" || arg == "--help" || arg == "-help") {
      PrintUsage();
      return 0;
    } else if (!arg.empty() && arg[0] == '-' && arg.size() > 1) {
      std::fprintf(stderr, "Error: unknown option '%s'\n", arg.c_str());
      PrintUsage();
      return 1;
    } else {
      if (path_count == 2) {
        std::fprintf(stderr, "Error: more than two input files given\n");
        PrintUsage();
        return 1;
      }
      paths[path_count++] = arg;
    }
  }
  if (path_count != 2) {
    std::fprintf(stderr, "Error: need ORIGINAL and DECODED\n");
    PrintUsage();
    return 1;
  }

  const auto start = std::chrono::steady_clock::now();
  LoadedSet original, decoded;
  std::string error;
  if (!LoadPointSet(paths[0], &original, &error) || !LoadPointSet(paths[1], &decoded, &error)) {
    std::fprintf(stderr, "Error: %s\n", error.c_str());
    return 1;
  }
  hf::TriangleMesh mesh;
  std::string mesh_note;
  if (!LoadMesh(paths[0], &mesh, &mesh_note, &error)) {
    std::fprintf(stderr, "Error: %s\n", error.c_str());
    return 1;
  }
  hf::MetricsOptions options;
  options.threads = threads;
  if (!mesh.faces.empty()) options.original_mesh = &mesh;
  if (raw_points) options.mls_sampling = hf::MlsSampling::kRawPoints;
  if (!original.normals.empty()) options.original_normals = &original.normals;
  if (!decoded.normals.empty()) options.decoded_normals = &decoded.normals;
  const hf::StatusOr<hf::GeometryErrors> result =
      hf::ComputeGeometryErrors(original.points, decoded.points, options);
  if (!result.ok()) {
    std::fprintf(stderr, "Error: %s\n", result.status().message().c_str());
    return 1;
  }
  ColourReport colour;
  hf::ColourErrors colour_errors;
  if (!original.colours.empty() && !decoded.colours.empty()) {
    const hf::StatusOr<hf::ColourErrors> c = hf::ComputeColourErrors(
        original.points, original.colours, decoded.points, decoded.colours, threads);
    if (!c.ok()) {
      std::fprintf(stderr, "Error: %s\n", c.status().message().c_str());
      return 1;
    }
    colour_errors = c.value();
    colour.errors = &colour_errors;
  } else {
    colour.note = original.colours.empty() && decoded.colours.empty()
                      ? "neither set has colours: no colour PSNR"
                  : original.colours.empty() ? "ORIGINAL has no colours: no colour PSNR"
                                             : "DECODED has no colours: no colour PSNR";
  }
  hf::ColourErrors bound_errors;
  if (!original.colours.empty()) {
    const hf::StatusOr<hf::ColourErrors> b =
        hf::ComputeExactColourBound(original.points, original.colours, decoded.points, threads);
    if (!b.ok()) {
      std::fprintf(stderr, "Error: %s\n", b.status().message().c_str());
      return 1;
    }
    bound_errors = b.value();
    colour.bound = &bound_errors;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!result.value().has_mesh && mesh_note.empty() && !mesh.faces.empty()) {
    mesh_note = "ORIGINAL has only degenerate faces: no exact mesh error (e_mesh)";
  }
  if (json) {
    PrintJson(paths[0], paths[1], raw_points, result.value(), mesh_note, colour, seconds);
  } else {
    PrintReport(paths[0], paths[1], raw_points, result.value(), mesh_note, colour, seconds);
  }
  return 0;
}

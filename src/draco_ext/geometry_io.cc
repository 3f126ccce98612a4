#include "draco_ext/geometry_io.h"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>
#include <vector>

#include "draco/core/options.h"
#include "draco/io/file_utils.h"
#include "draco/io/mesh_io.h"
#include "draco/io/obj_encoder.h"
#include "draco/io/ply_encoder.h"
#include "draco/io/point_cloud_io.h"
#include "draco/io/stl_encoder.h"
#include "draco/mesh/mesh.h"
#include "draco_ext/decode.h"
#include "draco_ext/las_reader.h"

namespace hfdraco {
namespace {

draco::Status IoError(const std::string &message) {
  return draco::Status(draco::Status::IO_ERROR, message);
}

std::string Quoted(const std::string &path) { return "'" + path + "'"; }

// A readable, non-empty regular file, or an error that says which of these it is not.
draco::Status CheckInputFile(const std::string &path) {
  namespace fs = std::filesystem;
  if (path.empty()) return IoError("no input file given");
  std::error_code error;
  const fs::file_status file_status = fs::status(path, error);
  if (error || !fs::exists(file_status)) {
    return IoError("cannot open input file " + Quoted(path) + ": no such file");
  }
  if (!fs::is_regular_file(file_status)) {
    return IoError("input " + Quoted(path) + " is not a regular file");
  }
  const uintmax_t size = fs::file_size(path, error);
  if (error) return IoError("cannot read input file " + Quoted(path) + ": " + error.message());
  if (size == 0) return IoError("input file " + Quoted(path) + " is empty (0 bytes)");
  if (!std::ifstream(path, std::ios::binary)) {
    return IoError("cannot open input file " + Quoted(path) + " for reading");
  }
  return draco::OkStatus();
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeDracoFile(const std::string &path) {
  DRACO_ASSIGN_OR_RETURN(std::vector<char> bytes, ReadInputFileBytes(path));
  draco::DecoderBuffer buffer;
  buffer.Init(bytes.data(), bytes.size());
  auto decoded = DecodeGeometry(&buffer);
  if (!decoded.ok()) {
    return draco::Status(decoded.status().code(),
                         Quoted(path) + ": " + decoded.status().error_msg_string());
  }
  return std::move(decoded).value();
}

bool StartsWithDracoMagic(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  char magic[5] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == sizeof(magic) && std::memcmp(magic, "DRACO", sizeof(magic)) == 0;
}

// Whether the PLY header declares an "element face". Draco 1.5.5's mesh reader refuses a PLY
// without one ("face_element is null"), so such files are read as point clouds.
bool PlyDeclaresFaces(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  for (int lines = 0; lines < 10000 && std::getline(in, line); ++lines) {
    std::istringstream words(line);
    std::string keyword, name;
    words >> keyword >> name;
    if (keyword == "end_header") return false;
    if (keyword == "element" && name == "face") return true;
  }
  return false;
}

std::string FormatCoordinates(const double *values, int count) {
  std::ostringstream out;
  out << "(";
  for (int i = 0; i < count; ++i) out << (i ? ", " : "") << values[i];
  out << ")";
  return out.str();
}

}  // namespace

draco::StatusOr<std::vector<char>> ReadInputFileBytes(const std::string &path) {
  DRACO_RETURN_IF_ERROR(CheckInputFile(path));
  std::vector<char> bytes;
  if (!draco::ReadFileToBuffer(path, &bytes)) {
    return IoError("cannot read input file " + Quoted(path));
  }
  if (bytes.empty()) return IoError("input file " + Quoted(path) + " is empty (0 bytes)");
  return bytes;
}

std::string LowerCaseExtension(const std::string &path) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string extension = path.substr(dot + 1);
  for (char &c : extension) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return extension;
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> ReadGeometryFile(
    const std::string &path, const GeometryReadOptions &options) {
  DRACO_RETURN_IF_ERROR(CheckInputFile(path));

  const std::string extension = LowerCaseExtension(path);
  if (extension == "drc") return DecodeDracoFile(path);
  // LAS (and LAZ, which the LAS reader refuses with a message) by extension or signature.
  if (extension == "las" || extension == "laz" || FileHasLasSignature(path)) {
    LasReadInfo info;
    DRACO_ASSIGN_OR_RETURN(std::unique_ptr<draco::PointCloud> cloud, ReadLasFile(path, &info));
    if (options.notes != nullptr) {
      options.notes->insert(options.notes->end(), info.notes.begin(), info.notes.end());
    }
    return cloud;
  }

  const bool draco_reader_format = extension == "ply" || extension == "obj" || extension == "stl" ||
                                   extension == "gltf" || extension == "glb";
  if (!draco_reader_format) {
    if (StartsWithDracoMagic(path)) return DecodeDracoFile(path);
    return draco::Status(draco::Status::UNSUPPORTED_FEATURE,
                         "unsupported input format " + Quoted(path) +
                             " (expected .ply, .obj, .stl, .gltf, .glb, .las or .drc)");
  }

  // Draco's readers, called as draco_encoder calls them.
  const bool point_cloud_reader =
      (options.as_point_cloud && (extension == "ply" || extension == "obj")) ||
      (extension == "ply" && !PlyDeclaresFaces(path));
  if (point_cloud_reader) {
    auto read = draco::ReadPointCloudFromFile(path);
    if (!read.ok()) {
      return draco::Status(read.status().code(), "failed to read point cloud " + Quoted(path) +
                                                     ": " + read.status().error_msg_string());
    }
    if (read.value() == nullptr) return IoError("failed to read point cloud " + Quoted(path));
    return std::move(read).value();
  }
  draco::Options load_options;
  load_options.SetBool("use_metadata", options.use_metadata);
  load_options.SetBool("preserve_polygons", options.preserve_polygons);
  auto read = draco::ReadMeshFromFile(path, load_options);
  if (!read.ok()) {
    return draco::Status(read.status().code(), "failed to read mesh " + Quoted(path) + ": " +
                                                   read.status().error_msg_string());
  }
  if (read.value() == nullptr) return IoError("failed to read mesh " + Quoted(path));
  std::unique_ptr<draco::PointCloud> geometry = std::move(read).value();
  return geometry;
}

draco::Status PrepareOutputPath(const std::string &path) {
  namespace fs = std::filesystem;
  if (path.empty()) return IoError("no output file given");
  std::error_code error;
  if (fs::is_directory(fs::status(path, error))) {
    return IoError("output " + Quoted(path) + " is a directory");
  }
  const fs::path parent = fs::path(path).parent_path();
  if (parent.empty()) return draco::OkStatus();
  const fs::file_status parent_status = fs::status(parent, error);
  if (fs::exists(parent_status)) {
    if (!fs::is_directory(parent_status)) {
      return IoError("cannot write " + Quoted(path) + ": " + Quoted(parent.string()) +
                     " is not a directory");
    }
    return draco::OkStatus();
  }
  // Draco's writers create missing directories; do it here with error codes, because theirs
  // throw std::filesystem_error (and abort the program) when that fails.
  fs::create_directories(parent, error);
  if (error) {
    return IoError("cannot create the output directory " + Quoted(parent.string()) + ": " +
                   error.message());
  }
  return draco::OkStatus();
}

draco::Status WriteBytesToFile(const std::string &path, const char *data, size_t size) {
  DRACO_RETURN_IF_ERROR(PrepareOutputPath(path));
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) return IoError("cannot open " + Quoted(path) + " for writing");
  out.write(data, static_cast<std::streamsize>(size));
  out.close();
  if (!out) return IoError("failed to write " + Quoted(path));
  return draco::OkStatus();
}

draco::Status WriteGeometryFile(const draco::PointCloud &geometry, const std::string &path) {
  const std::string extension = LowerCaseExtension(path);
  const draco::Mesh *mesh = AsMesh(&geometry);
  if (extension != "ply" && extension != "obj" && extension != "stl") {
    return draco::Status(
        draco::Status::INVALID_PARAMETER,
        "unsupported output extension " + Quoted(path) + " (use .ply, .obj or, for meshes, .stl)");
  }
  if (extension == "stl" && mesh == nullptr) {
    return draco::Status(draco::Status::INVALID_PARAMETER,
                         "cannot store a point cloud as STL (" + Quoted(path) + ")");
  }
  DRACO_RETURN_IF_ERROR(PrepareOutputPath(path));
  // Draco's writers may throw std::filesystem_error; no exception may leave this library.
  try {
    bool written = false;
    if (extension == "ply") {
      draco::PlyEncoder encoder;
      written = mesh ? encoder.EncodeToFile(*mesh, path) : encoder.EncodeToFile(geometry, path);
    } else if (extension == "obj") {
      draco::ObjEncoder encoder;
      written = mesh ? encoder.EncodeToFile(*mesh, path) : encoder.EncodeToFile(geometry, path);
    } else {
      draco::StlEncoder encoder;
      written = encoder.EncodeToFile(*mesh, path).ok();
    }
    if (!written) return IoError("failed to write " + Quoted(path));
  } catch (const std::exception &exception) {
    return IoError("failed to write " + Quoted(path) + ": " + exception.what());
  }
  return draco::OkStatus();
}

draco::Status ValidateInputGeometry(const draco::PointCloud &geometry) {
  if (geometry.num_points() == 0) {
    return draco::Status(draco::Status::INVALID_PARAMETER, "the input has no points");
  }
  const draco::PointAttribute *positions =
      geometry.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (positions == nullptr) {
    return draco::Status(draco::Status::INVALID_PARAMETER, "the input has no position attribute");
  }
  const draco::DataType type = positions->data_type();
  if (type != draco::DT_FLOAT32 && type != draco::DT_FLOAT64) {
    return draco::OkStatus();  // integer coordinates are always finite
  }
  const int components = positions->num_components();
  if (components < 1 || components > 4) {
    return draco::Status(draco::Status::INVALID_PARAMETER, "the position attribute has " +
                                                               std::to_string(components) +
                                                               " components (expected 1 to 4)");
  }
  double values[4];
  for (draco::PointIndex i(0); i < geometry.num_points(); ++i) {
    if (!positions->ConvertValue<double>(positions->mapped_index(i),
                                         static_cast<int8_t>(components), values)) {
      return draco::Status(draco::Status::INVALID_PARAMETER,
                           "cannot read the position of point " + std::to_string(i.value()));
    }
    for (int c = 0; c < components; ++c) {
      if (!std::isfinite(values[c])) {
        return draco::Status(draco::Status::INVALID_PARAMETER,
                             "point " + std::to_string(i.value()) +
                                 " has a non-finite coordinate " +
                                 FormatCoordinates(values, components) +
                                 ": NaN and infinite positions cannot be encoded");
      }
    }
  }
  return draco::OkStatus();
}

}  // namespace hfdraco

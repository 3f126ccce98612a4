// Reading and writing geometry files the way draco_encoder / draco_decoder do, plus the input
// checks every encoder of the project applies.
#ifndef DRACO_EXT_GEOMETRY_IO_H_
#define DRACO_EXT_GEOMETRY_IO_H_

#include <memory>
#include <string>
#include <vector>

#include "draco/core/status.h"
#include "draco/core/status_or.h"
#include "draco/point_cloud/point_cloud.h"

namespace hfdraco {

struct GeometryReadOptions {
  // -point_cloud: read with draco::ReadPointCloudFromFile (faces are not read) instead of
  // draco::ReadMeshFromFile. Formats the point-cloud reader lacks (.stl, .gltf, .glb) are still
  // read as meshes; StockEncodeOptions::encode_as_point_cloud then ignores their faces.
  bool as_point_cloud = false;
  bool use_metadata = false;       // --metadata (OBJ)
  bool preserve_polygons = false;  // -preserve_polygons (OBJ)
  // LAS input (las_reader.h): if set, receives what was read and skipped and the origin that
  // was subtracted from the positions, one line each, for the tools' reports.
  std::vector<std::string> *notes = nullptr;
};

// Reads .ply/.obj/.stl/.gltf/.glb through Draco's readers, .drc (or any file starting with
// "DRACO") through DecodeGeometry, and .las (or any file starting with "LASF") with
// ReadLasFile (las_reader.h: re-centred positions, colours, intensity, classification; LAZ is
// refused). A PLY file without a face element is read with the
// point-cloud reader even without as_point_cloud: Draco 1.5.5's mesh reader (and so
// draco_encoder without -point_cloud) refuses it with "face_element is null". Meshes come back as
// draco::Mesh (see AsMesh in decode.h). A missing, unreadable or empty file, or an unknown format,
// is an error naming the path.
draco::StatusOr<std::unique_ptr<draco::PointCloud>> ReadGeometryFile(
    const std::string &path, const GeometryReadOptions &options = GeometryReadOptions());

// Writes .ply or .obj (and .stl for meshes) with Draco's writers, exactly as draco_decoder
// does: a draco::Mesh is written with its faces, a point cloud as points.
draco::Status WriteGeometryFile(const draco::PointCloud &geometry, const std::string &path);

// Checks that `path` can be written: creates missing parent directories as Draco's writers do,
// and refuses a directory or a parent that is not a directory, with a message.
draco::Status PrepareOutputPath(const std::string &path);
// Writes `size` bytes to `path` (after PrepareOutputPath).
draco::Status WriteBytesToFile(const std::string &path, const char *data, size_t size);

// Rejects what no encoder should be given: no points, no position attribute, or a NaN or
// infinite position coordinate (the message names the first such point).
draco::Status ValidateInputGeometry(const draco::PointCloud &geometry);

// The bytes of a readable, non-empty file; a missing, unreadable or empty file is an error
// naming the path.
draco::StatusOr<std::vector<char>> ReadInputFileBytes(const std::string &path);

// Lower-case extension without the dot ("" if none): "a/B.PLY" -> "ply".
std::string LowerCaseExtension(const std::string &path);

}  // namespace hfdraco

#endif  // DRACO_EXT_GEOMETRY_IO_H_

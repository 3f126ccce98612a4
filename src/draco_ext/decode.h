// The single decode entry point of hfdraco: reads the Draco header and sends the buffer to the
// height-field decoder or to stock draco::Decoder.
#ifndef DRACO_EXT_DECODE_H_
#define DRACO_EXT_DECODE_H_

#include <cstdint>
#include <memory>
#include <string>

#include "draco/compression/config/compression_shared.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/status_or.h"
#include "draco/mesh/mesh.h"
#include "draco/point_cloud/point_cloud.h"

namespace hfdraco {

// What the 11-byte Draco header of a buffer says.
struct DracoHeaderInfo {
  uint8_t version_major = 0;
  uint8_t version_minor = 0;
  draco::EncodedGeometryType geometry_type = draco::INVALID_GEOMETRY_TYPE;
  uint8_t encoder_method = 0;  // raw method byte
  uint16_t flags = 0;

  bool is_mesh() const { return geometry_type == draco::TRIANGULAR_MESH; }
  bool is_height_field() const;
  // "kd_tree", "sequential", "edgebreaker", "mesh_sequential", "heightfield" or "unknown(<n>)".
  std::string MethodName() const;
};

// Parses the header of `buffer` without consuming it. Empty, non-Draco and truncated headers
// are errors with a message that says which.
draco::StatusOr<DracoHeaderInfo> ReadDracoHeader(const draco::DecoderBuffer &buffer);

// Decodes a whole .drc buffer. Point clouds whose method byte is kHeightFieldEncodingMethod go
// to DecodeHeightFieldPointCloud; every other file goes to draco::Decoder. Mesh files come back
// as a draco::Mesh (use AsMesh to tell). Errors name the stage that failed.
draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeGeometry(draco::DecoderBuffer *buffer);
// The same, with the height-field method's per-patch work on up to `threads` threads (<= 0:
// all cores); the result does not depend on the count.
draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeGeometry(draco::DecoderBuffer *buffer,
                                                                   int threads);

// The mesh behind `geometry`, or nullptr if it is a plain point cloud.
const draco::Mesh *AsMesh(const draco::PointCloud *geometry);
draco::Mesh *AsMesh(draco::PointCloud *geometry);

}  // namespace hfdraco

#endif  // DRACO_EXT_DECODE_H_

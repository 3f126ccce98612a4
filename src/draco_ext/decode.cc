#include "draco_ext/decode.h"

#include <algorithm>
#include <cstring>
#include <new>
#include <stdexcept>
#include <utility>

#include "draco/compression/decode.h"
#include "draco/compression/point_cloud/point_cloud_decoder.h"
#include "draco_ext/heightfield_decoder.h"
#include "draco_ext/method_ids.h"

namespace hfdraco {
namespace {

// "DRACO", major, minor, encoder type, method (1 byte each), flags (2 bytes).
constexpr int64_t kDracoHeaderSize = 11;

draco::Status DecodeError(const draco::Status &status, const char *what) {
  return draco::Status(status.code(), std::string(what) + ": " + status.error_msg_string());
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeGeometryUnguarded(
    draco::DecoderBuffer *buffer, int threads);

}  // namespace

bool DracoHeaderInfo::is_height_field() const {
  return geometry_type == draco::POINT_CLOUD && encoder_method == kHeightFieldEncodingMethod;
}

std::string DracoHeaderInfo::MethodName() const {
  if (is_height_field()) return "heightfield";
  if (geometry_type == draco::POINT_CLOUD) {
    if (encoder_method == draco::POINT_CLOUD_SEQUENTIAL_ENCODING) return "sequential";
    if (encoder_method == draco::POINT_CLOUD_KD_TREE_ENCODING) return "kd_tree";
  } else if (geometry_type == draco::TRIANGULAR_MESH) {
    if (encoder_method == draco::MESH_SEQUENTIAL_ENCODING) return "mesh_sequential";
    if (encoder_method == draco::MESH_EDGEBREAKER_ENCODING) return "edgebreaker";
  }
  return "unknown(" + std::to_string(encoder_method) + ")";
}

draco::StatusOr<DracoHeaderInfo> ReadDracoHeader(const draco::DecoderBuffer &buffer) {
  const int64_t size = buffer.remaining_size();
  if (size <= 0) {
    return draco::Status(draco::Status::IO_ERROR, "empty input: 0 bytes, not a Draco file");
  }
  // Draco's own message for a short non-Draco file is "Failed to parse Draco header."; check the
  // magic first so that such a file is called what it is.
  const size_t magic_bytes = static_cast<size_t>(std::min<int64_t>(size, 5));
  if (std::memcmp(buffer.data_head(), "DRACO", magic_bytes) != 0) {
    return draco::Status(draco::Status::DRACO_ERROR,
                         "not a Draco file (it does not start with \"DRACO\")");
  }
  if (size < kDracoHeaderSize) {
    return draco::Status(draco::Status::IO_ERROR, "truncated Draco file: " + std::to_string(size) +
                                                      " bytes, shorter than the 11-byte header");
  }
  draco::DecoderBuffer copy = buffer;
  draco::DracoHeader header;
  const draco::Status status = draco::PointCloudDecoder::DecodeHeader(&copy, &header);
  if (!status.ok()) return DecodeError(status, "invalid Draco header");

  DracoHeaderInfo info;
  info.version_major = header.version_major;
  info.version_minor = header.version_minor;
  info.encoder_method = header.encoder_method;
  info.flags = header.flags;
  switch (header.encoder_type) {
    case draco::POINT_CLOUD:
      info.geometry_type = draco::POINT_CLOUD;
      break;
    case draco::TRIANGULAR_MESH:
      info.geometry_type = draco::TRIANGULAR_MESH;
      break;
    default:
      return draco::Status(draco::Status::UNSUPPORTED_FEATURE,
                           "unsupported Draco geometry type " +
                               std::to_string(header.encoder_type) +
                               " (expected 0 = point cloud or 1 = triangular mesh)");
  }
  return info;
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeGeometry(draco::DecoderBuffer *buffer) {
  return DecodeGeometry(buffer, 0);
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeGeometry(draco::DecoderBuffer *buffer,
                                                                   int threads) {
  // Draco's decoders size their arrays from counts in the file before reading the data those
  // counts describe (e.g. PointAttribute::Reset(num_points) of the sequential point-cloud
  // decoder), so a few crafted bytes can ask for more memory than exists. The allocation
  // then throws; report it instead of terminating the process.
  try {
    return DecodeGeometryUnguarded(buffer, threads);
  } catch (const std::bad_alloc &) {
    return draco::Status(draco::Status::DRACO_ERROR,
                         "out of memory while decoding: the file declares more data than can be "
                         "allocated (corrupt or crafted file?)");
  } catch (const std::length_error &) {
    return draco::Status(draco::Status::DRACO_ERROR,
                         "the file declares an array too large to allocate (corrupt or crafted "
                         "file?)");
  }
}

namespace {

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeGeometryUnguarded(
    draco::DecoderBuffer *buffer, int threads) {
  if (buffer == nullptr) {
    return draco::Status(draco::Status::INVALID_PARAMETER, "DecodeGeometry: null buffer");
  }
  DRACO_ASSIGN_OR_RETURN(const DracoHeaderInfo header, ReadDracoHeader(*buffer));

  if (header.is_height_field()) {
    auto decoded = DecodeHeightFieldPointCloud(buffer, threads);
    if (!decoded.ok()) return DecodeError(decoded.status(), "height-field decode failed");
    if (decoded.value() == nullptr) {
      return draco::Status(draco::Status::DRACO_ERROR, "height-field decoder returned nothing");
    }
    return std::move(decoded).value();
  }

  draco::Decoder decoder;
  if (header.is_mesh()) {
    auto decoded = decoder.DecodeMeshFromBuffer(buffer);
    if (!decoded.ok()) {
      return DecodeError(decoded.status(), "Draco mesh decode failed (truncated or corrupt file?)");
    }
    std::unique_ptr<draco::PointCloud> geometry = std::move(decoded).value();
    if (geometry == nullptr) {
      return draco::Status(draco::Status::DRACO_ERROR, "Draco mesh decoder returned nothing");
    }
    return geometry;
  }
  auto decoded = decoder.DecodePointCloudFromBuffer(buffer);
  if (!decoded.ok()) {
    return DecodeError(decoded.status(),
                       "Draco point-cloud decode failed (truncated or corrupt file?)");
  }
  if (decoded.value() == nullptr) {
    return draco::Status(draco::Status::DRACO_ERROR, "Draco point-cloud decoder returned nothing");
  }
  return std::move(decoded).value();
}

}  // namespace

const draco::Mesh *AsMesh(const draco::PointCloud *geometry) {
  return dynamic_cast<const draco::Mesh *>(geometry);
}

draco::Mesh *AsMesh(draco::PointCloud *geometry) { return dynamic_cast<draco::Mesh *>(geometry); }

}  // namespace hfdraco

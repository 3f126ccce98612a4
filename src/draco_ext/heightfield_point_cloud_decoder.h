// draco::PointCloudDecoder of the height-field method: parses the geometry section (frames and
// masks, which fix the point count), creates the attribute decoders named by their type bytes,
// and keeps the first error with its message (Draco's hooks only return bool).
#ifndef DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_DECODER_H_
#define DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_DECODER_H_

#include <cstdint>

#include "draco/compression/point_cloud/point_cloud_decoder.h"
#include "hfcore/decoder.h"

namespace hfdraco {

// Cap on the bytes per point (sum of byte strides) of the attributes other than POSITION that a
// height-field file may declare (docs/bitstream.md, "Limits").
constexpr int64_t kMaxOtherAttributeBytesPerPoint = 256;

class HeightFieldPointCloudDecoder : public draco::PointCloudDecoder {
 public:
  hf::GeometrySection *geometry() { return &geometry_; }
  // The point layer's points, decoded with the geometry: they follow the patches' points.
  const hf::PointList &layer_points() const { return layer_points_; }
  // The first error met while decoding (OK if none was recorded).
  const draco::Status &error() const { return error_; }
  bool Fail(const draco::Status &status);
  // Counts the bytes per point of an attribute besides POSITION against
  // kMaxOtherAttributeBytesPerPoint (false, with the error recorded, beyond it).
  bool AddOtherAttributeBytes(int64_t bytes_per_point);
  // Threads for the per-patch work (<= 0: all cores); the result does not depend on it.
  void set_threads(int threads) { threads_ = threads; }
  int threads() const { return threads_; }

 protected:
  bool DecodeGeometryData() override;
  bool CreateAttributesDecoder(int32_t att_decoder_id) override;

 private:
  hf::GeometrySection geometry_;
  hf::PointList layer_points_;
  draco::Status error_;
  int64_t other_attribute_bytes_ = 0;
  int threads_ = 0;
};

}  // namespace hfdraco

#endif  // DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_DECODER_H_

// draco::PointCloudDecoder of the height-field method: parses the geometry section (frames and
// masks, which fix the point count), creates the attribute decoders named by their type bytes,
// and keeps the first error with its message (Draco's hooks only return bool).
#ifndef DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_DECODER_H_
#define DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_DECODER_H_

#include <cstdint>
#include <functional>
#include <utility>
#include <vector>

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
  // The colour decoder's failures, kept apart: it may run on a thread of its own (below).
  bool FailColour(const draco::Status &status);
  // Counts the bytes per point of an attribute besides POSITION against
  // kMaxOtherAttributeBytesPerPoint (false, with the error recorded, beyond it).
  bool AddOtherAttributeBytes(int64_t bytes_per_point);
  // Set by the position decoder once the heights are decoded (derived normals need them).
  void set_positions_decoded() { positions_decoded_ = true; }
  bool positions_decoded() const { return positions_decoded_; }
  // Threads for the per-patch work (<= 0: all cores); the result does not depend on it.
  void set_threads(int threads) { threads_ = threads; }
  int threads() const { return threads_; }
  // Work for the colour decoder to run as one more task beside its streams (the positions, in
  // DecodeAllAttributes), handed over once; empty when there is none. Whoever takes it runs it
  // exactly once.
  std::function<void()> TakeBesideColour() { return std::exchange(beside_colour_, nullptr); }

 protected:
  bool DecodeGeometryData() override;
  bool CreateAttributesDecoder(int32_t att_decoder_id) override;
  // With two or more threads, the colour section (which follows the position section, whose
  // header gives its length) is decoded while the positions decode: the position stream and
  // the three colour streams need only the geometry section, and run as four tasks on the
  // colour decoder's threads. The same cloud, and the same first error (the positions'), as
  // one after the other.
  bool DecodeAllAttributes() override;

 private:
  hf::GeometrySection geometry_;
  hf::PointList layer_points_;
  draco::Status error_;
  draco::Status colour_error_;
  // The attribute decoders made by CreateAttributesDecoder (owned by the base class), in file
  // order, and which of them decode the positions and the colours (-1: none).
  std::vector<draco::AttributesDecoderInterface *> decoders_;
  int position_decoder_ = -1, colour_decoder_ = -1;
  bool positions_decoded_ = false;
  int64_t other_attribute_bytes_ = 0;
  int threads_ = 0;
  std::function<void()> beside_colour_;
};

}  // namespace hfdraco

#endif  // DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_DECODER_H_

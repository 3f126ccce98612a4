// draco::PointCloudEncoder of the height-field method. The point cloud it is given is the
// DECODED one (resampled positions as the decoder will reconstruct them, other attributes
// mapped onto those points); the geometry and position sections come from hfcore's encoder.
//
// Layout after the Draco header (docs/bitstream.md): geometry section; one byte = number of
// attributes encoders; their type bytes; their attribute descriptors; then the attribute data:
// Draco's sequential coders for every other attribute first, then the height-field position
// section and (if colours are coded on the grid) the colour section, so that the embedded
// wavelet data ends the file.
#ifndef DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_ENCODER_H_
#define DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_ENCODER_H_

#include <cstdint>
#include <vector>

#include "draco/compression/point_cloud/point_cloud_encoder.h"

namespace hfdraco {

class HeightFieldPointCloudEncoder : public draco::PointCloudEncoder {
 public:
  // The sections must outlive the encoder. With a colour section, the attribute
  // `colour_attribute_id` (COLOR, DT_UINT8 x 3) is coded by it, after the positions. A
  // `derived_normal_attribute_id` (NORMAL, DT_FLOAT32 x 3) is derived by the decoder.
  HeightFieldPointCloudEncoder(const std::vector<uint8_t> *geometry_section,
                               const std::vector<uint8_t> *position_section,
                               const std::vector<uint8_t> *colour_section = nullptr,
                               int colour_attribute_id = -1, int derived_normal_attribute_id = -1)
      : geometry_section_(geometry_section),
        position_section_(position_section),
        colour_section_(colour_section),
        colour_attribute_id_(colour_attribute_id),
        derived_normal_attribute_id_(derived_normal_attribute_id) {}

  uint8_t GetEncodingMethod() const override;

 protected:
  draco::Status EncodeGeometryData() override;
  bool GenerateAttributesEncoder(int32_t att_id) override;
  bool EncodeAttributesEncoderIdentifier(int32_t att_encoder_id) override;
  void ComputeNumberOfEncodedPoints() override;

 private:
  const std::vector<uint8_t> *geometry_section_;
  const std::vector<uint8_t> *position_section_;
  const std::vector<uint8_t> *colour_section_;
  int colour_attribute_id_;
  int derived_normal_attribute_id_;  // NORMAL derived by the decoder (-1: none)
  std::vector<uint8_t> encoder_types_;  // per attributes encoder, in creation order
};

}  // namespace hfdraco

#endif  // DRACO_EXT_HEIGHTFIELD_POINT_CLOUD_ENCODER_H_

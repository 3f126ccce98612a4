// Attributes encoder of the height-field method for the POSITION attribute: writes the
// position section (per-patch wavelet stream headers and truncated tarp streams) prepared by
// hfcore's encoder. Mirrors heightfield_attributes_decoder.h.
#ifndef DRACO_EXT_HEIGHTFIELD_ATTRIBUTES_ENCODER_H_
#define DRACO_EXT_HEIGHTFIELD_ATTRIBUTES_ENCODER_H_

#include <cstdint>
#include <vector>

#include "draco/compression/attributes/attributes_encoder.h"

namespace hfdraco {

class HeightFieldAttributesEncoder : public draco::AttributesEncoder {
 public:
  // `position_section` must outlive the encoder.
  HeightFieldAttributesEncoder(int position_attribute_id,
                               const std::vector<uint8_t> *position_section);
  uint8_t GetUniqueId() const override;

 protected:
  bool EncodePortableAttributes(draco::EncoderBuffer *out_buffer) override;

 private:
  const std::vector<uint8_t> *position_section_;
};

// The COLOR attribute as the colour section prepared by hf::EncodeColourSection, written after
// the position section. Mirrors HeightFieldColourAttributesDecoder.
class HeightFieldColourAttributesEncoder : public draco::AttributesEncoder {
 public:
  // `colour_section` must outlive the encoder.
  HeightFieldColourAttributesEncoder(int colour_attribute_id,
                                     const std::vector<uint8_t> *colour_section);
  uint8_t GetUniqueId() const override;

 protected:
  bool EncodePortableAttributes(draco::EncoderBuffer *out_buffer) override;

 private:
  const std::vector<uint8_t> *colour_section_;
};

// The NORMAL attribute as normals the decoder derives from the height fields: a descriptor,
// no data. Mirrors DerivedNormalsAttributesDecoder.
class DerivedNormalsAttributesEncoder : public draco::AttributesEncoder {
 public:
  explicit DerivedNormalsAttributesEncoder(int normal_attribute_id)
      : draco::AttributesEncoder(normal_attribute_id) {}
  uint8_t GetUniqueId() const override;

 protected:
  bool EncodePortableAttributes(draco::EncoderBuffer *) override { return true; }
};

}  // namespace hfdraco

#endif  // DRACO_EXT_HEIGHTFIELD_ATTRIBUTES_ENCODER_H_

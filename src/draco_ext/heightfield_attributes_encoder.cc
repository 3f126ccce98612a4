#include "draco_ext/heightfield_attributes_encoder.h"

#include "draco_ext/method_ids.h"

namespace hfdraco {

HeightFieldAttributesEncoder::HeightFieldAttributesEncoder(
    int position_attribute_id, const std::vector<uint8_t> *position_section)
    : draco::AttributesEncoder(position_attribute_id), position_section_(position_section) {}

uint8_t HeightFieldAttributesEncoder::GetUniqueId() const {
  return kHeightFieldAttributesDecoderType;
}

bool HeightFieldAttributesEncoder::EncodePortableAttributes(draco::EncoderBuffer *out_buffer) {
  // The section is self-delimiting (its stream headers give every length), so it is written
  // as is: the decoder knows where it ends.
  return out_buffer->Encode(position_section_->data(), position_section_->size());
}

HeightFieldColourAttributesEncoder::HeightFieldColourAttributesEncoder(
    int colour_attribute_id, const std::vector<uint8_t> *colour_section)
    : draco::AttributesEncoder(colour_attribute_id), colour_section_(colour_section) {}

uint8_t HeightFieldColourAttributesEncoder::GetUniqueId() const {
  return kHeightFieldColourDecoderType;
}

bool HeightFieldColourAttributesEncoder::EncodePortableAttributes(draco::EncoderBuffer *out_buffer) {
  // Self-delimiting as well (its header gives the lengths); it ends the file.
  return out_buffer->Encode(colour_section_->data(), colour_section_->size());
}

uint8_t DerivedNormalsAttributesEncoder::GetUniqueId() const { return kDerivedNormalsDecoderType; }

}  // namespace hfdraco

#include "draco_ext/heightfield_point_cloud_encoder.h"

#include <memory>

#include "draco/compression/attributes/linear_sequencer.h"
#include "draco/compression/attributes/sequential_attribute_encoders_controller.h"
#include "draco_ext/heightfield_attributes_encoder.h"
#include "draco_ext/method_ids.h"

namespace hfdraco {

uint8_t HeightFieldPointCloudEncoder::GetEncodingMethod() const {
  return kHeightFieldEncodingMethod;
}

draco::Status HeightFieldPointCloudEncoder::EncodeGeometryData() {
  if (!buffer()->Encode(geometry_section_->data(), geometry_section_->size()))
    return draco::Status(draco::Status::DRACO_ERROR, "cannot write the geometry section");
  return draco::OkStatus();
}

bool HeightFieldPointCloudEncoder::GenerateAttributesEncoder(int32_t att_id) {
  // All encoders are created on the first call, in file order: one sequential controller for
  // every non-position attribute, then the height-field coder for the positions.
  if (att_id != 0) return true;
  const draco::PointCloud *pc = point_cloud();
  const int position_id = pc->GetNamedAttributeId(draco::GeometryAttribute::POSITION);
  if (position_id < 0) return false;
  // One controller per attribute, not one for all: Draco 1.5.5's RearrangeAttributesEncoders
  // replaces the attribute ids of an encoder holding two or more attributes by their local
  // indices (0, 1, ...), which would point a shared controller at the positions.
  for (int i = 0; i < pc->num_attributes(); ++i) {
    if (i == position_id || (colour_section_ != nullptr && i == colour_attribute_id_) ||
        i == derived_normal_attribute_id_)
      continue;
    AddAttributesEncoder(std::make_unique<draco::SequentialAttributeEncodersController>(
        std::make_unique<draco::LinearSequencer>(pc->num_points()), i));
    encoder_types_.push_back(kSequentialAttributesDecoderType);
  }
  AddAttributesEncoder(std::make_unique<HeightFieldAttributesEncoder>(position_id, position_section_));
  encoder_types_.push_back(kHeightFieldAttributesDecoderType);
  if (colour_section_ != nullptr) {
    const draco::PointAttribute *colour = pc->attribute(colour_attribute_id_);
    if (colour == nullptr || colour->attribute_type() != draco::GeometryAttribute::COLOR ||
        colour->data_type() != draco::DT_UINT8 || colour->num_components() != 3)
      return false;
    AddAttributesEncoder(
        std::make_unique<HeightFieldColourAttributesEncoder>(colour_attribute_id_, colour_section_));
    encoder_types_.push_back(kHeightFieldColourDecoderType);
  }
  if (derived_normal_attribute_id_ >= 0) {
    const draco::PointAttribute *normal = pc->attribute(derived_normal_attribute_id_);
    if (normal == nullptr || normal->attribute_type() != draco::GeometryAttribute::NORMAL ||
        normal->data_type() != draco::DT_FLOAT32 || normal->num_components() != 3)
      return false;
    AddAttributesEncoder(std::make_unique<DerivedNormalsAttributesEncoder>(derived_normal_attribute_id_));
    encoder_types_.push_back(kDerivedNormalsDecoderType);
  }
  return true;
}

bool HeightFieldPointCloudEncoder::EncodeAttributesEncoderIdentifier(int32_t att_encoder_id) {
  if (att_encoder_id < 0 || att_encoder_id >= static_cast<int32_t>(encoder_types_.size()))
    return false;
  return buffer()->Encode(encoder_types_[att_encoder_id]);
}

void HeightFieldPointCloudEncoder::ComputeNumberOfEncodedPoints() {
  set_num_encoded_points(point_cloud()->num_points());
}

}  // namespace hfdraco

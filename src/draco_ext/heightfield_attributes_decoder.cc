#include "draco_ext/heightfield_attributes_decoder.h"

#include <cmath>

#include "draco_ext/heightfield_point_cloud_decoder.h"
#include "draco_ext/status_convert.h"
#include "hfcore/colour_decoder.h"

namespace hfdraco {

bool HeightFieldAttributesDecoder::DecodePortableAttributes(draco::DecoderBuffer *in_buffer) {
  if (GetNumAttributes() != 1)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "height-field coder must carry exactly one attribute"));
  draco::PointCloud *pc = owner_->point_cloud();
  draco::PointAttribute *att = pc->attribute(GetAttributeId(0));
  if (att->attribute_type() != draco::GeometryAttribute::POSITION ||
      att->data_type() != draco::DT_FLOAT32 || att->num_components() != 3) {
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "height-field coder carries a non-position attribute"));
  }
  const auto *data = reinterpret_cast<const uint8_t *>(in_buffer->data_head());
  // The patches' points, then the point layer's, straight into the attribute's values.
  const hf::PointList &layer = owner_->layer_points();
  const size_t total = pc->num_points();
  if (owner_->geometry()->num_points + layer.size() != total)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR, "point count mismatch"));
  att->Reset(total);
  att->SetIdentityMapping();
  float *xyz = reinterpret_cast<float *>(att->GetAddress(draco::AttributeValueIndex(0)));
  size_t consumed = 0, patch_points = 0;
  const hf::Status decoded = hf::DecodePositionSectionToFloats(
      owner_->geometry(), data, static_cast<size_t>(in_buffer->remaining_size()), &consumed, xyz,
      total - layer.size(), &patch_points, nullptr, owner_->threads());
  if (!decoded.ok()) return owner_->Fail(ToDracoStatus(decoded));
  if (patch_points + layer.size() != total)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR, "point count mismatch"));
  in_buffer->Advance(static_cast<int64_t>(consumed));
  float *out = xyz + 3 * patch_points;
  for (const hf::Vec3 &point : layer) {
    for (int c = 0; c < 3; ++c) *out++ = static_cast<float>(point[c]);
  }
  // Only a corrupt frame or bit-plane range can put a point beyond float32.
  bool finite = true;
  for (size_t i = 0; i < 3 * total; ++i) finite &= std::isfinite(xyz[i]);
  if (!finite)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "decoded positions exceed the float32 range (corrupt file)"));
  return true;
}

bool HeightFieldColourAttributesDecoder::DecodePortableAttributes(draco::DecoderBuffer *in_buffer) {
  if (GetNumAttributes() != 1)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "height-field colour coder must carry exactly one attribute"));
  draco::PointCloud *pc = owner_->point_cloud();
  draco::PointAttribute *att = pc->attribute(GetAttributeId(0));
  if (att->attribute_type() != draco::GeometryAttribute::COLOR ||
      att->data_type() != draco::DT_UINT8 || att->num_components() != 3) {
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "height-field colour coder carries a non-colour attribute"));
  }
  const size_t total = pc->num_points();
  const size_t layer = owner_->layer_points().size();
  if (owner_->geometry()->num_points + layer != total)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR, "point count mismatch"));
  att->Reset(total);
  att->SetIdentityMapping();
  auto *rgb = reinterpret_cast<uint8_t *>(att->GetAddress(draco::AttributeValueIndex(0)));
  size_t consumed = 0;
  const hf::Status decoded = hf::DecodeColourSection(
      *owner_->geometry(), layer, reinterpret_cast<const uint8_t *>(in_buffer->data_head()),
      static_cast<size_t>(in_buffer->remaining_size()), &consumed, rgb, nullptr,
      owner_->threads());
  if (!decoded.ok()) return owner_->Fail(ToDracoStatus(decoded));
  in_buffer->Advance(static_cast<int64_t>(consumed));
  return true;
}

}  // namespace hfdraco

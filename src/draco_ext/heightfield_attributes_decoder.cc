#include "draco_ext/heightfield_attributes_decoder.h"

#include <cmath>

#include "draco_ext/heightfield_point_cloud_decoder.h"
#include "draco_ext/status_convert.h"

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
  size_t consumed = 0;
  auto points = hf::DecodePositionSection(owner_->geometry(), data,
                                          static_cast<size_t>(in_buffer->remaining_size()),
                                          &consumed);
  if (!points.ok()) return owner_->Fail(ToDracoStatus(points.status()));
  in_buffer->Advance(static_cast<int64_t>(consumed));
  hf::PointList &p = points.value();
  const hf::PointList &layer = owner_->layer_points();
  p.insert(p.end(), layer.begin(), layer.end());
  if (p.size() != pc->num_points())
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR, "point count mismatch"));
  att->Reset(p.size());
  att->SetIdentityMapping();
  for (size_t i = 0; i < p.size(); ++i) {
    const float xyz[3] = {static_cast<float>(p[i].x()), static_cast<float>(p[i].y()),
                          static_cast<float>(p[i].z())};
    // Only a corrupt frame or bit-plane range can put a point beyond float32.
    if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
      return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                        "decoded positions exceed the float32 range (corrupt file)"));
    att->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), xyz);
  }
  return true;
}

}  // namespace hfdraco

#include "draco_ext/heightfield_attributes_decoder.h"

#include <cmath>
#include <string>

#include "draco/core/status_or.h"
#include "draco_ext/heightfield_point_cloud_decoder.h"
#include "draco_ext/status_convert.h"
#include "hfcore/colour_decoder.h"
#include "hfcore/geometry/derived_normals.h"

namespace hfdraco {
namespace {

// The one attribute a decoder of ours carries, if it has the type, data type and 3 components
// it must have; else an error naming the coder (`coder`) and what it carries instead.
draco::StatusOr<draco::PointAttribute *> SoleAttribute(const draco::AttributesDecoder &decoder,
                                                       draco::PointCloud *pc,
                                                       draco::GeometryAttribute::Type type,
                                                       draco::DataType data_type,
                                                       const std::string &coder,
                                                       const std::string &wrong) {
  if (decoder.GetNumAttributes() != 1)
    return draco::Status(draco::Status::DRACO_ERROR, coder + " must carry exactly one attribute");
  draco::PointAttribute *att = pc->attribute(decoder.GetAttributeId(0));
  if (att->attribute_type() != type || att->data_type() != data_type || att->num_components() != 3)
    return draco::Status(draco::Status::DRACO_ERROR, coder + " carries " + wrong);
  return att;
}

}  // namespace

bool HeightFieldAttributesDecoder::DecodePortableAttributes(draco::DecoderBuffer *in_buffer) {
  draco::PointCloud *pc = owner_->point_cloud();
  auto att_or = SoleAttribute(*this, pc, draco::GeometryAttribute::POSITION, draco::DT_FLOAT32,
                              "height-field coder", "a non-position attribute");
  if (!att_or.ok()) return owner_->Fail(att_or.status());
  draco::PointAttribute *att = att_or.value();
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
  owner_->set_positions_decoded();
  // Only a corrupt frame or bit-plane range can put a point beyond float32.
  bool finite = true;
  for (size_t i = 0; i < 3 * total; ++i) finite &= std::isfinite(xyz[i]);
  if (!finite)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "decoded positions exceed the float32 range (corrupt file)"));
  return true;
}

bool HeightFieldColourAttributesDecoder::DecodePortableAttributes(draco::DecoderBuffer *in_buffer) {
  draco::PointCloud *pc = owner_->point_cloud();
  auto att_or = SoleAttribute(*this, pc, draco::GeometryAttribute::COLOR, draco::DT_UINT8,
                              "height-field colour coder", "a non-colour attribute");
  if (!att_or.ok()) return owner_->FailColour(att_or.status());
  draco::PointAttribute *att = att_or.value();
  const size_t total = pc->num_points();
  const size_t layer = owner_->layer_points().size();
  if (owner_->geometry()->num_points + layer != total)
    return owner_->FailColour(draco::Status(draco::Status::DRACO_ERROR, "point count mismatch"));
  att->Reset(total);
  att->SetIdentityMapping();
  auto *rgb = reinterpret_cast<uint8_t *>(att->GetAddress(draco::AttributeValueIndex(0)));
  size_t consumed = 0;
  const hf::Status decoded = hf::DecodeColourSection(
      *owner_->geometry(), layer, reinterpret_cast<const uint8_t *>(in_buffer->data_head()),
      static_cast<size_t>(in_buffer->remaining_size()), &consumed, rgb, nullptr,
      owner_->threads(), owner_->TakeBesideColour());
  if (!decoded.ok()) return owner_->FailColour(ToDracoStatus(decoded));
  in_buffer->Advance(static_cast<int64_t>(consumed));
  return true;
}

bool DerivedNormalsAttributesDecoder::DecodePortableAttributes(draco::DecoderBuffer *) {
  draco::PointCloud *pc = owner_->point_cloud();
  auto att_or = SoleAttribute(*this, pc, draco::GeometryAttribute::NORMAL, draco::DT_FLOAT32,
                              "the derived-normals coder", "a non-normal attribute");
  if (!att_or.ok()) return owner_->Fail(att_or.status());
  draco::PointAttribute *att = att_or.value();
  if (!owner_->positions_decoded())
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                      "derived normals before the positions (corrupt file)"));
  const size_t total = pc->num_points();
  auto normals = hf::DeriveNormals(owner_->geometry()->patches, owner_->layer_points(),
                                   owner_->threads());
  if (!normals.ok()) return owner_->Fail(ToDracoStatus(normals.status()));
  if (normals.value().size() != total)
    return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR, "point count mismatch"));
  att->Reset(total);
  att->SetIdentityMapping();
  float *out = reinterpret_cast<float *>(att->GetAddress(draco::AttributeValueIndex(0)));
  for (const hf::Vec3 &n : normals.value())
    for (int c = 0; c < 3; ++c) *out++ = static_cast<float>(n[c]);
  return true;
}

}  // namespace hfdraco

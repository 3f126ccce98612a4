#include "draco_ext/heightfield_point_cloud_decoder.h"

#include <memory>
#include <limits>
#include <string>

#include "draco/compression/attributes/linear_sequencer.h"
#include "draco/compression/attributes/sequential_attribute_decoders_controller.h"
#include "draco_ext/heightfield_attributes_decoder.h"
#include "draco_ext/method_ids.h"
#include "hfcore/coding/point_layer_decoder.h"
#include "draco_ext/status_convert.h"

namespace hfdraco {
namespace {

// Draco's sequential controller for the other attributes, with a cap on what its descriptors
// may ask for: Draco sizes every attribute as points x byte stride before reading its values,
// and a constant attribute costs almost no bytes, so only a per-point cap bounds the memory.
class GuardedSequentialController : public draco::SequentialAttributeDecodersController {
 public:
  GuardedSequentialController(HeightFieldPointCloudDecoder *owner, uint32_t num_points)
      : draco::SequentialAttributeDecodersController(
            std::make_unique<draco::LinearSequencer>(num_points)),
        owner_(owner) {}

  bool DecodeAttributesDecoderData(draco::DecoderBuffer *buffer) override {
    if (!draco::SequentialAttributeDecodersController::DecodeAttributesDecoderData(buffer))
      return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR,
                                        "corrupt attribute descriptors"));
    for (int i = 0; i < GetNumAttributes(); ++i) {
      const draco::PointAttribute *att = owner_->point_cloud()->attribute(GetAttributeId(i));
      if (att == nullptr)
        return owner_->Fail(draco::Status(draco::Status::DRACO_ERROR, "missing attribute"));
      if (!owner_->AddOtherAttributeBytes(att->byte_stride())) return false;
    }
    return true;
  }

 private:
  HeightFieldPointCloudDecoder *owner_;
};

}  // namespace

bool HeightFieldPointCloudDecoder::Fail(const draco::Status &status) {
  if (error_.ok()) error_ = status;
  return false;
}

bool HeightFieldPointCloudDecoder::AddOtherAttributeBytes(int64_t bytes_per_point) {
  // Draco decodes every descriptor before it allocates any values, so the sum is checked in
  // time.
  other_attribute_bytes_ += bytes_per_point;
  if (other_attribute_bytes_ <= kMaxOtherAttributeBytesPerPoint) return true;
  return Fail(draco::Status(draco::Status::DRACO_ERROR,
                            "the attributes besides POSITION declare more than " +
                                std::to_string(kMaxOtherAttributeBytesPerPoint) +
                                " bytes per point"));
}

bool HeightFieldPointCloudDecoder::DecodeGeometryData() {
  draco::DecoderBuffer *in = buffer();
  const auto *data = reinterpret_cast<const uint8_t *>(in->data_head());
  size_t consumed = 0;
  auto parsed = hf::ParseGeometrySection(data, static_cast<size_t>(in->remaining_size()), &consumed,
                                         threads_);
  if (!parsed.ok()) return Fail(ToDracoStatus(parsed.status()));
  geometry_ = std::move(parsed).value();
  in->Advance(static_cast<int64_t>(consumed));
  auto layer = hf::DecodePointLayer(geometry_.stream,
                                    reinterpret_cast<const uint8_t *>(in->data_head()),
                                    static_cast<size_t>(in->remaining_size()), &consumed);
  if (!layer.ok()) return Fail(ToDracoStatus(layer.status()));
  layer_points_ = std::move(layer).value();
  in->Advance(static_cast<int64_t>(consumed));
  const uint64_t total = static_cast<uint64_t>(geometry_.num_points) + layer_points_.size();
  if (total > std::numeric_limits<draco::PointIndex::ValueType>::max())
    return Fail(draco::Status(draco::Status::DRACO_ERROR, "too many points"));
  point_cloud()->set_num_points(static_cast<draco::PointIndex::ValueType>(total));
  return true;
}

bool HeightFieldPointCloudDecoder::CreateAttributesDecoder(int32_t att_decoder_id) {
  uint8_t type = 0;
  if (!buffer()->Decode(&type))
    return Fail(draco::Status(draco::Status::IO_ERROR, "truncated attribute decoder list"));
  if (type == kHeightFieldAttributesDecoderType) {
    return SetAttributesDecoder(att_decoder_id, std::make_unique<HeightFieldAttributesDecoder>(this));
  }
  if (type == kHeightFieldColourDecoderType) {
    if (!AddOtherAttributeBytes(3)) return false;
    return SetAttributesDecoder(att_decoder_id,
                                std::make_unique<HeightFieldColourAttributesDecoder>(this));
  }
  if (type == kSequentialAttributesDecoderType) {
    return SetAttributesDecoder(
        att_decoder_id,
        std::make_unique<GuardedSequentialController>(this, point_cloud()->num_points()));
  }
  return Fail(draco::Status(draco::Status::DRACO_ERROR,
                            "unknown attribute decoder type " + std::to_string(type)));
}

}  // namespace hfdraco

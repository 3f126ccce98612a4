#include "draco_ext/heightfield_point_cloud_decoder.h"

#include <algorithm>
#include <memory>
#include <limits>
#include <string>

#include "draco/compression/attributes/linear_sequencer.h"
#include "draco/compression/attributes/sequential_attribute_decoders_controller.h"
#include "draco_ext/heightfield_attributes_decoder.h"
#include "draco_ext/method_ids.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/point_layer_decoder.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/parallel.h"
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

bool HeightFieldPointCloudDecoder::FailColour(const draco::Status &status) {
  if (colour_error_.ok()) colour_error_ = status;
  return false;
}

bool HeightFieldPointCloudDecoder::DecodeAllAttributes() {
  const int n = static_cast<int>(decoders_.size());
  const bool concurrent = hf::ResolveThreadCount(threads_) > 1 && position_decoder_ >= 0 &&
                          colour_decoder_ == position_decoder_ + 1;
  bool ok = true;
  if (!concurrent) {
    for (int i = 0; i < n && ok; ++i) ok = decoders_[i]->DecodeAttributes(buffer());
  } else {
    for (int i = 0; i < position_decoder_ && ok; ++i) ok = decoders_[i]->DecodeAttributes(buffer());
    if (ok) {
      // Where the colour section starts: the position header and its stream's length (what
      // of it is present). A header that does not parse is the position decoder's error.
      const auto *data = reinterpret_cast<const uint8_t *>(buffer()->data_head());
      const size_t size = static_cast<size_t>(buffer()->remaining_size());
      hf::BitReader reader(data, size);
      hf::PositionHeader header;
      const bool parsed = hf::ParsePositionHeader(geometry_.stream,
                                                  static_cast<uint32_t>(geometry_.headers.size()),
                                                  &reader, &header)
                              .ok();
      if (!parsed) {
        ok = decoders_[position_decoder_]->DecodeAttributes(buffer());
      } else {
        const size_t header_bytes = reader.bytes_consumed();
        const size_t position_bytes =
            header_bytes + std::min<size_t>(size - header_bytes, header.stream_bytes);
        draco::DecoderBuffer colour_buffer;
        colour_buffer.Init(buffer()->data_head() + position_bytes, size - position_bytes,
                           buffer()->bitstream_version());
        bool position_ok = false;
        beside_colour_ = [&] {
          position_ok = decoders_[position_decoder_]->DecodeAttributes(buffer());
        };
        const bool colour_ok = decoders_[colour_decoder_]->DecodeAttributes(&colour_buffer);
        // Not taken (a colour decoder that failed before its section): run here.
        if (std::function<void()> positions = TakeBesideColour()) positions();
        ok = position_ok && colour_ok;
        // The colour section ends the file; decoders after it (derived normals) read nothing.
        if (ok) buffer()->Advance(static_cast<int64_t>(colour_buffer.decoded_size()));
      }
    }
    for (int i = colour_decoder_ + 1; i < n && ok; ++i) ok = decoders_[i]->DecodeAttributes(buffer());
  }
  if (!ok && error_.ok()) error_ = colour_error_;
  return ok;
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
  std::unique_ptr<draco::AttributesDecoderInterface> decoder;
  if (type == kHeightFieldAttributesDecoderType) {
    position_decoder_ = att_decoder_id;
    decoder = std::make_unique<HeightFieldAttributesDecoder>(this);
  } else if (type == kHeightFieldColourDecoderType) {
    if (!AddOtherAttributeBytes(3)) return false;
    colour_decoder_ = att_decoder_id;
    decoder = std::make_unique<HeightFieldColourAttributesDecoder>(this);
  } else if (type == kDerivedNormalsDecoderType) {
    if (!AddOtherAttributeBytes(12)) return false;
    decoder = std::make_unique<DerivedNormalsAttributesDecoder>(this);
  } else if (type == kSequentialAttributesDecoderType) {
    decoder = std::make_unique<GuardedSequentialController>(this, point_cloud()->num_points());
  }
  if (decoder) {
    if (att_decoder_id < 0) return false;
    if (decoders_.size() <= static_cast<size_t>(att_decoder_id))
      decoders_.resize(static_cast<size_t>(att_decoder_id) + 1, nullptr);
    decoders_[att_decoder_id] = decoder.get();
    return SetAttributesDecoder(att_decoder_id, std::move(decoder));
  }
  return Fail(draco::Status(draco::Status::DRACO_ERROR,
                            "unknown attribute decoder type " + std::to_string(type)));
}

}  // namespace hfdraco

#include "draco_ext/heightfield_decoder.h"

#include "draco/compression/config/decoder_options.h"
#include "draco_ext/heightfield_point_cloud_decoder.h"

namespace hfdraco {

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeHeightFieldPointCloud(
    draco::DecoderBuffer *buffer, int threads) {
  auto pc = std::make_unique<draco::PointCloud>();
  HeightFieldPointCloudDecoder decoder;
  decoder.set_threads(threads);
  draco::DecoderOptions options;
  const draco::Status status = decoder.Decode(options, buffer, pc.get());
  if (!status.ok()) {
    // Prefer the detailed reason recorded inside the decoder over Draco's generic message.
    if (!decoder.error().ok()) return decoder.error();
    return status;
  }
  if (pc->GetNamedAttributeId(draco::GeometryAttribute::POSITION) < 0)
    return draco::Status(draco::Status::DRACO_ERROR, "height-field file has no positions");
  return pc;
}

}  // namespace hfdraco

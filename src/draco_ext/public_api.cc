// DecodeBuffer (include/hfdraco/hfdraco.h).
#include "draco/core/decoder_buffer.h"
#include "draco_ext/decode.h"
#include "hfdraco/hfdraco.h"

namespace hfdraco {

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeBuffer(const char *data, size_t size) {
  draco::DecoderBuffer buffer;
  buffer.Init(data, size);
  return DecodeGeometry(&buffer);
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeBuffer(const char *data, size_t size,
                                                                 int threads) {
  draco::DecoderBuffer buffer;
  buffer.Init(data, size);
  return DecodeGeometry(&buffer, threads);
}

}  // namespace hfdraco

// Decoder of the height-field point-cloud method (Draco container, method byte
// kHeightFieldEncodingMethod). Reached through the dispatch in decode.h.
#ifndef DRACO_EXT_HEIGHTFIELD_DECODER_H_
#define DRACO_EXT_HEIGHTFIELD_DECODER_H_

#include <memory>

#include "draco/core/decoder_buffer.h"
#include "draco/core/status_or.h"
#include "draco/point_cloud/point_cloud.h"

namespace hfdraco {

// Decodes a whole .drc buffer whose header names the height-field method.
// Per-patch work runs on up to `threads` threads (<= 0: all cores); same result for any count.
draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeHeightFieldPointCloud(
    draco::DecoderBuffer *buffer, int threads = 0);

}  // namespace hfdraco

#endif  // DRACO_EXT_HEIGHTFIELD_DECODER_H_

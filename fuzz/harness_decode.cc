// Fuzz target "decode": the public decode entry point on arbitrary bytes.
#include <cmath>
#include <string>
#include <vector>

#include "draco/point_cloud/point_cloud.h"
#include "draco_ext/method_ids.h"
#include "fuzz/harness.h"
#include "fuzz/harness_util.h"
#include "hfdraco/hfdraco.h"

namespace hfdraco {
namespace fuzz {

std::string RunDecode(const uint8_t *data, size_t size) {
  if (StockDracoWouldOverAllocate(data, size)) return "";
  // Header says height field (Draco's point-cloud type, our method byte).
  const bool height_field = size > 8 && data[7] == 0 && data[8] == kHeightFieldEncodingMethod;
  auto decoded = hfdraco::DecodeBuffer(reinterpret_cast<const char *>(data), size);
  if (!decoded.ok()) {
    const std::string &message = decoded.status().error_msg_string();
    if (message.empty()) return "an error without a message";
    // Our caps bound the height-field decoder's memory by the input size; Draco's stock
    // decoders are known to allocate from unchecked counts (fuzz/README.md).
    if (height_field && message.find("out of memory") != std::string::npos)
      return "the height-field decoder ran out of memory: " + message;
    return "";
  }
  const draco::PointCloud *pc = decoded.value().get();
  if (pc == nullptr) return "success without a point cloud";
  if (height_field) {
    const draco::PointAttribute *pos = pc->GetNamedAttribute(draco::GeometryAttribute::POSITION);
    if (pos == nullptr || pos->data_type() != draco::DT_FLOAT32 || pos->num_components() != 3)
      return "height-field decode without float32 x 3 positions";
    for (draco::PointIndex i(0); i < pc->num_points(); ++i) {
      float xyz[3];
      pos->GetValue(pos->mapped_index(i), xyz);
      if (!std::isfinite(xyz[0]) || !std::isfinite(xyz[1]) || !std::isfinite(xyz[2]))
        return "height-field decode with a non-finite position";
    }
  }
  // Read every value of every attribute: the decoder must have sized and mapped them all.
  std::vector<uint8_t> value;
  for (int a = 0; a < pc->num_attributes(); ++a) {
    const draco::PointAttribute *att = pc->attribute(a);
    if (att == nullptr) return "attribute " + std::to_string(a) + " is missing";
    value.resize(att->byte_stride());
    for (draco::PointIndex i(0); i < pc->num_points(); ++i) {
      const draco::AttributeValueIndex v = att->mapped_index(i);
      if (v.value() >= att->size()) return "attribute value index out of range";
      att->GetValue(v, value.data());
    }
  }
  return "";
}

}  // namespace fuzz
}  // namespace hfdraco

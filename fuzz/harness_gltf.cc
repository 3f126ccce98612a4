// Fuzz target "gltf_expand": parse a .glb / .gltf, expand its compressed point clouds and
// meshes (gltf_expand.h), write the result as GLB and parse that again.
#include <string>
#include <utility>
#include <vector>

#include "draco_ext/gltf_document.h"
#include "draco_ext/gltf_expand.h"
#include "fuzz/harness.h"
#include "fuzz/harness_util.h"

namespace hfdraco {
namespace fuzz {
namespace {

// A compressed primitive whose stream makes Draco over-allocate (harness_util.h).
bool HasOverAllocatingStream(const GltfDocument &document) {
  const GltfJson &json = document.json;
  if (!json.contains("meshes") || !json["meshes"].is_array()) return false;
  for (const GltfJson &mesh : json["meshes"]) {
    if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array()) continue;
    for (const GltfJson &primitive : mesh["primitives"]) {
      if (!primitive.is_object() || !primitive.contains("extensions")) continue;
      for (const char *name : {kHeightFieldGltfExtension, kDracoGltfExtension}) {
        const GltfJson &extensions = primitive["extensions"];
        if (!extensions.is_object() || !extensions.contains(name)) continue;
        const GltfJson &extension = extensions[name];
        if (!extension.is_object() || !extension.contains("bufferView") ||
            !extension["bufferView"].is_number_integer())
          continue;
        auto bytes = GetBufferViewBytes(document, extension["bufferView"].get<int>());
        if (bytes.ok() && StockDracoWouldOverAllocate(bytes.value().data, bytes.value().size))
          return true;
      }
    }
  }
  return false;
}

}  // namespace

std::string RunGltfExpand(const uint8_t *data, size_t size) {
  // Relative buffer URIs resolve under a directory that does not exist: a fuzz input must not
  // read files.
  auto document = hfdraco::ParseGltf(data, size, "/nonexistent/hfdraco-fuzz");
  if (!document.ok()) {
    return document.status().error_msg_string().empty() ? "parse error without a message" : "";
  }
  GltfDocument asset = std::move(document).value();
  if (HasOverAllocatingStream(asset)) return "";
  GltfPipelineReport report;
  const draco::Status expanded = hfdraco::ExpandGltf(&asset, &report);
  if (!expanded.ok()) return expanded.error_msg_string().empty() ? "expand error without a message" : "";
  auto glb = hfdraco::EncodeGlb(asset);
  if (!glb.ok()) return "an expanded asset does not encode: " + glb.status().error_msg_string();
  auto again = hfdraco::ParseGltf(glb.value().data(), glb.value().size(), "/nonexistent/hfdraco-fuzz");
  if (!again.ok()) return "the expanded GLB does not parse: " + again.status().error_msg_string();
  return "";
}

}  // namespace fuzz
}  // namespace hfdraco

// The C interface of the WebAssembly decoder (build/web/hfdraco_decoder.wasm): one call decodes
// a whole .drc buffer through hfdraco::DecodeGeometry, the entry point hfdraco_decoder uses, and
// returns a handle whose getters describe the decoded arrays in place. decoder_api.js copies
// them into JavaScript typed arrays and frees the handle, so nothing outlives a decode() call.
#include <emscripten/emscripten.h>
#include <malloc.h>

#include <cstdint>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <vector>

#include "draco/attributes/point_attribute.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/draco_types.h"
#include "draco/mesh/mesh.h"
#include "draco_ext/decode.h"

namespace {

// One decoded attribute, values in point order (value i belongs to point i).
struct DecodedArray {
  int32_t type = 0;          // draco::GeometryAttribute::Type
  int32_t data_type = 0;     // draco::DataType of `data`
  int32_t components = 0;
  int32_t normalized = 0;
  uint32_t unique_id = 0;
  const uint8_t *data = nullptr;
  uint32_t byte_length = 0;
  std::vector<uint8_t> storage;  // used when the attribute's own buffer is not in point order
};

struct DecodeResult {
  std::string error;  // empty on success
  std::string method;
  std::unique_ptr<draco::PointCloud> geometry;
  uint32_t num_points = 0;
  uint32_t num_faces = 0;
  std::vector<uint32_t> indices;     // 3 per face, meshes only
  std::vector<DecodedArray> arrays;  // [0] = POSITION as float32
};

// Lays out `att` as num_points values in point order; positions are converted to float32
// (Draco's decoders produce float32 for every quantized position already).
bool FillArray(const draco::PointCloud &pc, const draco::PointAttribute &att, bool as_float,
               DecodedArray *out) {
  const uint32_t n = pc.num_points();
  const int components = att.num_components();
  out->type = att.attribute_type();
  out->components = components;
  out->normalized = att.normalized() ? 1 : 0;
  out->unique_id = att.unique_id();
  const bool keep_type = !as_float || att.data_type() == draco::DT_FLOAT32;
  out->data_type = keep_type ? att.data_type() : draco::DT_FLOAT32;
  const int64_t value_bytes =
      static_cast<int64_t>(components) * draco::DataTypeLength(static_cast<draco::DataType>(out->data_type));
  if (components <= 0 || value_bytes <= 0) return false;
  out->byte_length = static_cast<uint32_t>(value_bytes * n);
  const bool dense = att.byte_stride() == value_bytes;
  if (keep_type && dense && att.is_mapping_identity() && att.size() >= n) {
    out->data = n ? att.GetAddress(draco::AttributeValueIndex(0)) : nullptr;
    return true;
  }
  out->storage.resize(out->byte_length);
  uint8_t *dst = out->storage.data();
  for (draco::PointIndex p(0); p < n; ++p) {
    const draco::AttributeValueIndex v = att.mapped_index(p);
    if (keep_type) {
      std::memcpy(dst, att.GetAddress(v), static_cast<size_t>(value_bytes));
    } else if (!att.ConvertValue<float>(v, static_cast<int8_t>(components),
                                        reinterpret_cast<float *>(dst))) {
      return false;
    }
    dst += value_bytes;
  }
  out->data = out->storage.data();
  return true;
}

void Decode(const uint8_t *data, size_t size, DecodeResult *result) {
  draco::DecoderBuffer buffer;
  buffer.Init(reinterpret_cast<const char *>(data), size);
  auto header = hfdraco::ReadDracoHeader(buffer);
  if (!header.ok()) {
    result->error = header.status().error_msg_string();
    return;
  }
  result->method = header.value().MethodName();
  auto decoded = hfdraco::DecodeGeometry(&buffer);
  if (!decoded.ok()) {
    result->error = decoded.status().error_msg_string();
    return;
  }
  result->geometry = std::move(decoded).value();
  const draco::PointCloud &pc = *result->geometry;
  result->num_points = pc.num_points();
  const int position_id = pc.GetNamedAttributeId(draco::GeometryAttribute::POSITION);
  if (position_id < 0) {
    result->error = "decoded geometry has no positions";
    return;
  }
  result->arrays.reserve(pc.num_attributes());
  result->arrays.emplace_back();
  if (!FillArray(pc, *pc.attribute(position_id), true, &result->arrays.back())) {
    result->error = "positions cannot be converted to float32";
    return;
  }
  for (int i = 0; i < pc.num_attributes(); ++i) {
    if (i == position_id) continue;
    result->arrays.emplace_back();
    if (!FillArray(pc, *pc.attribute(i), false, &result->arrays.back()))
      result->arrays.pop_back();  // an attribute of no data type JavaScript can hold
  }
  if (const draco::Mesh *mesh = hfdraco::AsMesh(&pc)) {
    result->num_faces = mesh->num_faces();
    result->indices.resize(static_cast<size_t>(mesh->num_faces()) * 3);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
      const draco::Mesh::Face &face = mesh->face(f);
      for (int c = 0; c < 3; ++c) result->indices[3 * f.value() + c] = face[c].value();
    }
  }
}

const DecodedArray *ArrayAt(const DecodeResult *r, int i) {
  if (r == nullptr || i < 0 || i >= static_cast<int>(r->arrays.size())) return nullptr;
  return &r->arrays[i];
}

}  // namespace

extern "C" {

// Decodes `size` bytes at `data`. Returns a handle for the getters below (free it with
// hfd_free), or null if not even the handle could be allocated.
EMSCRIPTEN_KEEPALIVE DecodeResult *hfd_decode(const uint8_t *data, uint32_t size) {
  auto *result = new (std::nothrow) DecodeResult;
  if (result == nullptr) return nullptr;
  // DecodeGeometry reports failed allocations inside the decoders as errors; this catches
  // those of the copies made here.
  try {
    Decode(data, size, result);
  } catch (const std::bad_alloc &) {
    result->error = "out of memory while decoding";
  } catch (const std::length_error &) {
    result->error = "out of memory while decoding";
  }
  if (!result->error.empty()) {
    result->geometry.reset();
    result->arrays.clear();
    result->indices.clear();
  }
  return result;
}

EMSCRIPTEN_KEEPALIVE void hfd_free(DecodeResult *r) { delete r; }
EMSCRIPTEN_KEEPALIVE const char *hfd_error(const DecodeResult *r) {
  return r->error.empty() ? nullptr : r->error.c_str();
}
EMSCRIPTEN_KEEPALIVE const char *hfd_method(const DecodeResult *r) { return r->method.c_str(); }
EMSCRIPTEN_KEEPALIVE uint32_t hfd_num_points(const DecodeResult *r) { return r->num_points; }
EMSCRIPTEN_KEEPALIVE uint32_t hfd_num_faces(const DecodeResult *r) { return r->num_faces; }
EMSCRIPTEN_KEEPALIVE const uint32_t *hfd_indices(const DecodeResult *r) {
  return r->indices.empty() ? nullptr : r->indices.data();
}
EMSCRIPTEN_KEEPALIVE int hfd_num_arrays(const DecodeResult *r) {
  return static_cast<int>(r->arrays.size());
}
// Fields of array i: 0 type, 1 data type, 2 components, 3 normalized, 4 unique id,
// 5 byte length; -1 for a bad index.
EMSCRIPTEN_KEEPALIVE int32_t hfd_array_field(const DecodeResult *r, int i, int field) {
  const DecodedArray *a = ArrayAt(r, i);
  if (a == nullptr) return -1;
  switch (field) {
    case 0: return a->type;
    case 1: return a->data_type;
    case 2: return a->components;
    case 3: return a->normalized;
    case 4: return static_cast<int32_t>(a->unique_id);
    case 5: return static_cast<int32_t>(a->byte_length);
  }
  return -1;
}
// Bytes allocated on the WebAssembly heap right now (for the tests: decode() frees all it takes).
EMSCRIPTEN_KEEPALIVE uint32_t hfd_heap_in_use() {
  return static_cast<uint32_t>(mallinfo().uordblks);
}
EMSCRIPTEN_KEEPALIVE const uint8_t *hfd_array_data(const DecodeResult *r, int i) {
  const DecodedArray *a = ArrayAt(r, i);
  return a == nullptr ? nullptr : a->data;
}

}  // extern "C"

// The C API (include/hfdraco/hfdraco_c.h) over the C++ library: handles own plain arrays, every
// entry point catches every exception and turns draco::Status into a code and a thread-local
// message. Options go through the same flag table and parsers as hfdraco_encoder, so that the
// same options give the same bytes.
#include "hfdraco/hfdraco_c.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <utility>
#include <vector>

#include "draco/attributes/geometry_attribute.h"
#include "draco/attributes/point_attribute.h"
#include "draco/core/decoder_buffer.h"
#include "draco/core/encoder_buffer.h"
#include "draco/mesh/mesh.h"
#include "draco/point_cloud/point_cloud.h"
#include "draco_ext/decode.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/stock_encode.h"
#include "heightfield_flags.h"
#include "hfcore/colour_metrics.h"
#include "hfcore/metrics.h"
#include "hfdraco/hfdraco.h"

struct hfdraco_point_cloud {
  std::vector<float> positions;
  std::vector<float> normals;  // empty: none
  std::vector<uint8_t> colors;
  int color_components = 0;
  std::vector<uint32_t> faces;
  std::string method;
};

struct hfdraco_encode_options {
  std::string method = "heightfield";
  // Options by key (hfdraco_encoder flag name without the dash) and value text, applied in key
  // order (the flags are order-independent in the tool too).
  std::map<std::string, std::string> values;
  hfdraco_log_function log = nullptr;
  void *log_user_data = nullptr;
};

struct hfdraco_report {
  std::vector<std::pair<std::string, double>> entries;
  std::string text;
};

struct hfdraco_buffer {
  std::vector<uint8_t> bytes;
};

namespace {

constexpr char kHeightField[] = "heightfield";
constexpr size_t kMaxPoints = static_cast<size_t>(std::numeric_limits<int32_t>::max());

thread_local std::string last_error;

hfdraco_status Fail(hfdraco_status code, const std::string &message) {
  last_error = message;
  return code;
}

hfdraco_status Invalid(const std::string &message) {
  return Fail(HFDRACO_INVALID_PARAMETER, message);
}

hfdraco_status FromDraco(const draco::Status &status) {
  if (status.ok()) return HFDRACO_OK;
  hfdraco_status code = HFDRACO_ERROR;
  switch (status.code()) {
    case draco::Status::IO_ERROR: code = HFDRACO_IO_ERROR; break;
    case draco::Status::INVALID_PARAMETER: code = HFDRACO_INVALID_PARAMETER; break;
    case draco::Status::UNSUPPORTED_VERSION: code = HFDRACO_UNSUPPORTED_VERSION; break;
    case draco::Status::UNKNOWN_VERSION: code = HFDRACO_UNKNOWN_VERSION; break;
    case draco::Status::UNSUPPORTED_FEATURE: code = HFDRACO_UNSUPPORTED_FEATURE; break;
    default: code = HFDRACO_ERROR; break;
  }
  return Fail(code, status.error_msg_string());
}

// Runs `body` (returning hfdraco_status) with every exception turned into a status.
template <typename Body>
hfdraco_status Guard(Body &&body) {
  try {
    last_error.clear();
    return body();
  } catch (const std::bad_alloc &) {
    return Fail(HFDRACO_OUT_OF_MEMORY, "out of memory");
  } catch (const std::exception &e) {
    return Fail(HFDRACO_ERROR, std::string("internal error: ") + e.what());
  } catch (...) {
    return Fail(HFDRACO_ERROR, "internal error");
  }
}

bool AllFinite(const float *values, size_t count, size_t *first_bad) {
  for (size_t i = 0; i < count; ++i) {
    if (!std::isfinite(values[i])) {
      *first_bad = i;
      return false;
    }
  }
  return true;
}

// ---- Options: keys and how they are checked and applied.

const std::vector<std::string> &StockKeys() {
  static const std::vector<std::string> *const keys =
      new std::vector<std::string>{"qp", "qt", "qn", "qg", "cl"};
  return *keys;
}

const hftools::HeightFieldFlag *FindHeightFieldFlag(const std::string &key) {
  for (const hftools::HeightFieldFlag &flag : hftools::HeightFieldFlags()) {
    if (key == flag.name + 1) return &flag;
  }
  return nullptr;
}

bool IsStockKey(const std::string &key) {
  const auto &keys = StockKeys();
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

std::string KnownKeys() {
  std::string known;
  for (const std::string &k : StockKeys()) known += (known.empty() ? "" : ", ") + k;
  for (const hftools::HeightFieldFlag &flag : hftools::HeightFieldFlags()) {
    known += std::string(", ") + (flag.name + 1);
  }
  return known;
}

// A switch set to "0" is off: stored, but neither applied nor counted as used.
bool IsSwitchOff(const hftools::HeightFieldFlag &flag, const std::string &value) {
  return flag.value_name == nullptr && value == "0";
}

// Applies one height-field option to `target`; "" or the tool's message.
std::string ApplyHeightFieldOption(const hftools::HeightFieldFlag &flag, const std::string &value,
                                   hftools::HeightFieldFlagTarget target) {
  if (flag.value_name == nullptr) {
    if (value == "0") return "";
    if (value != "1") return "is a switch: 1 (on) or 0 (off)";
    return flag.apply("", target);
  }
  return flag.apply(value, target);
}

std::string OptionError(const std::string &key, const std::string &value,
                        const std::string &problem) {
  return "option " + key + "=" + value + ": " + problem;
}

// Checks one key/value as hfdraco_encode would apply it (ranges; not combinations).
hfdraco_status CheckOption(const std::string &key, const std::string &value) {
  if (IsStockKey(key)) {
    int parsed = 0;
    if (!hftools::ParseInt(value, &parsed)) return Invalid(OptionError(key, value, "expects an integer"));
    return HFDRACO_OK;
  }
  const hftools::HeightFieldFlag *flag = FindHeightFieldFlag(key);
  if (flag == nullptr) {
    return Invalid("unknown option '" + key + "' (options: " + KnownKeys() + ")");
  }
  hfdraco::HeightFieldEncoderOptions scratch;
  bool rate_given = false;
  const std::string problem = ApplyHeightFieldOption(*flag, value, {&scratch, &rate_given});
  if (!problem.empty()) return Invalid(OptionError(key, value, problem));
  return HFDRACO_OK;
}

struct ResolvedOptions {
  bool heightfield = true;
  hfdraco::StockEncodeOptions stock;
  hfdraco::HeightFieldEncoderOptions heightfield_options;
};

hfdraco_status ResolveOptions(const hfdraco_encode_options &in, ResolvedOptions *out) {
  out->heightfield = in.method == kHeightField;
  if (!out->heightfield && in.method != "draco") {
    if (!hfdraco::ParseStockMethod(in.method, &out->stock.method)) {
      return Invalid("unknown method '" + in.method + "'");
    }
  }
  bool rate_given = false;
  for (const auto &[key, value] : in.values) {
    if (IsStockKey(key)) {
      int parsed = 0;
      if (!hftools::ParseInt(value, &parsed)) return Invalid(OptionError(key, value, "expects an integer"));
      if (key == "qp") out->stock.position_quantization_bits = parsed;
      if (key == "qt") out->stock.tex_coord_quantization_bits = parsed;
      if (key == "qn") out->stock.normal_quantization_bits = parsed;
      if (key == "qg") out->stock.generic_quantization_bits = parsed;
      if (key == "cl") out->stock.compression_level = parsed;
      continue;
    }
    const hftools::HeightFieldFlag *flag = FindHeightFieldFlag(key);
    if (flag == nullptr) return Invalid("unknown option '" + key + "'");
    if (IsSwitchOff(*flag, value)) continue;
    if (!out->heightfield) {
      return Invalid("option " + key + " only applies to method heightfield (method is " +
                     in.method + ")");
    }
    const std::string problem =
        ApplyHeightFieldOption(*flag, value, {&out->heightfield_options, &rate_given});
    if (!problem.empty()) return Invalid(OptionError(key, value, problem));
  }
  if (out->heightfield) {
    // As hfdraco_encoder: the other attributes are quantized like Draco's encoder does.
    hfdraco::HeightFieldEncoderOptions &ho = out->heightfield_options;
    ho.normal_quantization_bits = out->stock.normal_quantization_bits;
    ho.tex_coord_quantization_bits = out->stock.tex_coord_quantization_bits;
    ho.generic_quantization_bits = out->stock.generic_quantization_bits;
    ho.compression_level = out->stock.compression_level;
  } else {
    const hfdraco_status valid = FromDraco(hfdraco::ValidateStockEncodeOptions(out->stock));
    if (valid != HFDRACO_OK) return valid;
  }
  return HFDRACO_OK;
}

// ---- Conversions between handles and Draco geometry.

// As Draco's PLY reader builds a point cloud (one attribute per kind, identity mapping,
// positions, normals, colours in that order), so that encoding gives hfdraco_encoder's bytes.
template <typename T>
void AddAttribute(draco::GeometryAttribute::Type type, int components, draco::DataType data_type,
                  bool normalized, const T *values, draco::PointCloud *pc) {
  draco::GeometryAttribute va;
  va.Init(type, nullptr, static_cast<int8_t>(components), data_type, normalized,
          sizeof(T) * components, 0);
  const int id = pc->AddAttribute(va, true, pc->num_points());
  draco::PointAttribute *attribute = pc->attribute(id);
  for (uint32_t i = 0; i < pc->num_points(); ++i) {
    attribute->SetAttributeValue(draco::AttributeValueIndex(i), values + size_t(i) * components);
  }
}

std::unique_ptr<draco::PointCloud> ToDraco(const hfdraco_point_cloud &cloud) {
  auto pc = std::make_unique<draco::PointCloud>();
  pc->set_num_points(static_cast<uint32_t>(cloud.positions.size() / 3));
  AddAttribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32, false,
               cloud.positions.data(), pc.get());
  if (!cloud.normals.empty()) {
    AddAttribute(draco::GeometryAttribute::NORMAL, 3, draco::DT_FLOAT32, false,
                 cloud.normals.data(), pc.get());
  }
  if (cloud.color_components > 0) {
    AddAttribute(draco::GeometryAttribute::COLOR, cloud.color_components, draco::DT_UINT8, true,
                 cloud.colors.data(), pc.get());
  }
  return pc;
}

draco::Status CopyFloat3(const draco::PointCloud &pc, const draco::PointAttribute &attribute,
                         const char *what, std::vector<float> *out) {
  out->resize(size_t(pc.num_points()) * 3);
  for (draco::PointIndex i(0); i < pc.num_points(); ++i) {
    if (!attribute.ConvertValue<float>(attribute.mapped_index(i), 3,
                                       out->data() + size_t(i.value()) * 3)) {
      return draco::Status(draco::Status::DRACO_ERROR, std::string("cannot convert the ") + what +
                                                           " of point " +
                                                           std::to_string(i.value()));
    }
  }
  return draco::OkStatus();
}

draco::Status CopyColors(const draco::PointCloud &pc, const draco::PointAttribute &attribute,
                         hfdraco_point_cloud *out) {
  const int components = attribute.num_components() <= 3 ? 3 : 4;
  out->color_components = components;
  out->colors.assign(size_t(pc.num_points()) * components, 0);
  const bool is_float =
      attribute.data_type() == draco::DT_FLOAT32 || attribute.data_type() == draco::DT_FLOAT64;
  for (draco::PointIndex i(0); i < pc.num_points(); ++i) {
    uint8_t *dst = out->colors.data() + size_t(i.value()) * components;
    bool ok = true;
    if (is_float) {
      // Float colours are in [0, 1] by convention, normalized flag or not.
      double v[4] = {0, 0, 0, 0};
      ok = attribute.ConvertValue<double>(attribute.mapped_index(i),
                                          static_cast<int8_t>(components), v);
      for (int c = 0; ok && c < components; ++c) {
        const double x = std::isfinite(v[c]) ? std::min(1.0, std::max(0.0, v[c])) : 0.0;
        dst[c] = static_cast<uint8_t>(std::lround(x * 255.0));
      }
    } else {
      ok = attribute.ConvertValue<uint8_t>(attribute.mapped_index(i),
                                           static_cast<int8_t>(components), dst);
    }
    if (!ok) {
      return draco::Status(draco::Status::DRACO_ERROR,
                           "cannot convert the colour of point " + std::to_string(i.value()) +
                               " to 8 bits");
    }
  }
  return draco::OkStatus();
}

draco::Status FromDracoGeometry(const draco::PointCloud &pc, hfdraco_point_cloud *out) {
  const draco::PointAttribute *positions = pc.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (positions == nullptr) {
    return draco::Status(draco::Status::DRACO_ERROR, "the decoded geometry has no positions");
  }
  DRACO_RETURN_IF_ERROR(CopyFloat3(pc, *positions, "position", &out->positions));
  if (const draco::PointAttribute *normals =
          pc.GetNamedAttribute(draco::GeometryAttribute::NORMAL)) {
    DRACO_RETURN_IF_ERROR(CopyFloat3(pc, *normals, "normal", &out->normals));
  }
  if (const draco::PointAttribute *colors = pc.GetNamedAttribute(draco::GeometryAttribute::COLOR)) {
    DRACO_RETURN_IF_ERROR(CopyColors(pc, *colors, out));
  }
  if (const draco::Mesh *mesh = hfdraco::AsMesh(&pc)) {
    out->faces.resize(size_t(mesh->num_faces()) * 3);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f) {
      const draco::Mesh::Face &face = mesh->face(f);
      for (int c = 0; c < 3; ++c) out->faces[size_t(f.value()) * 3 + c] = face[c].value();
    }
  }
  return draco::OkStatus();
}

// The R, G, B (0..255) of each point's colour; empty for a cloud without colours.
hf::PointList ColourList(const hfdraco_point_cloud &cloud) {
  hf::PointList rgb;
  if (cloud.color_components <= 0) return rgb;
  const size_t stride = size_t(cloud.color_components);
  rgb.resize(cloud.colors.size() / stride);
  for (size_t i = 0; i < rgb.size(); ++i) {
    const uint8_t *c = cloud.colors.data() + i * stride;
    rgb[i] = hf::Vec3(double(c[0]), double(c[1]), double(c[2]));
  }
  return rgb;
}

hf::PointList ToPointList(const std::vector<float> &xyz) {
  hf::PointList points(xyz.size() / 3);
  for (size_t i = 0; i < points.size(); ++i) {
    points[i] = hf::Vec3(xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]);
  }
  return points;
}

// Formats a number the way a command line would carry it: integers without a fraction.
std::string NumberText(double value) {
  char text[64];
  if (std::isfinite(value) && value == std::floor(value) && std::fabs(value) < 1e15) {
    std::snprintf(text, sizeof(text), "%.0f", value);
  } else {
    std::snprintf(text, sizeof(text), "%.17g", value);
  }
  return text;
}

}  // namespace

extern "C" {

int hfdraco_c_api_version(void) { return HFDRACO_C_API_VERSION; }

const char *hfdraco_version(void) { return HFDRACO_VERSION_STRING; }

const char *hfdraco_last_error(void) { return last_error.c_str(); }

const char *hfdraco_status_name(hfdraco_status status) {
  switch (status) {
    case HFDRACO_OK: return "OK";
    case HFDRACO_ERROR: return "DRACO_ERROR";
    case HFDRACO_IO_ERROR: return "IO_ERROR";
    case HFDRACO_INVALID_PARAMETER: return "INVALID_PARAMETER";
    case HFDRACO_UNSUPPORTED_VERSION: return "UNSUPPORTED_VERSION";
    case HFDRACO_UNKNOWN_VERSION: return "UNKNOWN_VERSION";
    case HFDRACO_UNSUPPORTED_FEATURE: return "UNSUPPORTED_FEATURE";
    case HFDRACO_OUT_OF_MEMORY: return "OUT_OF_MEMORY";
  }
  return "UNKNOWN";
}

// ---- Point clouds.

hfdraco_status hfdraco_point_cloud_create(const float *positions, size_t num_points,
                                          hfdraco_point_cloud **out) {
  if (out == nullptr) return Invalid("hfdraco_point_cloud_create: out is NULL");
  *out = nullptr;
  return Guard([&]() -> hfdraco_status {
    if (num_points == 0) return Invalid("the input has no points");
    if (num_points > kMaxPoints) {
      return Invalid("too many points: " + std::to_string(num_points) + " (at most " +
                     std::to_string(kMaxPoints) + ")");
    }
    if (positions == nullptr) return Invalid("hfdraco_point_cloud_create: positions is NULL");
    size_t bad = 0;
    if (!AllFinite(positions, num_points * 3, &bad)) {
      return Invalid("point " + std::to_string(bad / 3) + " has a non-finite coordinate " +
                     std::to_string(positions[bad]));
    }
    auto cloud = std::make_unique<hfdraco_point_cloud>();
    cloud->positions.assign(positions, positions + num_points * 3);
    *out = cloud.release();
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_point_cloud_set_normals(hfdraco_point_cloud *cloud, const float *normals) {
  return Guard([&]() -> hfdraco_status {
    if (cloud == nullptr || normals == nullptr) {
      return Invalid("hfdraco_point_cloud_set_normals: NULL argument");
    }
    const size_t count = cloud->positions.size();
    size_t bad = 0;
    if (!AllFinite(normals, count, &bad)) {
      return Invalid("normal " + std::to_string(bad / 3) + " has a non-finite component " +
                     std::to_string(normals[bad]));
    }
    cloud->normals.assign(normals, normals + count);
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_point_cloud_set_colors(hfdraco_point_cloud *cloud, const uint8_t *colors,
                                              int components) {
  return Guard([&]() -> hfdraco_status {
    if (cloud == nullptr || colors == nullptr) {
      return Invalid("hfdraco_point_cloud_set_colors: NULL argument");
    }
    if (components != 3 && components != 4) {
      return Invalid("colours have 3 (RGB) or 4 (RGBA) components, not " +
                     std::to_string(components));
    }
    const size_t count = cloud->positions.size() / 3 * size_t(components);
    cloud->colors.assign(colors, colors + count);
    cloud->color_components = components;
    return HFDRACO_OK;
  });
}

void hfdraco_point_cloud_destroy(hfdraco_point_cloud *cloud) { delete cloud; }

size_t hfdraco_point_cloud_num_points(const hfdraco_point_cloud *cloud) {
  return cloud ? cloud->positions.size() / 3 : 0;
}
const float *hfdraco_point_cloud_positions(const hfdraco_point_cloud *cloud) {
  return cloud ? cloud->positions.data() : nullptr;
}
const float *hfdraco_point_cloud_normals(const hfdraco_point_cloud *cloud) {
  return cloud && !cloud->normals.empty() ? cloud->normals.data() : nullptr;
}
int hfdraco_point_cloud_color_components(const hfdraco_point_cloud *cloud) {
  return cloud ? cloud->color_components : 0;
}
const uint8_t *hfdraco_point_cloud_colors(const hfdraco_point_cloud *cloud) {
  return cloud && cloud->color_components > 0 ? cloud->colors.data() : nullptr;
}
size_t hfdraco_point_cloud_num_faces(const hfdraco_point_cloud *cloud) {
  return cloud ? cloud->faces.size() / 3 : 0;
}
const uint32_t *hfdraco_point_cloud_faces(const hfdraco_point_cloud *cloud) {
  return cloud && !cloud->faces.empty() ? cloud->faces.data() : nullptr;
}
const char *hfdraco_point_cloud_method(const hfdraco_point_cloud *cloud) {
  return cloud ? cloud->method.c_str() : "";
}

// ---- Options.

hfdraco_status hfdraco_encode_options_create(hfdraco_encode_options **out) {
  if (out == nullptr) return Invalid("hfdraco_encode_options_create: out is NULL");
  *out = nullptr;
  return Guard([&]() -> hfdraco_status {
    *out = new hfdraco_encode_options();
    return HFDRACO_OK;
  });
}

void hfdraco_encode_options_destroy(hfdraco_encode_options *options) { delete options; }

hfdraco_status hfdraco_encode_options_set_method(hfdraco_encode_options *options,
                                                 const char *method) {
  return Guard([&]() -> hfdraco_status {
    if (options == nullptr || method == nullptr) {
      return Invalid("hfdraco_encode_options_set_method: NULL argument");
    }
    const std::string name = method;
    hfdraco::StockMethod stock;
    if (name != kHeightField && name != "draco" &&
        !(hfdraco::ParseStockMethod(name, &stock) && stock != hfdraco::StockMethod::kEdgebreaker)) {
      return Invalid("method must be heightfield, kd_tree, sequential or draco, not '" + name +
                     "'");
    }
    options->method = name;
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_encode_options_set(hfdraco_encode_options *options, const char *key,
                                          const char *value) {
  return Guard([&]() -> hfdraco_status {
    if (options == nullptr || key == nullptr || value == nullptr) {
      return Invalid("hfdraco_encode_options_set: NULL argument");
    }
    const hfdraco_status checked = CheckOption(key, value);
    if (checked != HFDRACO_OK) return checked;
    options->values[key] = value;
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_encode_options_set_number(hfdraco_encode_options *options, const char *key,
                                                 double value) {
  return Guard([&]() -> hfdraco_status {
    if (options == nullptr || key == nullptr) {
      return Invalid("hfdraco_encode_options_set_number: NULL argument");
    }
    const std::string text = NumberText(value);
    const hfdraco_status checked = CheckOption(key, text);
    if (checked != HFDRACO_OK) return checked;
    options->values[key] = text;
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_encode_options_set_color_codec(hfdraco_encode_options *options,
                                                     hfdraco_color_codec codec) {
  return Guard([&]() -> hfdraco_status {
    if (options == nullptr) {
      return Invalid("hfdraco_encode_options_set_color_codec: options is NULL");
    }
    // Read as an int: a C caller may pass any int, which C++ does not allow in an enum whose
    // values are 0 and 1 (the sanitizers' enum check would flag a plain load).
    int value = 0;
    static_assert(sizeof(value) == sizeof(codec), "hfdraco_color_codec is int-sized");
    std::memcpy(&value, &codec, sizeof(value));
    if (value != HFDRACO_COLOR_HEIGHTFIELD && value != HFDRACO_COLOR_DRACO) {
      return Invalid("color codec must be HFDRACO_COLOR_HEIGHTFIELD (0) or HFDRACO_COLOR_DRACO "
                     "(1), not " + std::to_string(value));
    }
    options->values["color_codec"] = value == HFDRACO_COLOR_DRACO ? "draco" : kHeightField;
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_encode_options_set_log(hfdraco_encode_options *options,
                                              hfdraco_log_function log, void *user_data) {
  if (options == nullptr) return Invalid("hfdraco_encode_options_set_log: options is NULL");
  options->log = log;
  options->log_user_data = user_data;
  last_error.clear();
  return HFDRACO_OK;
}

// ---- Reports.

size_t hfdraco_report_num_entries(const hfdraco_report *report) {
  return report ? report->entries.size() : 0;
}
const char *hfdraco_report_key(const hfdraco_report *report, size_t index) {
  if (report == nullptr || index >= report->entries.size()) return nullptr;
  return report->entries[index].first.c_str();
}
double hfdraco_report_value(const hfdraco_report *report, size_t index) {
  if (report == nullptr || index >= report->entries.size()) {
    return std::numeric_limits<double>::quiet_NaN();
  }
  return report->entries[index].second;
}
hfdraco_status hfdraco_report_get(const hfdraco_report *report, const char *key, double *value) {
  return Guard([&]() -> hfdraco_status {
    if (report == nullptr || key == nullptr || value == nullptr) {
      return Invalid("hfdraco_report_get: NULL argument");
    }
    for (const auto &[name, v] : report->entries) {
      if (name == key) {
        *value = v;
        return HFDRACO_OK;
      }
    }
    return Invalid(std::string("the report has no entry '") + key + "'");
  });
}
const char *hfdraco_report_text(const hfdraco_report *report) {
  return report ? report->text.c_str() : "";
}
void hfdraco_report_destroy(hfdraco_report *report) { delete report; }

// ---- Buffers, encoding, decoding.

const uint8_t *hfdraco_buffer_data(const hfdraco_buffer *buffer) {
  return buffer ? buffer->bytes.data() : nullptr;
}
size_t hfdraco_buffer_size(const hfdraco_buffer *buffer) {
  return buffer ? buffer->bytes.size() : 0;
}
void hfdraco_buffer_destroy(hfdraco_buffer *buffer) { delete buffer; }

hfdraco_status hfdraco_encode(const hfdraco_point_cloud *cloud,
                              const hfdraco_encode_options *options, hfdraco_buffer **out,
                              hfdraco_report **report) {
  if (out == nullptr) return Invalid("hfdraco_encode: out is NULL");
  *out = nullptr;
  if (report) *report = nullptr;
  return Guard([&]() -> hfdraco_status {
    if (cloud == nullptr) return Invalid("hfdraco_encode: cloud is NULL");
    const hfdraco_encode_options defaults;
    const hfdraco_encode_options &in = options ? *options : defaults;
    ResolvedOptions resolved;
    const hfdraco_status resolved_status = ResolveOptions(in, &resolved);
    if (resolved_status != HFDRACO_OK) return resolved_status;

    std::unique_ptr<draco::PointCloud> geometry = ToDraco(*cloud);
    const size_t input_points = geometry->num_points();
    hfdraco_status status = FromDraco(hfdraco::ValidateInputGeometry(*geometry));
    if (status != HFDRACO_OK) return status;

    auto result = std::make_unique<hfdraco_report>();
    auto add = [&result](const char *key, double value) { result->entries.emplace_back(key, value); };
    draco::EncoderBuffer buffer;
    if (resolved.heightfield) {
      std::mutex log_mutex;
      if (in.log != nullptr) {
        resolved.heightfield_options.log = [&in, &log_mutex](const std::string &line) {
          std::lock_guard<std::mutex> lock(log_mutex);
          in.log(line.c_str(), in.log_user_data);
        };
      }
      hfdraco::HeightFieldEncodeReport r;
      status = FromDraco(
          hfdraco::EncodeHeightField(*geometry, resolved.heightfield_options, &buffer, &r));
      if (status != HFDRACO_OK) return status;
      add("output_points", double(r.output_points));
      add("patches", double(r.patches));
      add("container_bits", double(r.container_bits));
      add("stream_header_bits", double(r.stream_header_bits));
      add("patch_header_bits", double(r.patch_header_bits));
      add("mask_bits", double(r.mask_bits));
      add("layer_bits", double(r.layer_bits));
      add("layer_points", double(r.layer_points));
      add("uncovered_points", double(r.uncovered_points));
      add("wavelet_header_bits", double(r.wavelet_header_bits));
      add("wavelet_bits", double(r.wavelet_bits));
      add("target_bits_per_point", r.target_bits_per_point);
      add("target_met", r.target_met ? 1.0 : 0.0);
      add("measured_e_rms_units", r.measured_e_rms_units);
      add("estimated_height_rms_units", r.estimated_height_rms_units);
      add("bbox_diagonal", r.bbox_diagonal);
      add("colour_coded", r.colour_coded ? 1.0 : 0.0);
      add("colour_bits", double(r.colour_bits));
      add("colour_layer_bits", double(r.colour_layer_bits));
      add("colour_coding_mse", r.colour_coding_mse);
      add("colour_resampling_mse", r.colour_resampling_mse);
      for (const auto &[stage, seconds] : r.stage_seconds) {
        result->entries.emplace_back("seconds." + stage, seconds);
      }
      result->text = r.geometry_report;
    } else {
      hfdraco::StockEncodeReport r;
      status = FromDraco(hfdraco::StockEncode(resolved.stock, geometry.get(), &buffer, &r));
      if (status != HFDRACO_OK) return status;
      add("normals_deleted", r.normals_deleted ? 1.0 : 0.0);
      add("generic_deleted", r.generic_deleted ? 1.0 : 0.0);
    }
    add("input_points", double(input_points));
    add("file_bytes", double(buffer.size()));
    add("bits_per_point", 8.0 * double(buffer.size()) / double(input_points));

    auto bytes = std::make_unique<hfdraco_buffer>();
    bytes->bytes.assign(buffer.data(), buffer.data() + buffer.size());
    *out = bytes.release();
    if (report) *report = result.release();
    return HFDRACO_OK;
  });
}

hfdraco_status hfdraco_decode(const void *data, size_t size, hfdraco_point_cloud **out) {
  if (out == nullptr) return Invalid("hfdraco_decode: out is NULL");
  *out = nullptr;
  return Guard([&]() -> hfdraco_status {
    if (data == nullptr && size > 0) return Invalid("hfdraco_decode: data is NULL");
    if (size == 0) return Invalid("the input is empty (0 bytes)");
    const char *bytes = static_cast<const char *>(data);
    draco::DecoderBuffer header_buffer;
    header_buffer.Init(bytes, size);
    auto header = hfdraco::ReadDracoHeader(header_buffer);
    if (!header.ok()) return FromDraco(header.status());
    auto decoded = hfdraco::DecodeBuffer(bytes, size);
    if (!decoded.ok()) return FromDraco(decoded.status());
    const std::unique_ptr<draco::PointCloud> geometry = std::move(decoded).value();
    auto cloud = std::make_unique<hfdraco_point_cloud>();
    cloud->method = header.value().MethodName();
    const hfdraco_status status = FromDraco(FromDracoGeometry(*geometry, cloud.get()));
    if (status != HFDRACO_OK) return status;
    *out = cloud.release();
    return HFDRACO_OK;
  });
}

// ---- Metrics.

hfdraco_status hfdraco_compute_metrics(const hfdraco_point_cloud *original,
                                       const hfdraco_point_cloud *decoded, int threads, int flags,
                                       hfdraco_report **out) {
  if (out == nullptr) return Invalid("hfdraco_compute_metrics: out is NULL");
  *out = nullptr;
  return Guard([&]() -> hfdraco_status {
    if (original == nullptr || decoded == nullptr) {
      return Invalid("hfdraco_compute_metrics: NULL point cloud");
    }
    if ((flags & ~HFDRACO_METRICS_RAW_POINTS) != 0) {
      return Invalid("hfdraco_compute_metrics: unknown flags " + std::to_string(flags));
    }
    const hf::PointList original_points = ToPointList(original->positions);
    const hf::PointList decoded_points = ToPointList(decoded->positions);
    const hf::PointList original_normals = ToPointList(original->normals);
    const hf::PointList decoded_normals = ToPointList(decoded->normals);
    hf::MetricsOptions options;
    options.threads = threads;
    if (flags & HFDRACO_METRICS_RAW_POINTS) options.mls_sampling = hf::MlsSampling::kRawPoints;
    if (!original_normals.empty()) options.original_normals = &original_normals;
    if (!decoded_normals.empty()) options.decoded_normals = &decoded_normals;
    const hf::StatusOr<hf::GeometryErrors> computed =
        hf::ComputeGeometryErrors(original_points, decoded_points, options);
    if (!computed.ok()) return Invalid(computed.status().message());
    const hf::GeometryErrors &e = computed.value();
    auto report = std::make_unique<hfdraco_report>();
    auto add = [&report](const char *key, double value) { report->entries.emplace_back(key, value); };
    add("bbox_diagonal", e.bbox_diagonal);
    add("original_points", double(e.original_points));
    add("decoded_points", double(e.decoded_points));
    add("rms_decoded_to_original", e.rms_decoded_to_original);
    add("rms_original_to_decoded", e.rms_original_to_decoded);
    add("e_rms", e.e_rms);
    add("e_units", e.e_units);
    add("psnr", e.psnr);
    add("mls_failures_decoded", double(e.mls_failures_decoded));
    add("mls_failures_original", double(e.mls_failures_original));
    add("d1_mse_decoded_to_original", e.d1_mse_decoded_to_original);
    add("d1_mse_original_to_decoded", e.d1_mse_original_to_decoded);
    add("d1_rms", e.d1_rms);
    add("d1_psnr", e.d1_psnr);
    add("d2_mse_decoded_to_original", e.d2_mse_decoded_to_original);
    add("d2_mse_original_to_decoded", e.d2_mse_original_to_decoded);
    add("d2_rms", e.d2_rms);
    add("d2_psnr", e.d2_psnr);
    add("hausdorff", e.hausdorff);
    add("hausdorff_decoded_to_original", e.hausdorff_decoded_to_original);
    add("hausdorff_original_to_decoded", e.hausdorff_original_to_decoded);
    // Colours, as hfdraco_metrics -json names them.
    const hf::PointList original_rgb = ColourList(*original);
    const hf::PointList decoded_rgb = ColourList(*decoded);
    static const char *const kChannels[3] = {"y", "cb", "cr"};
    const int colour_threads = threads > 0 ? threads : 0;
    if (!original_rgb.empty() && !decoded_rgb.empty()) {
      const hf::StatusOr<hf::ColourErrors> colour = hf::ComputeColourErrors(
          original_points, original_rgb, decoded_points, decoded_rgb, colour_threads);
      if (!colour.ok()) return Invalid(colour.status().message());
      const hf::ColourErrors &c = colour.value();
      for (int k = 0; k < 3; ++k) {
        const std::string channel = kChannels[k];
        report->entries.emplace_back("color_mse_" + channel + "_decoded_to_original",
                                     c.mse_decoded_to_original[k]);
        report->entries.emplace_back("color_mse_" + channel + "_original_to_decoded",
                                     c.mse_original_to_decoded[k]);
        report->entries.emplace_back("color_psnr_" + channel, c.psnr[k]);
      }
    }
    if (!original_rgb.empty()) {
      const hf::StatusOr<hf::ColourErrors> bound = hf::ComputeExactColourBound(
          original_points, original_rgb, decoded_points, colour_threads);
      if (!bound.ok()) return Invalid(bound.status().message());
      for (int k = 0; k < 3; ++k) {
        report->entries.emplace_back(std::string("color_bound_psnr_") + kChannels[k],
                                     bound.value().psnr[k]);
      }
    }
    *out = report.release();
    return HFDRACO_OK;
  });
}

}  // extern "C"

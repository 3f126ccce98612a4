#include "draco_ext/las_reader.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

#include "draco/attributes/geometry_attribute.h"
#include "draco/metadata/geometry_metadata.h"

namespace hfdraco {
namespace {

// Public header layout (LAS 1.4 R15, table 3); 1.0-1.2 end at 227, 1.3 at 235, 1.4 at 375.
constexpr size_t kVersionMajorAt = 24;
constexpr size_t kVersionMinorAt = 25;
constexpr size_t kHeaderSizeAt = 94;
constexpr size_t kPointDataOffsetAt = 96;
constexpr size_t kNumVlrsAt = 100;
constexpr size_t kPointFormatAt = 104;
constexpr size_t kRecordLengthAt = 105;
constexpr size_t kLegacyPointCountAt = 107;
constexpr size_t kScaleAt = 131;
constexpr size_t kOffsetAt = 155;
constexpr size_t kPointCount64At = 247;
constexpr size_t kHeaderSize12 = 227;
constexpr size_t kHeaderSize13 = 235;
constexpr size_t kHeaderSize14 = 375;
constexpr size_t kVlrHeaderSize = 54;

// The smallest record of each point format 0-10 (the header's record length may be larger:
// "extra bytes" after the standard fields).
constexpr int kBaseRecordLength[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
constexpr int kMaxPointFormat = 10;
// Where RGB starts in the record, or -1.
constexpr int kRgbAt[] = {-1, -1, 20, 28, -1, 28, -1, 30, 30, -1, 30};

uint16_t U16(const char *p) {
  uint8_t b[2];
  std::memcpy(b, p, 2);
  return static_cast<uint16_t>(b[0] | (b[1] << 8));
}
uint32_t U32(const char *p) {
  uint8_t b[4];
  std::memcpy(b, p, 4);
  return static_cast<uint32_t>(b[0]) | (static_cast<uint32_t>(b[1]) << 8) |
         (static_cast<uint32_t>(b[2]) << 16) | (static_cast<uint32_t>(b[3]) << 24);
}
uint64_t U64(const char *p) {
  return static_cast<uint64_t>(U32(p)) | (static_cast<uint64_t>(U32(p + 4)) << 32);
}
int32_t I32(const char *p) {
  const uint32_t u = U32(p);
  int32_t v;
  std::memcpy(&v, &u, 4);
  return v;
}
double F64(const char *p) {
  const uint64_t u = U64(p);
  double v;
  std::memcpy(&v, &u, 8);
  return v;
}

std::string Format(double value) {
  std::ostringstream out;
  out.precision(15);
  out << value;
  return out.str();
}

constexpr char kLazMessage[] =
    "LAZ (compressed LAS) is not supported: decompress it with laszip first "
    "(laszip -i in.laz -o out.las) and read the .las";

}  // namespace

bool HasLasSignature(const char *data, size_t size) {
  return size >= 4 && std::memcmp(data, "LASF", 4) == 0;
}

bool FileHasLasSignature(const std::string &path) {
  std::ifstream in(path, std::ios::binary);
  char magic[4] = {};
  in.read(magic, sizeof(magic));
  return in.gcount() == sizeof(magic) && HasLasSignature(magic, sizeof(magic));
}

draco::Status ParseLasHeader(const char *data, size_t data_size, uint64_t size,
                             const std::string &name, LasReadInfo *info_out,
                             uint64_t *point_data_offset_out) {
  const std::string where = "LAS file '" + name + "': ";
  auto error = [&where](const std::string &message) {
    return draco::Status(draco::Status::IO_ERROR, where + message);
  };
  auto unsupported = [&where](const std::string &message) {
    return draco::Status(draco::Status::UNSUPPORTED_FEATURE, where + message);
  };
  LasReadInfo info;

  if (!HasLasSignature(data, data_size)) return error("no LAS signature \"LASF\" at the start");
  if (size < kHeaderSize12 || data_size < kHeaderSize12) {
    return error("the file has " + std::to_string(size) +
                 " bytes, fewer than a LAS header (227)");
  }
  info.version_major = static_cast<uint8_t>(data[kVersionMajorAt]);
  info.version_minor = static_cast<uint8_t>(data[kVersionMinorAt]);
  const std::string version =
      std::to_string(info.version_major) + "." + std::to_string(info.version_minor);
  if (info.version_major != 1 || info.version_minor > 4) {
    return unsupported("LAS version " + version + " is not supported (1.0 to 1.4 are)");
  }
  const size_t header_size = U16(data + kHeaderSizeAt);
  const size_t required_header = info.version_minor >= 4   ? kHeaderSize14
                                 : info.version_minor == 3 ? kHeaderSize13
                                                           : kHeaderSize12;
  if (header_size < required_header) {
    return error("header size " + std::to_string(header_size) + " is too small for LAS " +
                 version + " (at least " + std::to_string(required_header) + " bytes)");
  }
  if (header_size > size) {
    return error("header size " + std::to_string(header_size) + " is past the end of the file (" +
                 std::to_string(size) + " bytes)");
  }
  if (data_size < std::min<uint64_t>(size, header_size)) {
    return error("the header could not be read");
  }
  const uint64_t point_data_offset = U32(data + kPointDataOffsetAt);
  if (point_data_offset < header_size) {
    return error("offset to point data " + std::to_string(point_data_offset) +
                 " is inside the header (" + std::to_string(header_size) + " bytes)");
  }
  if (point_data_offset > size) {
    return error("offset to point data " + std::to_string(point_data_offset) +
                 " is past the end of the file (" + std::to_string(size) + " bytes)");
  }

  const uint8_t format_byte = static_cast<uint8_t>(data[kPointFormatAt]);
  if ((format_byte & 0xC0) != 0) return unsupported(kLazMessage);
  // The laszip VLR ("laszip encoded", record 22204) also marks LAZ; walk the VLRs (bounded by
  // the point data offset) to look for it.
  {
    const uint32_t num_vlrs = U32(data + kNumVlrsAt);
    uint64_t at = header_size;
    const uint64_t vlr_end = std::min<uint64_t>(point_data_offset, data_size);
    for (uint32_t v = 0; v < num_vlrs && at + kVlrHeaderSize <= vlr_end; ++v) {
      const char *vlr = data + at;
      char user_id[17] = {};
      std::memcpy(user_id, vlr + 2, 16);
      if (std::strcmp(user_id, "laszip encoded") == 0 && U16(vlr + 18) == 22204) {
        return unsupported(kLazMessage);
      }
      at += kVlrHeaderSize + U16(vlr + 20);
    }
  }
  info.point_format = format_byte;
  if (info.point_format > kMaxPointFormat) {
    return unsupported("unknown point data record format " + std::to_string(info.point_format) +
                       " (LAS 1.4 defines 0 to 10)");
  }
  info.record_length = U16(data + kRecordLengthAt);
  const int base_length = kBaseRecordLength[info.point_format];
  if (info.record_length < base_length) {
    return error("point record length " + std::to_string(info.record_length) +
                 " is smaller than point format " + std::to_string(info.point_format) +
                 " needs (" + std::to_string(base_length) + " bytes)");
  }

  const uint64_t legacy_count = U32(data + kLegacyPointCountAt);
  info.num_points = legacy_count;
  if (info.version_minor >= 4) {
    const uint64_t count64 = U64(data + kPointCount64At);
    if (count64 != 0) {
      // The legacy count must be 0 or equal (writers may put 0 or 2^32-1 there beyond 32 bits).
      if (legacy_count != 0 && legacy_count != count64 && count64 <= 0xFFFFFFFFull) {
        return error("the legacy point count (" + std::to_string(legacy_count) +
                     ") and the 64-bit point count (" + std::to_string(count64) + ") differ");
      }
      info.num_points = count64;
    }
  }
  if (info.num_points == 0) return error("the header says the file has no points");
  // Draco indexes points with uint32; and the records must all be in the file.
  const uint64_t available = (size - point_data_offset) / static_cast<uint64_t>(info.record_length);
  if (info.num_points > available) {
    return error("truncated: the header announces " + std::to_string(info.num_points) +
                 " points of " + std::to_string(info.record_length) + " bytes from byte " +
                 std::to_string(point_data_offset) + ", but the file has " +
                 std::to_string(size) + " bytes (room for " + std::to_string(available) +
                 " points)");
  }

  static const char *kAxis[3] = {"X", "Y", "Z"};
  for (int c = 0; c < 3; ++c) {
    info.scale[c] = F64(data + kScaleAt + 8 * c);
    info.offset[c] = F64(data + kOffsetAt + 8 * c);
    if (!std::isfinite(info.scale[c]) || info.scale[c] <= 0) {
      return error(std::string(kAxis[c]) + " scale factor " + Format(info.scale[c]) +
                   " is not a positive number");
    }
    if (!std::isfinite(info.offset[c])) {
      return error(std::string(kAxis[c]) + " offset " + Format(info.offset[c]) +
                   " is not finite");
    }
  }

  *info_out = std::move(info);
  *point_data_offset_out = point_data_offset;
  return draco::OkStatus();
}

int LasRgbOffset(int point_format) {
  return point_format >= 0 && point_format <= kMaxPointFormat ? kRgbAt[point_format] : -1;
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> ReadLasFromBuffer(const char *data,
                                                                      size_t size,
                                                                      const std::string &name,
                                                                      LasReadInfo *info_out) {
  const std::string where = "LAS file '" + name + "': ";
  auto unsupported = [&where](const std::string &message) {
    return draco::Status(draco::Status::UNSUPPORTED_FEATURE, where + message);
  };
  LasReadInfo info;
  uint64_t point_data_offset = 0;
  DRACO_RETURN_IF_ERROR(ParseLasHeader(data, size, size, name, &info, &point_data_offset));
  if (info.num_points > static_cast<uint64_t>(std::numeric_limits<int32_t>::max())) {
    return unsupported(std::to_string(info.num_points) +
                       " points are more than a Draco point cloud holds");
  }
  const int base_length = kBaseRecordLength[info.point_format];
  static const char *kAxis[3] = {"X", "Y", "Z"};
  const std::string version =
      std::to_string(info.version_major) + "." + std::to_string(info.version_minor);

  const uint32_t n = static_cast<uint32_t>(info.num_points);
  const char *records = data + point_data_offset;
  auto record = [&](uint32_t i) { return records + static_cast<size_t>(i) * info.record_length; };

  // Origin: the smallest integer coordinate of the records on each axis, so that re-centred
  // positions are small multiples of the scale.
  int32_t min_int[3], max_int[3];
  for (int c = 0; c < 3; ++c) {
    min_int[c] = std::numeric_limits<int32_t>::max();
    max_int[c] = std::numeric_limits<int32_t>::min();
  }
  for (uint32_t i = 0; i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      const int32_t v = I32(record(i) + 4 * c);
      if (v < min_int[c]) min_int[c] = v;
      if (v > max_int[c]) max_int[c] = v;
    }
  }
  for (int c = 0; c < 3; ++c) {
    info.origin[c] = info.offset[c] + static_cast<double>(min_int[c]) * info.scale[c];
  }

  auto pc = std::make_unique<draco::PointCloud>();
  pc->set_num_points(n);
  auto add_attribute = [&](draco::GeometryAttribute::Type type, int components,
                           draco::DataType data_type, bool normalized) {
    draco::GeometryAttribute ga;
    ga.Init(type, nullptr, static_cast<int8_t>(components), data_type, normalized,
            static_cast<int64_t>(components * draco::DataTypeLength(data_type)), 0);
    return pc->AddAttribute(ga, true, n);
  };

  const int position_id = add_attribute(draco::GeometryAttribute::POSITION, 3, draco::DT_FLOAT32,
                                        false);
  draco::PointAttribute *positions = pc->attribute(position_id);
  for (uint32_t i = 0; i < n; ++i) {
    float p[3];
    for (int c = 0; c < 3; ++c) {
      const int64_t steps = static_cast<int64_t>(I32(record(i) + 4 * c)) - min_int[c];
      p[c] = static_cast<float>(static_cast<double>(steps) * info.scale[c]);
    }
    positions->SetAttributeValue(draco::AttributeValueIndex(i), p);
  }

  const int rgb_at = kRgbAt[info.point_format];
  if (rgb_at >= 0) {
    info.has_color = true;
    for (uint32_t i = 0; i < n && !info.color_16bit; ++i) {
      for (int c = 0; c < 3; ++c) {
        if (U16(record(i) + rgb_at + 2 * c) > 255) info.color_16bit = true;
      }
    }
    const int color_id =
        add_attribute(draco::GeometryAttribute::COLOR, 3, draco::DT_UINT8, true);
    draco::PointAttribute *colors = pc->attribute(color_id);
    const int shift = info.color_16bit ? 8 : 0;
    for (uint32_t i = 0; i < n; ++i) {
      uint8_t rgb[3];
      for (int c = 0; c < 3; ++c) {
        rgb[c] = static_cast<uint8_t>(U16(record(i) + rgb_at + 2 * c) >> shift);
      }
      colors->SetAttributeValue(draco::AttributeValueIndex(i), rgb);
    }
  }

  const int intensity_id = add_attribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT16,
                                         false);
  const int class_id = add_attribute(draco::GeometryAttribute::GENERIC, 1, draco::DT_UINT8, false);
  draco::PointAttribute *intensity = pc->attribute(intensity_id);
  draco::PointAttribute *classification = pc->attribute(class_id);
  const bool legacy_format = info.point_format <= 5;
  for (uint32_t i = 0; i < n; ++i) {
    const uint16_t value = U16(record(i) + 12);
    intensity->SetAttributeValue(draco::AttributeValueIndex(i), &value);
    const uint8_t class_byte = static_cast<uint8_t>(record(i)[legacy_format ? 15 : 16]);
    const uint8_t cls = legacy_format ? static_cast<uint8_t>(class_byte & 0x1F) : class_byte;
    classification->SetAttributeValue(draco::AttributeValueIndex(i), &cls);
  }

  auto metadata = std::make_unique<draco::GeometryMetadata>();
  metadata->AddEntryDoubleArray(kLasOriginMetadataKey,
                                {info.origin[0], info.origin[1], info.origin[2]});
  pc->AddMetadata(std::move(metadata));
  for (const auto &[id, label] : {std::pair<int, const char *>{intensity_id, "intensity"},
                                  std::pair<int, const char *>{class_id, "classification"}}) {
    auto attribute_metadata = std::make_unique<draco::AttributeMetadata>();
    attribute_metadata->AddEntryString(kLasAttributeNameKey, label);
    pc->AddAttributeMetadata(id, std::move(attribute_metadata));
  }

  // Notes for the tools' reports.
  info.notes.push_back("LAS " + version + ", point format " + std::to_string(info.point_format) +
                       ", " + std::to_string(n) + " points of " +
                       std::to_string(info.record_length) + " bytes, scale (" +
                       Format(info.scale[0]) + ", " + Format(info.scale[1]) + ", " +
                       Format(info.scale[2]) + ")");
  info.notes.push_back("positions re-centred: origin (" + Format(info.origin[0]) + ", " +
                       Format(info.origin[1]) + ", " + Format(info.origin[2]) +
                       ") subtracted (metadata '" + kLasOriginMetadataKey +
                       "'); add it back for georeferenced coordinates");
  for (int c = 0; c < 3; ++c) {
    const double steps = static_cast<double>(max_int[c]) - static_cast<double>(min_int[c]);
    if (steps > 16777216.0) {
      info.notes.push_back(std::string("warning: the ") + kAxis[c] + " extent is " +
                           Format(steps) + " steps of the scale, more than float32 keeps " +
                           "exactly (2^24): positions are rounded");
    }
  }
  std::string read = "read: positions";
  if (info.has_color) {
    read += info.color_16bit ? ", RGB (16-bit, high byte kept)"
                             : ", RGB (8-bit values in 16-bit fields, kept)";
  }
  read += ", intensity and classification (GENERIC attributes)";
  info.notes.push_back(read);
  std::string skipped = "skipped: returns, scan angle, user data, point source ID";
  if (info.point_format == 1 || info.point_format >= 3) skipped += ", GPS time";
  if (info.point_format == 8 || info.point_format == 10) skipped += ", NIR";
  if (info.point_format == 4 || info.point_format == 5 || info.point_format >= 9) {
    skipped += ", waveform packets";
  }
  if (info.record_length > base_length) {
    skipped += ", " + std::to_string(info.record_length - base_length) + " extra bytes per point";
  }
  info.notes.push_back(skipped);

  if (info_out != nullptr) *info_out = std::move(info);
  return std::unique_ptr<draco::PointCloud>(std::move(pc));
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> ReadLasFile(const std::string &path,
                                                                LasReadInfo *info) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) {
    return draco::Status(draco::Status::IO_ERROR, "cannot open LAS file '" + path + "'");
  }
  const std::streamoff size = in.tellg();
  if (size <= 0) {
    return draco::Status(draco::Status::IO_ERROR, "LAS file '" + path + "' is empty");
  }
  std::vector<char> bytes(static_cast<size_t>(size));
  in.seekg(0);
  in.read(bytes.data(), size);
  if (in.gcount() != size) {
    return draco::Status(draco::Status::IO_ERROR, "cannot read LAS file '" + path + "'");
  }
  return ReadLasFromBuffer(bytes.data(), bytes.size(), path, info);
}

bool GetLasOrigin(const draco::PointCloud &pc, double origin[3]) {
  const draco::GeometryMetadata *metadata = pc.GetMetadata();
  if (metadata == nullptr) return false;
  std::vector<double> values;
  if (!metadata->GetEntryDoubleArray(kLasOriginMetadataKey, &values) || values.size() != 3) {
    return false;
  }
  for (int c = 0; c < 3; ++c) origin[c] = values[c];
  return true;
}

}  // namespace hfdraco

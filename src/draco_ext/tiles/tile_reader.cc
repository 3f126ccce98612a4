#include "draco_ext/tiles/tile_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>

#include "draco_ext/geometry_io.h"
#include "draco_ext/las_reader.h"

namespace hfdraco {
namespace {

draco::Status IoError(const std::string &message) {
  return draco::Status(draco::Status::IO_ERROR, message);
}

// A FILE* closed on destruction; large reads go through a big stdio buffer.
struct File {
  FILE *f = nullptr;
  ~File() {
    if (f != nullptr) std::fclose(f);
  }
  // Opens `path` for reading with a 1 MiB buffer; `kind` names the format in the error.
  draco::Status Open(const std::string &path, const char *kind) {
    f = std::fopen(path.c_str(), "rb");
    if (f == nullptr) return IoError(std::string("cannot open ") + kind + " file '" + path + "'");
    std::setvbuf(f, nullptr, _IOFBF, 1 << 20);
    return draco::OkStatus();
  }
};

uint64_t FileSizeOf(FILE *f) {
  if (std::fseek(f, 0, SEEK_END) != 0) return 0;
  const long size = std::ftell(f);
  std::fseek(f, 0, SEEK_SET);
  return size < 0 ? 0 : static_cast<uint64_t>(size);
}

// ---------------------------------------------------------------------------------------- PLY

enum class PlyType { kInt8, kUint8, kInt16, kUint16, kInt32, kUint32, kFloat32, kFloat64 };

bool ParsePlyType(const std::string &name, PlyType *type, int *size) {
  struct Entry {
    const char *name;
    PlyType type;
    int size;
  };
  static const Entry kTypes[] = {
      {"char", PlyType::kInt8, 1},     {"int8", PlyType::kInt8, 1},
      {"uchar", PlyType::kUint8, 1},   {"uint8", PlyType::kUint8, 1},
      {"short", PlyType::kInt16, 2},   {"int16", PlyType::kInt16, 2},
      {"ushort", PlyType::kUint16, 2}, {"uint16", PlyType::kUint16, 2},
      {"int", PlyType::kInt32, 4},     {"int32", PlyType::kInt32, 4},
      {"uint", PlyType::kUint32, 4},   {"uint32", PlyType::kUint32, 4},
      {"float", PlyType::kFloat32, 4}, {"float32", PlyType::kFloat32, 4},
      {"double", PlyType::kFloat64, 8}, {"float64", PlyType::kFloat64, 8},
  };
  for (const Entry &e : kTypes) {
    if (name == e.name) {
      *type = e.type;
      *size = e.size;
      return true;
    }
  }
  return false;
}

double ReadBinaryValue(const uint8_t *p, PlyType type) {
  switch (type) {
    case PlyType::kInt8: return static_cast<int8_t>(p[0]);
    case PlyType::kUint8: return p[0];
    case PlyType::kInt16: { int16_t v; std::memcpy(&v, p, 2); return v; }
    case PlyType::kUint16: { uint16_t v; std::memcpy(&v, p, 2); return v; }
    case PlyType::kInt32: { int32_t v; std::memcpy(&v, p, 4); return v; }
    case PlyType::kUint32: { uint32_t v; std::memcpy(&v, p, 4); return v; }
    case PlyType::kFloat32: { float v; std::memcpy(&v, p, 4); return v; }
    case PlyType::kFloat64: { double v; std::memcpy(&v, p, 8); return v; }
  }
  return 0;
}

// A colour channel of any PLY type as 8 bits.
uint8_t ToColourByte(double value, PlyType type) {
  double v = value;
  if (type == PlyType::kFloat32 || type == PlyType::kFloat64) v = value * 255.0;
  if (type == PlyType::kUint16 || type == PlyType::kInt16) v = value / 257.0;
  if (!(v >= 0)) v = 0;  // NaN too
  if (v > 255) v = 255;
  return static_cast<uint8_t>(std::lround(v));
}

struct PlyProperty {
  std::string name;
  PlyType type = PlyType::kFloat32;
  int size = 4;
  int offset = 0;  // in a binary record
};

class PlyStream : public PointStream {
 public:
  static draco::StatusOr<std::unique_ptr<PointStream>> Open(const std::string &path) {
    std::unique_ptr<PlyStream> s(new PlyStream());
    s->path_ = path;
    DRACO_RETURN_IF_ERROR(s->file_.Open(path, "PLY"));
    s->file_size_ = FileSizeOf(s->file_.f);
    DRACO_RETURN_IF_ERROR(s->ParseHeader());
    // The origin (double coordinates): the floor of the first vertex.
    if (s->double_coordinates_ && s->declared_points_ > 0) {
      std::vector<StreamPoint> first;
      DRACO_RETURN_IF_ERROR(s->Read(1, &first));
      if (!first.empty()) {
        for (int c = 0; c < 3; ++c) s->origin_[c] = std::floor(first[0].position[c]);
      }
      DRACO_RETURN_IF_ERROR(s->Rewind());
    }
    return std::unique_ptr<PointStream>(std::move(s));
  }

  draco::Status Rewind() override {
    if (std::fseek(file_.f, static_cast<long>(data_start_), SEEK_SET) != 0) {
      return Error("cannot seek to the vertex data");
    }
    next_ = 0;
    return draco::OkStatus();
  }

  draco::Status Read(size_t max_points, std::vector<StreamPoint> *out) override {
    out->clear();
    const uint64_t n = std::min<uint64_t>(max_points, declared_points_ - next_);
    if (n == 0) return draco::OkStatus();
    out->resize(n);
    if (binary_) {
      buffer_.resize(n * record_size_);
      const size_t got = std::fread(buffer_.data(), 1, buffer_.size(), file_.f);
      if (got != buffer_.size()) {
        return Error("truncated: the header announces " + std::to_string(declared_points_) +
                     " vertices of " + std::to_string(record_size_) +
                     " bytes, but the data ends within vertex " +
                     std::to_string(next_ + got / record_size_));
      }
      for (uint64_t i = 0; i < n; ++i) {
        const uint8_t *record = buffer_.data() + i * record_size_;
        double values[6];
        for (int k = 0; k < 6; ++k) {
          const PlyProperty *p = wanted_[k];
          values[k] = p == nullptr ? 0 : ReadBinaryValue(record + p->offset, p->type);
        }
        DRACO_RETURN_IF_ERROR(Store(values, next_ + i, &(*out)[i]));
      }
    } else {
      for (uint64_t i = 0; i < n; ++i) {
        double values[6] = {0, 0, 0, 0, 0, 0};
        DRACO_RETURN_IF_ERROR(ReadAsciiVertex(next_ + i, values));
        DRACO_RETURN_IF_ERROR(Store(values, next_ + i, &(*out)[i]));
      }
    }
    next_ += n;
    return draco::OkStatus();
  }

 private:
  draco::Status Error(const std::string &message) const {
    return IoError("PLY file '" + path_ + "': " + message);
  }

  draco::Status Store(const double values[6], uint64_t index, StreamPoint *point) const {
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(values[c])) {
        return Error("vertex " + std::to_string(index) + " has a non-finite coordinate");
      }
      point->position[c] = values[c] - origin_[c];
    }
    for (int c = 0; c < 3; ++c) {
      point->rgb[c] = wanted_[3 + c] == nullptr ? 0 : ToColourByte(values[3 + c],
                                                                    wanted_[3 + c]->type);
    }
    return draco::OkStatus();
  }

  // Reads one line of the header (without the newline).
  bool HeaderLine(std::string *line) {
    line->clear();
    int ch;
    while ((ch = std::fgetc(file_.f)) != EOF) {
      if (ch == '\n') break;
      if (ch != '\r') line->push_back(static_cast<char>(ch));
      if (line->size() > 4096) return false;
    }
    return ch != EOF || !line->empty();
  }

  draco::Status ParseHeader() {
    std::string line;
    if (!HeaderLine(&line) || line != "ply") return Error("no \"ply\" magic at the start");
    bool in_vertex = false, seen_vertex = false, seen_format = false;
    int elements_before_vertex = 0;
    for (;;) {
      if (!HeaderLine(&line)) return Error("the header has no end_header line");
      std::istringstream words(line);
      std::string keyword;
      words >> keyword;
      if (keyword == "end_header") break;
      if (keyword == "comment" || keyword == "obj_info" || keyword.empty()) continue;
      if (keyword == "format") {
        std::string format;
        words >> format;
        if (format == "binary_little_endian") {
          binary_ = true;
        } else if (format == "ascii") {
          binary_ = false;
        } else {
          return draco::Status(draco::Status::UNSUPPORTED_FEATURE,
                               "PLY file '" + path_ + "': format " + format +
                                   " is not supported (binary_little_endian and ascii are)");
        }
        seen_format = true;
      } else if (keyword == "element") {
        std::string name;
        long long count = -1;
        words >> name >> count;
        if (count < 0) return Error("bad element line \"" + line + "\"");
        in_vertex = name == "vertex";
        if (in_vertex) {
          if (seen_vertex) return Error("two vertex elements");
          seen_vertex = true;
          declared_points_ = static_cast<uint64_t>(count);
        } else if (!seen_vertex && count > 0) {
          ++elements_before_vertex;
        }
      } else if (keyword == "property") {
        std::string type;
        words >> type;
        if (!in_vertex) continue;
        if (type == "list") {
          return Error("the vertex element has a list property, which the tiler cannot stream");
        }
        PlyProperty p;
        words >> p.name;
        if (!ParsePlyType(type, &p.type, &p.size)) {
          return Error("unknown property type \"" + type + "\"");
        }
        p.offset = record_size_;
        record_size_ += p.size;
        properties_.push_back(p);
      } else {
        return Error("unexpected header line \"" + line + "\"");
      }
    }
    if (!seen_format) return Error("the header has no format line");
    if (!seen_vertex) return Error("no vertex element");
    if (elements_before_vertex > 0) {
      return draco::Status(draco::Status::UNSUPPORTED_FEATURE,
                           "PLY file '" + path_ +
                               "': elements before the vertex element are not supported");
    }
    if (declared_points_ == 0) return Error("the file has no vertices");
    static const char *kNames[6] = {"x", "y", "z", "red", "green", "blue"};
    for (int k = 0; k < 6; ++k) {
      for (const PlyProperty &p : properties_) {
        if (p.name == kNames[k]) wanted_[k] = &p;
      }
    }
    for (int k = 0; k < 3; ++k) {
      if (wanted_[k] == nullptr) {
        return Error(std::string("the vertex element has no \"") + kNames[k] + "\" property");
      }
    }
    has_color_ = wanted_[3] != nullptr && wanted_[4] != nullptr && wanted_[5] != nullptr;
    if (!has_color_) wanted_[3] = wanted_[4] = wanted_[5] = nullptr;
    double_coordinates_ = wanted_[0]->type == PlyType::kFloat64 ||
                          wanted_[1]->type == PlyType::kFloat64 ||
                          wanted_[2]->type == PlyType::kFloat64;
    const long at = std::ftell(file_.f);
    if (at < 0) return Error("cannot tell the header size");
    data_start_ = static_cast<uint64_t>(at);
    if (binary_) {
      const uint64_t needed = declared_points_ * static_cast<uint64_t>(record_size_);
      if (file_size_ < data_start_ || file_size_ - data_start_ < needed) {
        return Error("truncated: the header announces " + std::to_string(declared_points_) +
                     " vertices of " + std::to_string(record_size_) + " bytes (" +
                     std::to_string(needed) + " bytes), but " +
                     std::to_string(file_size_ - std::min(file_size_, data_start_)) +
                     " bytes follow the header");
      }
    }
    description_ = std::string("PLY (") + (binary_ ? "binary little-endian" : "ascii") + "), " +
                   std::to_string(declared_points_) + " vertices, positions" +
                   (has_color_ ? " and RGB" : "");
    next_ = 0;
    return draco::OkStatus();
  }

  draco::Status ReadAsciiVertex(uint64_t index, double values[6]) {
    char *line = nullptr;
    size_t capacity = 0;
    ssize_t length;
    do {
      length = getline(&line, &capacity, file_.f);
    } while (length >= 0 && std::strspn(line, " \t\r\n") == static_cast<size_t>(length));
    if (length < 0) {
      std::free(line);
      return Error("truncated: the header announces " + std::to_string(declared_points_) +
                   " vertices, the data ends at vertex " + std::to_string(index));
    }
    const char *at = line;
    for (size_t k = 0; k < properties_.size(); ++k) {
      char *end = nullptr;
      const double v = std::strtod(at, &end);
      if (end == at) {
        std::free(line);
        return Error("vertex " + std::to_string(index) + ": expected " +
                     std::to_string(properties_.size()) + " numbers on its line");
      }
      at = end;
      for (int w = 0; w < 6; ++w) {
        if (wanted_[w] == &properties_[k]) values[w] = v;
      }
    }
    std::free(line);
    return draco::OkStatus();
  }

  std::string path_;
  File file_;
  uint64_t file_size_ = 0;
  bool binary_ = true;
  bool double_coordinates_ = false;
  std::vector<PlyProperty> properties_;
  const PlyProperty *wanted_[6] = {nullptr, nullptr, nullptr, nullptr, nullptr, nullptr};
  int record_size_ = 0;
  uint64_t data_start_ = 0;
  uint64_t next_ = 0;
  std::vector<uint8_t> buffer_;
};

// ---------------------------------------------------------------------------------------- LAS

int32_t LeI32(const uint8_t *p) {
  const uint32_t u = static_cast<uint32_t>(p[0]) | (static_cast<uint32_t>(p[1]) << 8) |
                     (static_cast<uint32_t>(p[2]) << 16) | (static_cast<uint32_t>(p[3]) << 24);
  int32_t v;
  std::memcpy(&v, &u, 4);
  return v;
}
uint16_t LeU16(const uint8_t *p) { return static_cast<uint16_t>(p[0] | (p[1] << 8)); }

constexpr size_t kLasChunkRecords = 65536;
constexpr uint64_t kLasMaxHeaderBytes = 64ull << 20;  // header + VLRs read for the LAZ check

class LasStream : public PointStream {
 public:
  static draco::StatusOr<std::unique_ptr<PointStream>> Open(const std::string &path) {
    std::unique_ptr<LasStream> s(new LasStream());
    s->path_ = path;
    DRACO_RETURN_IF_ERROR(s->file_.Open(path, "LAS"));
    const uint64_t file_size = FileSizeOf(s->file_.f);
    if (file_size == 0) return IoError("LAS file '" + path + "' is empty");
    // The header, then as far as the point data (bounded) for the VLRs.
    std::vector<char> head(static_cast<size_t>(std::min<uint64_t>(file_size, 375)));
    if (std::fread(head.data(), 1, head.size(), s->file_.f) != head.size()) {
      return IoError("cannot read LAS file '" + path + "'");
    }
    if (head.size() >= 100) {
      const uint64_t data_offset = static_cast<uint32_t>(
          LeI32(reinterpret_cast<const uint8_t *>(head.data()) + 96));
      const uint64_t want = std::min({file_size, data_offset, kLasMaxHeaderBytes});
      if (want > head.size()) {
        const size_t had = head.size();
        head.resize(static_cast<size_t>(want));
        if (std::fread(head.data() + had, 1, head.size() - had, s->file_.f) != head.size() - had) {
          return IoError("cannot read LAS file '" + path + "'");
        }
      }
    }
    DRACO_RETURN_IF_ERROR(
        ParseLasHeader(head.data(), head.size(), file_size, path, &s->info_, &s->data_offset_));
    s->declared_points_ = s->info_.num_points;
    s->rgb_at_ = LasRgbOffset(s->info_.point_format);
    s->has_color_ = s->rgb_at_ >= 0;
    DRACO_RETURN_IF_ERROR(s->ScanOrigin());
    std::ostringstream d;
    d.precision(15);
    d << "LAS " << s->info_.version_major << "." << s->info_.version_minor << ", point format "
      << s->info_.point_format << ", " << s->declared_points_ << " points, positions"
      << (s->has_color_ ? (s->color_shift_ ? " and RGB (16-bit, high byte kept)" : " and RGB")
                        : "")
      << "; origin (" << s->origin_[0] << ", " << s->origin_[1] << ", " << s->origin_[2]
      << ") subtracted";
    s->description_ = d.str();
    return std::unique_ptr<PointStream>(std::move(s));
  }

  draco::Status Rewind() override {
    if (std::fseek(file_.f, static_cast<long>(data_offset_), SEEK_SET) != 0) {
      return IoError("LAS file '" + path_ + "': cannot seek to the point data");
    }
    next_ = 0;
    return draco::OkStatus();
  }

  draco::Status Read(size_t max_points, std::vector<StreamPoint> *out) override {
    out->clear();
    const uint64_t n = std::min<uint64_t>(max_points, declared_points_ - next_);
    if (n == 0) return draco::OkStatus();
    DRACO_RETURN_IF_ERROR(ReadRecords(n));
    out->resize(n);
    for (uint64_t i = 0; i < n; ++i) {
      const uint8_t *r = buffer_.data() + i * info_.record_length;
      StreamPoint &p = (*out)[i];
      for (int c = 0; c < 3; ++c) {
        const int64_t steps = static_cast<int64_t>(LeI32(r + 4 * c)) - min_int_[c];
        p.position[c] = static_cast<double>(steps) * info_.scale[c];
      }
      for (int c = 0; c < 3; ++c) {
        p.rgb[c] = rgb_at_ < 0 ? 0
                               : static_cast<uint8_t>(LeU16(r + rgb_at_ + 2 * c) >> color_shift_);
      }
    }
    next_ += n;
    return draco::OkStatus();
  }

 private:
  draco::Status ReadRecords(uint64_t n) {
    buffer_.resize(static_cast<size_t>(n) * info_.record_length);
    if (std::fread(buffer_.data(), 1, buffer_.size(), file_.f) != buffer_.size()) {
      return IoError("LAS file '" + path_ + "': truncated or unreadable near point " +
                     std::to_string(next_));
    }
    return draco::OkStatus();
  }

  // The origin of las_reader.h (smallest integer per axis) and the colour depth.
  draco::Status ScanOrigin() {
    for (int c = 0; c < 3; ++c) min_int_[c] = std::numeric_limits<int32_t>::max();
    DRACO_RETURN_IF_ERROR(Rewind());
    bool colour_16bit = false;
    while (next_ < declared_points_) {
      const uint64_t n = std::min<uint64_t>(kLasChunkRecords, declared_points_ - next_);
      DRACO_RETURN_IF_ERROR(ReadRecords(n));
      for (uint64_t i = 0; i < n; ++i) {
        const uint8_t *r = buffer_.data() + i * info_.record_length;
        for (int c = 0; c < 3; ++c) min_int_[c] = std::min(min_int_[c], LeI32(r + 4 * c));
        if (rgb_at_ >= 0 && !colour_16bit) {
          for (int c = 0; c < 3; ++c) colour_16bit |= LeU16(r + rgb_at_ + 2 * c) > 255;
        }
      }
      next_ += n;
    }
    color_shift_ = colour_16bit ? 8 : 0;
    for (int c = 0; c < 3; ++c) {
      origin_[c] = info_.offset[c] + static_cast<double>(min_int_[c]) * info_.scale[c];
    }
    return Rewind();
  }

  std::string path_;
  File file_;
  LasReadInfo info_;
  uint64_t data_offset_ = 0;
  int rgb_at_ = -1;
  int color_shift_ = 0;
  int32_t min_int_[3] = {0, 0, 0};
  uint64_t next_ = 0;
  std::vector<uint8_t> buffer_;
};

}  // namespace

draco::StatusOr<std::unique_ptr<PointStream>> OpenPointStream(const std::string &path) {
  FILE *probe = std::fopen(path.c_str(), "rb");
  if (probe == nullptr) return IoError("cannot open input file '" + path + "'");
  char magic[4] = {};
  const size_t got = std::fread(magic, 1, 4, probe);
  std::fclose(probe);
  if (got == 0) return IoError("input file '" + path + "' is empty");
  if ((got == 4 && std::memcmp(magic, "LASF", 4) == 0) || LowerCaseExtension(path) == "las") {
    return LasStream::Open(path);
  }
  if (got >= 3 && std::memcmp(magic, "ply", 3) == 0) return PlyStream::Open(path);
  if (LowerCaseExtension(path) == "laz") {
    return draco::Status(draco::Status::UNSUPPORTED_FEATURE,
                         "'" + path + "': LAZ is not supported: decompress it with laszip first");
  }
  return draco::Status(draco::Status::UNSUPPORTED_FEATURE,
                       "input file '" + path +
                           "' is neither PLY nor LAS (the tiler streams those two formats)");
}

}  // namespace hfdraco

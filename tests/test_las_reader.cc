// LAS input (las_reader.h, ReadGeometryFile, the tools): small LAS files written here, every
// supported point format with LAS 1.2 and 1.4 headers, scale and offset, extra bytes, the
// re-centring, colours, intensity and classification; bad headers, truncated records, unknown
// formats and LAZ refused with clear messages; the tools on a generated LAS; the Autzen survey
// (../shared/models) against its PLY copy.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "draco/attributes/point_attribute.h"
#include "draco/metadata/geometry_metadata.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/las_reader.h"
#include "hfdraco/hfdraco.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

// Base record lengths of point formats 0-10 (LAS 1.4 R15).
constexpr int kBaseLength[] = {20, 28, 26, 34, 57, 63, 30, 36, 38, 59, 67};
constexpr int kRgbAt[] = {-1, -1, 20, 28, -1, 28, -1, 30, 30, -1, 30};

struct LasPoint {
  int32_t xyz[3] = {0, 0, 0};
  uint16_t intensity = 0;
  uint8_t classification = 0;  // the class (0-31 for formats 0-5)
  uint16_t rgb[3] = {0, 0, 0};
};

struct LasSpec {
  int minor = 2;
  int format = 3;
  int extra_bytes = 0;
  double scale[3] = {0.01, 0.01, 0.01};
  double offset[3] = {0, 0, 0};
  std::vector<LasPoint> points;
  int vlr_payload = 0;        // one VLR with this many bytes after its 54-byte header
  bool laszip_vlr = false;    // that VLR is the laszip one
  int format_byte = -1;       // written instead of `format` if >= 0
  int64_t legacy_count = -1;  // written instead of the natural value if >= 0
  int64_t count64 = -1;       // LAS 1.4 only
};

void Put(std::string *s, size_t at, const void *value, size_t n) {
  if (s->size() < at + n) s->resize(at + n, '\0');
  std::memcpy(&(*s)[at], value, n);
}
template <typename T>
void PutValue(std::string *s, size_t at, T value) {
  Put(s, at, &value, sizeof(T));  // the test machine is little-endian, as LAS
}

size_t HeaderSize(int minor) { return minor >= 4 ? 375 : minor == 3 ? 235 : 227; }

std::string MakeLas(const LasSpec &spec) {
  std::string s;
  const size_t header = HeaderSize(spec.minor);
  s.resize(header, '\0');
  std::memcpy(&s[0], "LASF", 4);
  s[24] = 1;
  s[25] = static_cast<char>(spec.minor);
  PutValue<uint16_t>(&s, 94, static_cast<uint16_t>(header));
  const int vlrs = spec.vlr_payload > 0 || spec.laszip_vlr ? 1 : 0;
  const size_t vlr_bytes = vlrs ? 54 + spec.vlr_payload : 0;
  PutValue<uint32_t>(&s, 96, static_cast<uint32_t>(header + vlr_bytes));
  PutValue<uint32_t>(&s, 100, static_cast<uint32_t>(vlrs));
  s[104] = static_cast<char>(spec.format_byte >= 0 ? spec.format_byte : spec.format);
  const int record = kBaseLength[spec.format] + spec.extra_bytes;
  PutValue<uint16_t>(&s, 105, static_cast<uint16_t>(record));
  const bool modern = spec.format >= 6;
  const uint64_t n = spec.points.size();
  const int64_t legacy = spec.legacy_count >= 0 ? spec.legacy_count : (modern ? 0 : n);
  PutValue<uint32_t>(&s, 107, static_cast<uint32_t>(legacy));
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const LasPoint &p : spec.points) {
    for (int c = 0; c < 3; ++c) {
      const double v = p.xyz[c] * spec.scale[c] + spec.offset[c];
      lo[c] = std::min(lo[c], v);
      hi[c] = std::max(hi[c], v);
    }
  }
  for (int c = 0; c < 3; ++c) {
    PutValue<double>(&s, 131 + 8 * c, spec.scale[c]);
    PutValue<double>(&s, 155 + 8 * c, spec.offset[c]);
    PutValue<double>(&s, 179 + 16 * c, hi[c]);
    PutValue<double>(&s, 187 + 16 * c, lo[c]);
  }
  if (spec.minor >= 4) {
    PutValue<uint64_t>(&s, 247, spec.count64 >= 0 ? static_cast<uint64_t>(spec.count64) : n);
  }
  if (vlrs) {
    std::string vlr(54 + spec.vlr_payload, '\x5a');
    std::memset(&vlr[0], 0, 54);
    std::memcpy(&vlr[2], spec.laszip_vlr ? "laszip encoded" : "LASF_Projection", 14);
    const uint16_t id = spec.laszip_vlr ? 22204 : 34735;
    std::memcpy(&vlr[18], &id, 2);
    const uint16_t length = static_cast<uint16_t>(spec.vlr_payload);
    std::memcpy(&vlr[20], &length, 2);
    s += vlr;
  }
  for (const LasPoint &p : spec.points) {
    std::string r(record, '\x77');  // standard fields below, extra bytes stay 0x77
    std::memset(&r[0], 0, kBaseLength[spec.format]);
    for (int c = 0; c < 3; ++c) PutValue<int32_t>(&r, 4 * c, p.xyz[c]);
    PutValue<uint16_t>(&r, 12, p.intensity);
    if (modern) {
      r[14] = 0x11;  // return 1 of 1
      r[16] = static_cast<char>(p.classification);
    } else {
      r[14] = 0x09;
      r[15] = static_cast<char>(p.classification | 0xE0);  // synthetic/key-point/withheld set
    }
    if (kRgbAt[spec.format] >= 0) {
      for (int c = 0; c < 3; ++c) PutValue<uint16_t>(&r, kRgbAt[spec.format] + 2 * c, p.rgb[c]);
    }
    s += r;
  }
  return s;
}

// A small irregular set of points with large georeferenced integers.
std::vector<LasPoint> SamplePoints(int n, bool colors_16bit = false) {
  std::vector<LasPoint> points(n);
  for (int i = 0; i < n; ++i) {
    LasPoint &p = points[i];
    p.xyz[0] = 12345678 + (i * 7919) % 100000;
    p.xyz[1] = -2000000 + (i * 104729) % 300000;
    p.xyz[2] = 1000 + (i * 31) % 5000;
    p.intensity = static_cast<uint16_t>(i * 37 % 65536);
    p.classification = static_cast<uint8_t>(i % 19);
    for (int c = 0; c < 3; ++c) {
      const int v = (i * (c + 3) * 29) % 256;
      p.rgb[c] = static_cast<uint16_t>(colors_16bit ? v * 257 : v);
    }
  }
  return points;
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> Parse(const std::string &bytes,
                                                          hfdraco::LasReadInfo *info = nullptr) {
  return hfdraco::ReadLasFromBuffer(bytes.data(), bytes.size(), "test.las", info);
}

void ExpectError(const std::string &bytes, const std::string &message) {
  auto read = Parse(bytes);
  ASSERT_FALSE(read.ok()) << "expected: " << message;
  EXPECT_NE(read.status().error_msg_string().find(message), std::string::npos)
      << read.status().error_msg_string();
}

const draco::PointAttribute *GenericNamed(const draco::PointCloud &pc, const std::string &name) {
  const draco::GeometryMetadata *metadata = pc.GetMetadata();
  if (metadata == nullptr) return nullptr;
  const draco::AttributeMetadata *att = metadata->GetAttributeMetadataByStringEntry("name", name);
  if (att == nullptr) return nullptr;
  return pc.GetAttributeByUniqueId(att->att_unique_id());
}

// Checks every point of `pc` against `spec`: positions exact to the scale in the re-centred
// frame, origin on the grid, colours, intensity and classification.
void ExpectMatches(const draco::PointCloud &pc, const hfdraco::LasReadInfo &info,
                   const LasSpec &spec, bool colors_16bit) {
  ASSERT_EQ(pc.num_points(), spec.points.size());
  int32_t min_int[3] = {INT32_MAX, INT32_MAX, INT32_MAX};
  for (const LasPoint &p : spec.points)
    for (int c = 0; c < 3; ++c) min_int[c] = std::min(min_int[c], p.xyz[c]);
  double origin[3];
  ASSERT_TRUE(hfdraco::GetLasOrigin(pc, origin));
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(origin[c], spec.offset[c] + min_int[c] * spec.scale[c]);
    EXPECT_EQ(origin[c], info.origin[c]);
  }
  const draco::PointAttribute *pos = pc.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  ASSERT_NE(pos, nullptr);
  EXPECT_EQ(pos->data_type(), draco::DT_FLOAT32);
  const draco::PointAttribute *color = pc.GetNamedAttribute(draco::GeometryAttribute::COLOR);
  const bool has_rgb = kRgbAt[spec.format] >= 0;
  ASSERT_EQ(color != nullptr, has_rgb);
  EXPECT_EQ(info.has_color, has_rgb);
  if (has_rgb) {
    EXPECT_EQ(color->data_type(), draco::DT_UINT8);
    EXPECT_EQ(color->num_components(), 3);
    EXPECT_TRUE(color->normalized());
    EXPECT_EQ(info.color_16bit, colors_16bit);
  }
  const draco::PointAttribute *intensity = GenericNamed(pc, "intensity");
  const draco::PointAttribute *classification = GenericNamed(pc, "classification");
  ASSERT_NE(intensity, nullptr);
  ASSERT_NE(classification, nullptr);
  EXPECT_EQ(intensity->data_type(), draco::DT_UINT16);
  EXPECT_EQ(classification->data_type(), draco::DT_UINT8);
  for (uint32_t i = 0; i < pc.num_points(); ++i) {
    const LasPoint &p = spec.points[i];
    const draco::PointIndex pi(i);
    float xyz[3];
    pos->GetMappedValue(pi, xyz);
    for (int c = 0; c < 3; ++c) {
      const double steps = static_cast<double>(p.xyz[c]) - min_int[c];
      ASSERT_EQ(xyz[c], static_cast<float>(steps * spec.scale[c])) << "point " << i;
      // Exact to the scale: the integer comes back from the float.
      ASSERT_EQ(std::llround(xyz[c] / spec.scale[c]) + min_int[c], p.xyz[c]) << "point " << i;
      // Georeferenced: decoded + origin.
      ASSERT_NEAR(xyz[c] + origin[c], p.xyz[c] * spec.scale[c] + spec.offset[c],
                  1e-6 * std::abs(origin[c]) + spec.scale[c] * 1e-3);
    }
    if (has_rgb) {
      uint8_t rgb[3];
      color->GetMappedValue(pi, rgb);
      for (int c = 0; c < 3; ++c) {
        ASSERT_EQ(rgb[c], colors_16bit ? p.rgb[c] >> 8 : p.rgb[c]) << "point " << i;
      }
    }
    uint16_t value16;
    intensity->GetMappedValue(pi, &value16);
    ASSERT_EQ(value16, p.intensity);
    uint8_t value8;
    classification->GetMappedValue(pi, &value8);
    ASSERT_EQ(value8, p.classification);
  }
}

TEST(LasReader, EveryFormatWithLas12And14Headers) {
  for (int format : {0, 1, 2, 3, 6, 7, 8}) {
    for (int minor : {2, 3, 4}) {
      if (format >= 6 && minor < 4) continue;
      for (int extra : {0, 7}) {
        SCOPED_TRACE("format " + std::to_string(format) + ", LAS 1." + std::to_string(minor) +
                     ", extra bytes " + std::to_string(extra));
        LasSpec spec;
        spec.format = format;
        spec.minor = minor;
        spec.extra_bytes = extra;
        spec.scale[0] = 0.01;
        spec.scale[1] = 0.001;
        spec.scale[2] = 0.25;
        spec.offset[0] = 500000.5;
        spec.offset[1] = 4000000;
        spec.offset[2] = -10;
        spec.vlr_payload = 40;
        spec.points = SamplePoints(300);
        hfdraco::LasReadInfo info;
        auto read = Parse(MakeLas(spec), &info);
        ASSERT_TRUE(read.ok()) << read.status().error_msg_string();
        EXPECT_EQ(info.point_format, format);
        EXPECT_EQ(info.version_minor, minor);
        EXPECT_EQ(info.record_length, kBaseLength[format] + extra);
        EXPECT_EQ(info.num_points, 300u);
        ExpectMatches(*read.value(), info, spec, false);
        if (extra > 0) {
          bool noted = false;
          for (const std::string &note : info.notes)
            noted |= note.find("7 extra bytes per point") != std::string::npos;
          EXPECT_TRUE(noted);
        }
      }
    }
  }
}

TEST(LasReader, SixteenBitColoursTakeTheHighByte) {
  for (int format : {2, 3, 7, 8}) {
    LasSpec spec;
    spec.format = format;
    spec.minor = 4;
    spec.points = SamplePoints(100, /*colors_16bit=*/true);
    hfdraco::LasReadInfo info;
    auto read = Parse(MakeLas(spec), &info);
    ASSERT_TRUE(read.ok()) << read.status().error_msg_string();
    ExpectMatches(*read.value(), info, spec, true);
  }
  // A single value above 255 makes the whole file 16-bit.
  LasSpec spec;
  spec.format = 2;
  spec.points = SamplePoints(50);
  spec.points[49].rgb[1] = 256;
  hfdraco::LasReadInfo info;
  ASSERT_TRUE(Parse(MakeLas(spec), &info).ok());
  EXPECT_TRUE(info.color_16bit);
}

TEST(LasReader, RecentringKeepsTheGridInFloat32) {
  // UTM-like northing at millimetre scale: float32 of the raw value would be off by ~0.25 m.
  LasSpec spec;
  spec.format = 0;
  spec.scale[0] = spec.scale[1] = spec.scale[2] = 0.001;
  spec.offset[0] = 600000;
  spec.offset[1] = 5000000;
  spec.offset[2] = 0;
  for (int i = 0; i < 1000; ++i) {
    LasPoint p;
    p.xyz[0] = 1234567 + i * 3;
    p.xyz[1] = 7654321 + (i * 17) % 999;
    p.xyz[2] = 250000 + i;
    spec.points.push_back(p);
  }
  hfdraco::LasReadInfo info;
  auto read = Parse(MakeLas(spec), &info);
  ASSERT_TRUE(read.ok()) << read.status().error_msg_string();
  EXPECT_DOUBLE_EQ(info.origin[0], 600000 + 1234.567);
  EXPECT_DOUBLE_EQ(info.origin[1], 5000000 + 7654.321);
  EXPECT_DOUBLE_EQ(info.origin[2], 250.0);
  ExpectMatches(*read.value(), info, spec, false);
  bool noted = false;
  for (const std::string &note : info.notes) noted |= note.find("origin (601234.567") == 0 ||
                                                      note.find("origin (601234.567") != std::string::npos;
  EXPECT_TRUE(noted);
}

TEST(LasReader, PointCounts) {
  LasSpec spec;
  spec.format = 1;
  spec.minor = 4;
  spec.points = SamplePoints(20);
  // LAS 1.4 with formats 0-5: both counts set and equal; or only the legacy count.
  ASSERT_TRUE(Parse(MakeLas(spec)).ok());
  spec.count64 = 0;
  hfdraco::LasReadInfo info;
  ASSERT_TRUE(Parse(MakeLas(spec), &info).ok());
  EXPECT_EQ(info.num_points, 20u);
  // Formats 6+ have a zero legacy count; the 64-bit count decides.
  spec.format = 6;
  spec.count64 = -1;
  ASSERT_TRUE(Parse(MakeLas(spec), &info).ok());
  EXPECT_EQ(info.num_points, 20u);
  spec.legacy_count = 19;
  ExpectError(MakeLas(spec), "the legacy point count (19) and the 64-bit point count (20) differ");
  spec.legacy_count = 0;
  spec.count64 = int64_t{1} << 40;  // checked against the file size before any allocation
  ExpectError(MakeLas(spec), "truncated: the header announces 1099511627776 points");
  spec.count64 = 0;
  ExpectError(MakeLas(spec), "no points");
}

TEST(LasReader, BadHeaders) {
  LasSpec spec;
  spec.points = SamplePoints(10);
  const std::string good = MakeLas(spec);
  ASSERT_TRUE(Parse(good).ok());

  std::string bad = good;
  bad[0] = 'X';
  ExpectError(bad, "no LAS signature \"LASF\"");
  ExpectError(good.substr(0, 100), "fewer than a LAS header (227)");
  bad = good;
  PutValue<uint16_t>(&bad, 94, 200);
  ExpectError(bad, "header size 200 is too small for LAS 1.2 (at least 227 bytes)");
  LasSpec spec14 = spec;
  spec14.minor = 4;
  bad = MakeLas(spec14);
  PutValue<uint16_t>(&bad, 94, 227);
  ExpectError(bad, "header size 227 is too small for LAS 1.4 (at least 375 bytes)");
  bad = good;
  PutValue<uint16_t>(&bad, 94, 60000);
  ExpectError(bad, "past the end of the file");
  bad = good;
  PutValue<uint32_t>(&bad, 96, 100000);
  ExpectError(bad, "offset to point data 100000 is past the end of the file");
  bad = good;
  PutValue<uint32_t>(&bad, 96, 100);
  ExpectError(bad, "offset to point data 100 is inside the header");
  bad = good;
  bad[24] = 2;
  ExpectError(bad, "LAS version 2.2 is not supported");
  bad = good;
  bad[25] = 5;
  ExpectError(bad, "LAS version 1.5 is not supported");
  bad = good;
  PutValue<double>(&bad, 139, 0.0);
  ExpectError(bad, "Y scale factor 0 is not a positive number");
  bad = good;
  PutValue<double>(&bad, 171, std::nan(""));
  ExpectError(bad, "Z offset nan is not finite");
  bad = good;
  PutValue<uint16_t>(&bad, 105, 33);
  ExpectError(bad, "point record length 33 is smaller than point format 3 needs (34 bytes)");
}

TEST(LasReader, TruncatedRecords) {
  LasSpec spec;
  spec.points = SamplePoints(10);
  const std::string good = MakeLas(spec);
  for (size_t cut : {size_t{1}, size_t{33}, size_t{34}, size_t{34 * 9}}) {
    ExpectError(good.substr(0, good.size() - cut), "truncated: the header announces 10 points");
  }
  // Every prefix fails cleanly.
  for (size_t size = 0; size < good.size(); size += 7) {
    EXPECT_FALSE(Parse(good.substr(0, size)).ok()) << size;
  }
}

TEST(LasReader, UnknownFormatsAndWaveformFormats) {
  LasSpec spec;
  spec.points = SamplePoints(10);
  for (int format : {11, 12, 63}) {
    spec.format_byte = format;
    ExpectError(MakeLas(spec), "unknown point data record format " + std::to_string(format) +
                                   " (LAS 1.4 defines 0 to 10)");
  }
  // Formats 4, 5, 9, 10 are 1, 3, 6, 8 plus a waveform packet descriptor: the point fields are
  // read, the waveforms are not (and the notes say so).
  for (int format : {4, 5, 9, 10}) {
    SCOPED_TRACE(format);
    LasSpec waveform;
    waveform.format = format;
    waveform.minor = 4;
    waveform.points = SamplePoints(30);
    hfdraco::LasReadInfo info;
    auto read = Parse(MakeLas(waveform), &info);
    ASSERT_TRUE(read.ok()) << read.status().error_msg_string();
    ExpectMatches(*read.value(), info, waveform, false);
    bool noted = false;
    for (const std::string &note : info.notes)
      noted |= note.find("waveform packets") != std::string::npos;
    EXPECT_TRUE(noted);
  }
}

TEST(LasReader, LazIsRefused) {
  LasSpec spec;
  spec.points = SamplePoints(10);
  const std::string kMessage = "LAZ (compressed LAS) is not supported: decompress it with laszip";
  for (int bit : {0x80, 0x40}) {
    spec.format_byte = spec.format | bit;
    ExpectError(MakeLas(spec), kMessage);
  }
  spec.format_byte = -1;
  spec.laszip_vlr = true;
  spec.vlr_payload = 34;
  ExpectError(MakeLas(spec), kMessage);

  // Through ReadGeometryFile, by the .laz extension too.
  const std::string dir = hftest::TempDir("las_laz");
  spec.laszip_vlr = false;
  spec.format_byte = 0x83;
  hftest::WriteFileBytes(dir + "/x.laz", MakeLas(spec));
  auto read = hfdraco::ReadGeometryFile(dir + "/x.laz");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().error_msg_string().find(kMessage), std::string::npos)
      << read.status().error_msg_string();
}

TEST(LasReader, ReadGeometryFileByExtensionAndSignature) {
  const std::string dir = hftest::TempDir("las_geometry_io");
  LasSpec spec;
  spec.format = 7;
  spec.minor = 4;
  spec.points = SamplePoints(64);
  const std::string bytes = MakeLas(spec);
  hftest::WriteFileBytes(dir + "/a.LAS", bytes);
  hftest::WriteFileBytes(dir + "/a.bin", bytes);  // no extension known: the signature decides
  for (const std::string name : {"a.LAS", "a.bin"}) {
    SCOPED_TRACE(name);
    std::vector<std::string> notes;
    hfdraco::GeometryReadOptions options;
    options.as_point_cloud = true;
    options.notes = &notes;
    auto read = hfdraco::ReadGeometryFile(dir + "/" + name, options);
    ASSERT_TRUE(read.ok()) << read.status().error_msg_string();
    EXPECT_EQ(read.value()->num_points(), 64u);
    EXPECT_TRUE(hfdraco::ValidateInputGeometry(*read.value()).ok());
    ASSERT_GE(notes.size(), 3u);
    EXPECT_NE(notes[0].find("LAS 1.4, point format 7, 64 points"), std::string::npos) << notes[0];
  }
  // A file named .las that is something else.
  hftest::WriteFileBytes(dir + "/b.las", "ply\nformat ascii 1.0\n");
  auto read = hfdraco::ReadGeometryFile(dir + "/b.las");
  ASSERT_FALSE(read.ok());
  EXPECT_NE(read.status().error_msg_string().find("no LAS signature"), std::string::npos);
  EXPECT_NE(read.status().error_msg_string().find("b.las"), std::string::npos);
}

// Writes a LiDAR-like terrain (2,500 points, millimetre grid, georeferenced offsets) as LAS.
std::string TerrainLas(int format) {
  const hftest::SampledSurface terrain = hftest::SampleTerrain(1.0, 0.02, 0.1, 6.0);
  LasSpec spec;
  spec.format = format;
  spec.minor = format >= 6 ? 4 : 2;
  spec.scale[0] = spec.scale[1] = spec.scale[2] = 0.001;
  spec.offset[0] = 636000;
  spec.offset[1] = 848000;
  spec.offset[2] = 100;
  for (size_t i = 0; i < terrain.points.size(); ++i) {
    LasPoint p;
    for (int c = 0; c < 3; ++c) p.xyz[c] = static_cast<int32_t>(std::lround(terrain.points[i][c] * 1000.0)) + 50000;
    p.intensity = static_cast<uint16_t>(i % 1000);
    p.classification = 2;
    for (int c = 0; c < 3; ++c) p.rgb[c] = static_cast<uint16_t>((i * (c + 1)) % 256 * 256);
    spec.points.push_back(p);
  }
  return MakeLas(spec);
}

TEST(LasTools, EncoderReadsLas) {
  const std::string dir = hftest::TempDir("las_tools_encoder");
  const std::string encoder = hftest::ToolPath("hfdraco_encoder");
  const std::string decoder = hftest::ToolPath("hfdraco_decoder");
  ASSERT_TRUE(hftest::FileExists(encoder)) << encoder;
  const std::string las = dir + "/terrain.las";
  const std::string bytes = TerrainLas(3);
  hftest::WriteFileBytes(las, bytes);
  auto input = hfdraco::ReadGeometryFile(las);
  ASSERT_TRUE(input.ok()) << input.status().error_msg_string();
  const uint32_t n = input.value()->num_points();
  double input_origin[3];
  ASSERT_TRUE(hfdraco::GetLasOrigin(*input.value(), input_origin));
  EXPECT_NEAR(input_origin[0], 636050.0, 0.02);
  EXPECT_NEAR(input_origin[2], 149.9, 0.02);

  for (const std::string method : {"heightfield", "kd_tree"}) {
    SCOPED_TRACE(method);
    const std::string drc = dir + "/terrain_" + method + ".drc";
    const hftest::CommandResult run = hftest::RunCommand(
        encoder + " -i " + las + " -o " + drc + " -method " + method +
        (method == "heightfield" ? " -bpp 40" : ""));
    ASSERT_EQ(run.exit_code, 0) << run.output;
    EXPECT_NE(run.output.find("positions re-centred: origin (636050"), std::string::npos)
        << run.output;
    EXPECT_NE(run.output.find("Method: " + method), std::string::npos) << run.output;
    const std::string encoded = hftest::ReadFileBytes(drc);
    auto decoded = hfdraco::DecodeBuffer(encoded.data(), encoded.size());
    ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
    const draco::PointCloud &pc = *decoded.value();
    EXPECT_NE(pc.GetNamedAttribute(draco::GeometryAttribute::COLOR), nullptr);
    if (method == "kd_tree") {
      EXPECT_EQ(pc.num_points(), n);
      // Draco's methods carry the geometry metadata, origin included, and the named generics.
      double origin[3];
      ASSERT_TRUE(hfdraco::GetLasOrigin(pc, origin));
      for (int c = 0; c < 3; ++c) EXPECT_EQ(origin[c], input_origin[c]);
      EXPECT_NE(GenericNamed(pc, "intensity"), nullptr);
      EXPECT_NE(GenericNamed(pc, "classification"), nullptr);
    } else {
      EXPECT_GT(pc.num_points(), n * 9 / 10);
      // The height-field encoder builds its own point cloud and does not copy the geometry
      // metadata (yet): where it does, the origin must be the input's.
      double origin[3];
      if (hfdraco::GetLasOrigin(pc, origin)) {
        for (int c = 0; c < 3; ++c) EXPECT_EQ(origin[c], input_origin[c]);
      }
      EXPECT_EQ(pc.NumNamedAttributes(draco::GeometryAttribute::GENERIC), 2);
    }
    const hftest::CommandResult back =
        hftest::RunCommand(decoder + " -i " + drc + " -o " + dir + "/back.ply");
    EXPECT_EQ(back.exit_code, 0) << back.output;
  }
  // -qg -1 drops intensity and classification, for the height-field method too.
  for (const std::string method : {"heightfield", "kd_tree"}) {
    const std::string drc = dir + "/nogeneric_" + method + ".drc";
    const hftest::CommandResult run = hftest::RunCommand(encoder + " -i " + las + " -o " + drc +
                                                         " -method " + method + " -qg -1");
    ASSERT_EQ(run.exit_code, 0) << run.output;
    const std::string encoded = hftest::ReadFileBytes(drc);
    auto decoded = hfdraco::DecodeBuffer(encoded.data(), encoded.size());
    ASSERT_TRUE(decoded.ok());
    EXPECT_EQ(decoded.value()->NumNamedAttributes(draco::GeometryAttribute::GENERIC), 0) << method;
  }

  // A truncated LAS and a LAZ fail with a message and no output.
  hftest::WriteFileBytes(dir + "/cut.las", bytes.substr(0, bytes.size() - 100));
  const hftest::CommandResult cut = hftest::RunCommand(encoder + " -i " + dir + "/cut.las -o " +
                                                       dir + "/cut.drc -method kd_tree");
  EXPECT_NE(cut.exit_code, 0);
  EXPECT_LT(cut.exit_code, 128) << cut.output;
  EXPECT_NE(cut.output.find("truncated: the header announces"), std::string::npos) << cut.output;
  EXPECT_FALSE(hftest::FileExists(dir + "/cut.drc"));
  std::string laz = bytes;
  laz[104] = static_cast<char>(0x83);
  hftest::WriteFileBytes(dir + "/x.laz", laz);
  const hftest::CommandResult lazrun = hftest::RunCommand(
      encoder + " -i " + dir + "/x.laz -o " + dir + "/x.drc -method heightfield");
  EXPECT_NE(lazrun.exit_code, 0);
  EXPECT_LT(lazrun.exit_code, 128) << lazrun.output;
  EXPECT_NE(lazrun.output.find("LAZ (compressed LAS) is not supported"), std::string::npos)
      << lazrun.output;
}

TEST(LasTools, GltfAndBenchReadLas) {
  const std::string dir = hftest::TempDir("las_tools_gltf");
  const std::string gltf = hftest::ToolPath("hfdraco_gltf");
  const std::string bench = hftest::ToolPath("hfdraco_bench");
  if (!hftest::FileExists(gltf) || !hftest::FileExists(bench)) GTEST_SKIP() << "tools not built";
  const std::string las = dir + "/terrain.las";
  hftest::WriteFileBytes(las, TerrainLas(7));
  hftest::CommandResult run = hftest::RunCommand(gltf + " wrap " + las + " " + dir + "/w.glb");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  run = hftest::RunCommand(gltf + " compress " + las + " " + dir + "/c.glb -method kd_tree");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_TRUE(hftest::FileExists(dir + "/c.glb"));
  run = hftest::RunCommand(bench + " -i " + las +
                           " -runs 1 -codecs kd_tree -qp 11:11 -no_memory -threads 1");
  EXPECT_EQ(run.exit_code, 0) << run.output;
  EXPECT_NE(run.output.find("2500 points"), std::string::npos) << run.output;
  hftest::WriteFileBytes(dir + "/cut.las", hftest::ReadFileBytes(las).substr(0, 1000));
  run = hftest::RunCommand(gltf + " wrap " + dir + "/cut.las " + dir + "/cut.glb");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_LT(run.exit_code, 128);
  EXPECT_NE(run.output.find("truncated"), std::string::npos) << run.output;
  run = hftest::RunCommand(bench + " -i " + dir + "/cut.las");
  EXPECT_NE(run.exit_code, 0);
  EXPECT_LT(run.exit_code, 128);
  EXPECT_NE(run.output.find("truncated"), std::string::npos) << run.output;
}

TEST(LasModels, AutzenMatchesItsPlyCopy) {
  const std::string las = hftest::ModelPath("autzen_trim.las");
  const std::string ply = hftest::ModelPath("autzen_lidar.ply");
  if (las.empty() || ply.empty()) GTEST_SKIP() << "../shared/models/autzen_* not found";
  hfdraco::LasReadInfo info;
  auto read = hfdraco::ReadLasFile(las, &info);
  ASSERT_TRUE(read.ok()) << read.status().error_msg_string();
  const draco::PointCloud &pc = *read.value();
  ASSERT_EQ(pc.num_points(), 110000u);
  EXPECT_EQ(info.point_format, 3);
  EXPECT_EQ(info.version_minor, 2);
  EXPECT_TRUE(info.has_color);
  EXPECT_FALSE(info.color_16bit);  // 8-bit values (40-236) in 16-bit fields, kept
  const draco::PointAttribute *color = pc.GetNamedAttribute(draco::GeometryAttribute::COLOR);
  ASSERT_NE(color, nullptr);
  int lo = 255, hi = 0;
  for (uint32_t i = 0; i < pc.num_points(); ++i) {
    uint8_t rgb[3];
    color->GetMappedValue(draco::PointIndex(i), rgb);
    for (uint8_t v : rgb) lo = std::min<int>(lo, v), hi = std::max<int>(hi, v);
  }
  EXPECT_EQ(lo, 40);
  EXPECT_EQ(hi, 236);

  hfdraco::GeometryReadOptions options;
  options.as_point_cloud = true;
  auto reference = hfdraco::ReadGeometryFile(ply, options);
  ASSERT_TRUE(reference.ok()) << reference.status().error_msg_string();
  ASSERT_EQ(reference.value()->num_points(), 110000u);
  const draco::PointAttribute *a = pc.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute *b =
      reference.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  // The PLY is the survey minus (636000, 848000, 0); ours is minus info.origin.
  const double ply_origin[3] = {636000, 848000, 0};
  double worst = 0;
  for (uint32_t i = 0; i < pc.num_points(); ++i) {
    float p[3], q[3];
    a->GetMappedValue(draco::PointIndex(i), p);
    b->GetMappedValue(draco::PointIndex(i), q);
    for (int c = 0; c < 3; ++c) {
      const double ours = static_cast<double>(p[c]) + (info.origin[c] - ply_origin[c]);
      worst = std::max(worst, std::abs(ours - static_cast<double>(q[c])));
    }
  }
  EXPECT_LT(worst, 1e-3);

  // The LAS 1.4 / format 7 copy gives the same points.
  const std::string las7 = hftest::ModelPath("autzen_trim_7.las");
  if (las7.empty()) return;
  hfdraco::LasReadInfo info7;
  auto read7 = hfdraco::ReadLasFile(las7, &info7);
  ASSERT_TRUE(read7.ok()) << read7.status().error_msg_string();
  ASSERT_EQ(read7.value()->num_points(), 110000u);
  EXPECT_EQ(info7.point_format, 7);
  EXPECT_EQ(info7.version_minor, 4);
  const draco::PointAttribute *a7 =
      read7.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  for (int c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(info7.origin[c], info.origin[c]);
  for (uint32_t i = 0; i < pc.num_points(); ++i) {
    float p[3], p7[3];
    a->GetMappedValue(draco::PointIndex(i), p);
    a7->GetMappedValue(draco::PointIndex(i), p7);
    for (int c = 0; c < 3; ++c) ASSERT_EQ(p[c], p7[c]) << "point " << i;
  }
}

}  // namespace

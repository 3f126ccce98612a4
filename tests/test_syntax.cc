#include <array>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/syntax.h"

namespace {

TEST(BitIo, RoundTripWithMarkers) {
  hf::BitWriter w;
  w.WriteBits(0xA5A5A5A5u, 32);
  std::mt19937 rng(3);
  std::vector<uint64_t> values;
  std::vector<int64_t> signed_values;
  for (int i = 0; i < 500; ++i) {
    values.push_back(rng() >> (rng() % 32));
    signed_values.push_back(static_cast<int32_t>(rng()) >> (rng() % 31));
    w.WriteExpGolomb(values.back(), i % 7);
    w.WriteSignedExpGolomb(signed_values.back(), i % 5);
    w.WriteBits(i & 0x1f, 5);
  }
  w.WriteBits(0x5A5A5A5Au, 32);
  hf::BitReader r(w.bytes().data(), w.bytes().size());
  EXPECT_EQ(r.ReadBits(32), 0xA5A5A5A5u);
  for (int i = 0; i < 500; ++i) {
    EXPECT_EQ(r.ReadExpGolomb(i % 7), values[i]);
    EXPECT_EQ(r.ReadSignedExpGolomb(i % 5), signed_values[i]);
    EXPECT_EQ(r.ReadBits(5), static_cast<uint32_t>(i & 0x1f));
  }
  EXPECT_EQ(r.ReadBits(32), 0x5A5A5A5Au);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.bytes_consumed(), w.bytes().size());
}

TEST(BitIo, ReadingPastTheEndFails) {
  const uint8_t data[2] = {0xff, 0x00};
  hf::BitReader r(data, 2);
  r.ReadBits(16);
  EXPECT_TRUE(r.ok());
  r.ReadBit();
  EXPECT_FALSE(r.ok());
  hf::BitReader zeros(data + 1, 1);
  zeros.ReadExpGolomb(0);  // all-zero prefix never terminates: must fail, not loop
  EXPECT_FALSE(zeros.ok());
}

hf::StreamHeader SampleStreamHeader() {
  hf::StreamHeader s;
  s.wavelet = hf::WaveletMode::kZeroPadding;
  s.wavelet_levels = 3;
  s.box_min = {-1.5f, 0.25f, 3.0f};
  s.origin_exponent = -14;
  s.origin_bits = 17;
  s.rotation_bits = 14;
  s.height_min_exponent = -22;
  s.num_patches = 2;
  return s;
}

TEST(Syntax, HeadersRoundTrip) {
  const hf::StreamHeader s = SampleStreamHeader();
  hf::PatchHeader p;
  p.origin = {1, 70000, 131071};
  p.rotation_largest = 2;
  p.rotation = {-8191, 0, 4000};
  p.cell_mantissa = 4095;
  p.cell_exponent = -9;
  p.width = 1;
  p.height = 32768;
  hf::PositionHeader ph;
  ph.patches.resize(2);
  ph.patches[0].max_exponent = -5;
  ph.patches[0].passes = 33;
  ph.stream_bytes = 123456;
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  hf::WritePatchHeader(s, p, &w);
  hf::WritePatchHeader(s, p, &w);
  hf::WritePositionHeader(s, ph, &w);
  hf::BitReader r(w.bytes().data(), w.bytes().size());
  hf::StreamHeader s2;
  ASSERT_TRUE(hf::ParseStreamHeader(&r, &s2).ok());
  EXPECT_EQ(s2.box_min, s.box_min);
  EXPECT_EQ(s2.origin_exponent, s.origin_exponent);
  EXPECT_EQ(s2.height_min_exponent, s.height_min_exponent);
  EXPECT_EQ(s2.wavelet, s.wavelet);
  EXPECT_EQ(s2.num_patches, 2u);
  for (int i = 0; i < 2; ++i) {
    hf::PatchHeader p2;
    ASSERT_TRUE(hf::ParsePatchHeader(s2, &r, &p2).ok());
    EXPECT_EQ(p2.origin, p.origin);
    EXPECT_EQ(p2.rotation, p.rotation);
    EXPECT_EQ(p2.rotation_largest, p.rotation_largest);
    EXPECT_EQ(p2.cell_mantissa, p.cell_mantissa);
    EXPECT_EQ(p2.cell_exponent, p.cell_exponent);
    EXPECT_EQ(p2.width, p.width);
    EXPECT_EQ(p2.height, p.height);
  }
  hf::PositionHeader ph2;
  ASSERT_TRUE(hf::ParsePositionHeader(s2, 2, &r, &ph2).ok());
  ASSERT_EQ(ph2.patches.size(), 2u);
  EXPECT_EQ(ph2.patches[0].passes, 33u);
  EXPECT_EQ(ph2.patches[0].max_exponent, -5);
  EXPECT_EQ(ph2.patches[1].passes, 0u);
  EXPECT_EQ(ph2.stream_bytes, ph.stream_bytes);
}

TEST(Syntax, TruncatedOrImplausibleHeadersAreRejected) {
  hf::StreamHeader s = SampleStreamHeader();
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  for (size_t len = 0; len < w.bytes().size(); ++len) {
    hf::BitReader r(w.bytes().data(), len);
    hf::StreamHeader out;
    EXPECT_FALSE(hf::ParseStreamHeader(&r, &out).ok()) << "length " << len;
  }
  // A header that claims a million patches but carries no patch data.
  s.num_patches = 1000000;
  hf::BitWriter big;
  hf::WriteStreamHeader(s, &big);
  hf::BitReader r(big.bytes().data(), big.bytes().size());
  hf::StreamHeader out;
  const hf::Status status = hf::ParseStreamHeader(&r, &out);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("patches"), std::string::npos);
}

TEST(Syntax, FrameQuantizationIsCloseAndOrthonormal) {
  hf::StreamHeader s = SampleStreamHeader();
  std::mt19937 rng(11);
  for (int t = 0; t < 200; ++t) {
    const hf::Vec3 n = hf::Vec3(rng() % 2001 - 1000.0, rng() % 2001 - 1000.0, rng() % 2001 - 1000.0)
                           .normalized();
    const hf::Vec3 u = n.unitOrthogonal();
    const hf::Vec3 v = n.cross(u);
    const hf::Vec3 origin(0.0 + (rng() % 1000) * 1e-3, 1.0, 4.0);
    const double cell = 1e-3 * (1.0 + (rng() % 1000) * 1e-3);
    hf::PatchHeader p;
    ASSERT_TRUE(hf::QuantizeFrame(s, origin, u, v, n, cell, 10, 20, &p).ok());
    const hf::DecodedFrame f = hf::DequantizeFrame(s, p);
    EXPECT_LT((f.origin - origin).norm(), std::ldexp(1.0, s.origin_exponent));
    EXPECT_GT(f.normal.dot(n), std::cos(5e-4));
    EXPECT_GT(f.axis_u.dot(u), std::cos(5e-4));
    EXPECT_NEAR(f.axis_u.dot(f.axis_v), 0.0, 1e-12);
    EXPECT_NEAR(f.axis_u.cross(f.axis_v).dot(f.normal), 1.0, 1e-12);
    EXPECT_NEAR(f.cell_size / cell, 1.0, 2.5e-4);
  }
}

}  // namespace

namespace {

// Version 3: coarse cell sizes and exponents coded from a base; version 2 streams still read.
TEST(Syntax, CoarseCellSizesRoundTripAndVersion2StillParses) {
  for (int version : {2, 3}) {
    hf::StreamHeader s = SampleStreamHeader();
    s.version = static_cast<uint8_t>(version);
    s.cell_mantissa_bits = version == 3 ? 4 : 12;
    s.cell_exponent_base = version == 3 ? -10 : 0;
    s.origin_bits = 10;
    s.rotation_bits = 9;
    std::vector<hf::PatchHeader> patches(3);
    const int exponents[3] = {-10, -12, -7};
    for (int i = 0; i < 3; ++i) {
      patches[i].cell_mantissa = static_cast<uint16_t>(version == 3 ? 15 - i : 4095 - i);
      patches[i].cell_exponent = static_cast<int8_t>(exponents[i]);
      patches[i].rotation = {-255, 3, 100};
      patches[i].origin = {1023, 0, 512};
      patches[i].width = 5;
      patches[i].height = 7;
    }
    s.num_patches = 3;
    hf::BitWriter w;
    hf::WriteStreamHeader(s, &w);
    for (const hf::PatchHeader &p : patches) hf::WritePatchHeader(s, p, &w);
    hf::BitReader r(w.bytes().data(), w.bytes().size());
    hf::StreamHeader s2;
    ASSERT_TRUE(hf::ParseStreamHeader(&r, &s2).ok()) << "version " << version;
    EXPECT_EQ(s2.version, version);
    EXPECT_EQ(s2.cell_mantissa_bits, s.cell_mantissa_bits);
    EXPECT_EQ(s2.cell_exponent_base, s.cell_exponent_base);
    for (const hf::PatchHeader &p : patches) {
      hf::PatchHeader p2;
      ASSERT_TRUE(hf::ParsePatchHeader(s2, &r, &p2).ok());
      EXPECT_EQ(p2.cell_mantissa, p.cell_mantissa);
      EXPECT_EQ(p2.cell_exponent, p.cell_exponent);
      EXPECT_EQ(p2.origin, p.origin);
      EXPECT_EQ(p2.rotation, p.rotation);
    }
  }
  // A cell size at 4 mantissa bits is within 1/32 of the asked one.
  hf::StreamHeader s = SampleStreamHeader();
  s.cell_mantissa_bits = 4;
  for (double cell : {1e-3, 1.37e-3, 1.99e-3, 0.7}) {
    hf::PatchHeader p;
    ASSERT_TRUE(hf::QuantizeFrame(s, hf::Vec3(0, 1, 4), hf::Vec3::UnitX(), hf::Vec3::UnitY(),
                                  hf::Vec3::UnitZ(), cell, 4, 4, &p)
                    .ok());
    EXPECT_LT(p.cell_mantissa, 16);
    EXPECT_NEAR(hf::DequantizeFrame(s, p).cell_size, cell, cell / 32.0) << cell;
  }
}

// Version 5: per-patch wavelet levels behind a stream flag; before 5 the flag bit is reserved.
TEST(Syntax, PerPatchWaveletLevelsRoundTripAndAreCheckedAgainstTheStream) {
  hf::StreamHeader s = SampleStreamHeader();
  s.wavelet_levels = 4;
  s.per_patch_levels = true;
  s.num_patches = 4;
  std::vector<hf::PatchHeader> patches(4);
  for (int i = 0; i < 4; ++i) {
    patches[i].width = 9;
    patches[i].height = 6;
    patches[i].wavelet_levels = static_cast<uint8_t>(4 - i);  // 4, 3, 2, 1
  }
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  for (const hf::PatchHeader &p : patches) hf::WritePatchHeader(s, p, &w);
  hf::BitReader r(w.bytes().data(), w.bytes().size());
  hf::StreamHeader s2;
  ASSERT_TRUE(hf::ParseStreamHeader(&r, &s2).ok());
  EXPECT_TRUE(s2.per_patch_levels);
  for (const hf::PatchHeader &p : patches) {
    hf::PatchHeader p2;
    ASSERT_TRUE(hf::ParsePatchHeader(s2, &r, &p2).ok());
    EXPECT_EQ(p2.wavelet_levels, p.wavelet_levels);
    EXPECT_EQ(hf::PatchWaveletLevels(s2, p2), p.wavelet_levels);
  }
  // Without the flag every patch takes the stream's levels, and no bits are spent on them.
  hf::StreamHeader plain = s;
  plain.per_patch_levels = false;
  hf::BitWriter with, without;
  hf::WritePatchHeader(s, patches[0], &with);
  hf::WritePatchHeader(plain, patches[0], &without);
  EXPECT_EQ(with.bit_count(), without.bit_count() + 1);
  hf::PatchHeader any;
  any.wavelet_levels = 1;
  EXPECT_EQ(hf::PatchWaveletLevels(plain, any), 4);
  // More levels left out than the stream has: an error, not a wrapped count.
  hf::StreamHeader two = s;
  two.wavelet_levels = 2;
  hf::BitWriter bad;
  hf::WritePatchHeader(s, patches[3], &bad);  // codes "3 fewer"
  hf::BitReader rb(bad.bytes().data(), bad.bytes().size());
  hf::PatchHeader out;
  const hf::Status st = hf::ParsePatchHeader(two, &rb, &out);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.message().find("wavelet levels"), std::string::npos) << st.message();
  // Version 4 streams: the flag bit is reserved, set it is a corrupt header.
  hf::StreamHeader v4 = s;
  v4.version = 4;
  v4.num_patches = 0;
  hf::BitWriter w4;
  hf::WriteStreamHeader(v4, &w4);  // writes the flag as zero before version 5
  hf::BitReader r4(w4.bytes().data(), w4.bytes().size());
  hf::StreamHeader p4;
  ASSERT_TRUE(hf::ParseStreamHeader(&r4, &p4).ok());
  EXPECT_FALSE(p4.per_patch_levels);
  std::vector<uint8_t> flagged = w4.bytes();
  flagged[1] |= 0x01;  // version (8 bits), wavelet mode (2), levels (4), flags (2)
  hf::BitReader rf(flagged.data(), flagged.size());
  EXPECT_FALSE(hf::ParseStreamHeader(&rf, &p4).ok());
}

// Version 6: origins in the bits of the patches' range per axis, from the smallest; version 5
// streams (origin_bits each, from 0) are still read; an axis wider than origin_bits, or an
// origin past 2^origin_bits, is corrupt.
TEST(Syntax, OriginRangesRoundTripWithFewerBitsAndAreChecked) {
  std::vector<hf::PatchHeader> patches(3);
  patches[0].origin = {70000, 5, 131071};
  patches[1].origin = {70100, 5, 131000};
  patches[2].origin = {70003, 5, 131070};
  for (hf::PatchHeader &p : patches) p.width = p.height = 4;
  size_t bits[2] = {0, 0};
  for (int version : {5, 6}) {
    hf::StreamHeader s = SampleStreamHeader();  // origin_bits 17
    s.version = static_cast<uint8_t>(version);
    s.num_patches = 3;
    hf::FitOriginRanges(patches, &s);
    hf::BitWriter w;
    hf::WriteStreamHeader(s, &w);
    const size_t stream_bits = w.bit_count();
    for (const hf::PatchHeader &p : patches) hf::WritePatchHeader(s, p, &w);
    bits[version - 5] = w.bit_count() - stream_bits;
    hf::BitReader r(w.bytes().data(), w.bytes().size());
    hf::StreamHeader s2;
    ASSERT_TRUE(hf::ParseStreamHeader(&r, &s2).ok()) << "version " << version;
    for (const hf::PatchHeader &p : patches) {
      hf::PatchHeader p2;
      ASSERT_TRUE(hf::ParsePatchHeader(s2, &r, &p2).ok()) << "version " << version;
      EXPECT_EQ(p2.origin, p.origin) << "version " << version;
    }
    if (version == 6) {
      EXPECT_EQ(s2.origin_base, (std::array<uint32_t, 3>{70000, 5, 131000}));
      EXPECT_EQ(s2.origin_axis_bits, (std::array<uint8_t, 3>{7, 0, 7}));
    }
  }
  // 3 patches x 3 axes x 17 bits against 3 x (7 + 0 + 7).
  EXPECT_EQ(bits[0] - bits[1], 3u * (3 * 17 - 14));

  hf::StreamHeader s = SampleStreamHeader();
  s.num_patches = 1;
  s.origin_base = {131071, 0, 0};  // the largest 17-bit origin, plus up to 2^4 - 1
  s.origin_axis_bits = {4, 0, 0};
  hf::PatchHeader p;
  p.origin = {131071 + 3, 0, 0};
  p.width = p.height = 4;
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  hf::WritePatchHeader(s, p, &w);
  hf::BitReader r(w.bytes().data(), w.bytes().size());
  hf::StreamHeader s2;
  ASSERT_TRUE(hf::ParseStreamHeader(&r, &s2).ok());
  hf::PatchHeader p2;
  const hf::Status past = hf::ParsePatchHeader(s2, &r, &p2);
  EXPECT_FALSE(past.ok());
  EXPECT_NE(past.message().find("origin out of range"), std::string::npos) << past.message();

  // Axis bits are 5 bits after the 17-bit base: 18 > 17 is corrupt.
  hf::StreamHeader wide = SampleStreamHeader();
  wide.origin_axis_bits = {17, 17, 17};
  hf::BitWriter ww;
  hf::WriteStreamHeader(wide, &ww);
  std::vector<uint8_t> bytes = ww.bytes();
  // version 8, mode 2, levels 4, flags 2, box 96, exponent 8, origin_bits 5, base 17 = bit 142
  const size_t at = 8 + 2 + 4 + 2 + 96 + 8 + 5 + 17;
  for (size_t b = at; b < at + 5; ++b) bytes[b / 8] &= static_cast<uint8_t>(~(0x80u >> (b % 8)));
  bytes[(at + 0) / 8] |= static_cast<uint8_t>(0x80u >> ((at + 0) % 8));  // 10010 = 18
  bytes[(at + 3) / 8] |= static_cast<uint8_t>(0x80u >> ((at + 3) % 8));
  hf::BitReader rw(bytes.data(), bytes.size());
  hf::StreamHeader out;
  const hf::Status status = hf::ParseStreamHeader(&rw, &out);
  EXPECT_FALSE(status.ok());
  EXPECT_NE(status.message().find("origin bits"), std::string::npos) << status.message();
}

TEST(Syntax, UnknownVersionsAndMantissaBitsAreRejected) {
  for (int version : {1, 7}) {
    hf::StreamHeader s = SampleStreamHeader();
    s.version = static_cast<uint8_t>(version);
    hf::BitWriter w;
    hf::WriteStreamHeader(s, &w);
    hf::BitReader r(w.bytes().data(), w.bytes().size());
    hf::StreamHeader out;
    const hf::Status status = hf::ParseStreamHeader(&r, &out);
    EXPECT_FALSE(status.ok());
    EXPECT_NE(status.message().find("version " + std::to_string(version)), std::string::npos);
  }
  hf::StreamHeader s = SampleStreamHeader();
  s.cell_mantissa_bits = 13;
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  hf::BitReader r(w.bytes().data(), w.bytes().size());
  hf::StreamHeader out;
  EXPECT_FALSE(hf::ParseStreamHeader(&r, &out).ok());
}

}  // namespace

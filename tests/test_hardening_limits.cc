// Resource caps, the interleaved position stream and decoding of truncated files (issue 6,
// docs/bitstream.md sections 3.4 and 5).
#include <chrono>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "coding_test_util.h"
#include "draco_ext/heightfield_point_cloud_decoder.h"
#include "draco_ext/point_conversion.h"
#include "hfcore/coding/arithmetic_encoder.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/mask_encoder.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/coding/tarp_decoder.h"
#include "hfcore/coding/tarp_encoder.h"
#include "hfcore/coding/tarp_interleave.h"
#include "hfcore/coding/point_layer_decoder.h"
#include "hfcore/decoder.h"
#include "hfcore/encoder.h"
#include "hfcore/metrics.h"
#include "hfdraco/hfdraco.h"
#include "util/draco_fixtures.h"
#include "util/surfaces.h"

namespace {

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// Three patches of different sizes and scales, as the encoder would code them.
struct Patches {
  std::vector<hf::WaveletLayout> layouts;
  std::vector<std::vector<double>> coefficients;
  std::vector<hf::TarpEncoding> encodings;
  static constexpr int kMinExponent = -14;

  std::vector<const hf::WaveletLayout *> LayoutPointers() const {
    std::vector<const hf::WaveletLayout *> p;
    for (const hf::WaveletLayout &l : layouts) p.push_back(&l);
    return p;
  }
  std::vector<const std::vector<double> *> CoefficientPointers() const {
    std::vector<const std::vector<double> *> p;
    for (const std::vector<double> &c : coefficients) p.push_back(&c);
    return p;
  }
};

Patches MakePatches(hf::WaveletMode mode) {
  Patches out;
  const int sizes[3][2] = {{40, 31}, {17, 60}, {9, 7}};
  const double scales[3] = {1.0, 8.0, 0.01};
  for (int k = 0; k < 3; ++k) {
    const int w = sizes[k][0], h = sizes[k][1];
    const std::vector<uint8_t> mask = hftest::BlobMask(w, h, 7 + k);
    out.layouts.push_back(hf::MakeWaveletLayout(mask, w, h, mode, 4).value());
    std::vector<double> heights = hftest::SmoothHeights(w, h, 3 + k);
    for (double &v : heights) v *= scales[k];
    EXPECT_TRUE(hf::ForwardWavelet(out.layouts.back(), &heights).ok());
    out.coefficients.push_back(heights);
    out.encodings.push_back(
        hf::EncodeTarp(out.layouts.back(), heights, Patches::kMinExponent).value());
  }
  return out;
}

TEST(InterleavedTarp, EachPatchDecodesAsItsOwnStreamWould) {
  // The interleaved coder repeats EncodeTarp's symbols; if the two ever differ (a change to
  // one side of tarp coding), the rate allocation would work with wrong figures.
  for (hf::WaveletMode mode : {hf::WaveletMode::kShapeAdaptive, hf::WaveletMode::kZeroPadding}) {
    const Patches p = MakePatches(mode);
    for (int variant = 0; variant < 4; ++variant) {
      std::vector<hf::TarpPlan> plans;
      for (size_t i = 0; i < p.encodings.size(); ++i) {
        const int all = p.encodings[i].num_passes;
        const int passes = variant == 0 ? all : (all * (variant + static_cast<int>(i))) % (all + 1);
        plans.push_back({p.encodings[i].max_exponent, passes});
      }
      auto stream = hf::EncodeInterleavedTarp(p.LayoutPointers(), p.CoefficientPointers(), plans,
                                              Patches::kMinExponent);
      ASSERT_TRUE(stream.ok()) << stream.status().message();
      const std::vector<uint8_t> &s = stream.value();
      auto decoded = hf::DecodeInterleavedTarp(p.LayoutPointers(), plans, Patches::kMinExponent,
                                               s.data(), s.size(), s.size(), UINT64_MAX);
      ASSERT_TRUE(decoded.ok()) << decoded.status().message();
      EXPECT_EQ(decoded.value().units_decoded, decoded.value().units_planned);
      for (size_t i = 0; i < plans.size(); ++i) {
        const hf::TarpEncoding &e = p.encodings[i];
        auto own = hf::DecodeTarp(p.layouts[i], e.stream.data(), e.stream.size(), e.max_exponent,
                                  Patches::kMinExponent, plans[i].passes);
        ASSERT_TRUE(own.ok());
        EXPECT_EQ(decoded.value().coefficients[i], own.value()) << "patch " << i;  // bit-exact
        EXPECT_EQ(decoded.value().passes[i], plans[i].passes);
      }
      // Sharing one coder costs no more than the separate streams (their termination bytes
      // are saved), give or take the final bytes.
      size_t separate = 0;
      for (size_t i = 0; i < plans.size(); ++i)
        separate += p.encodings[i].points[plans[i].passes].bytes;
      EXPECT_LE(s.size(), separate + 4);
    }
  }
}

TEST(InterleavedTarp, EveryPrefixDecodesExactlyToFewerPasses) {
  const Patches p = MakePatches(hf::WaveletMode::kShapeAdaptive);
  std::vector<hf::TarpPlan> plans;
  for (const hf::TarpEncoding &e : p.encodings) plans.push_back({e.max_exponent, e.num_passes});
  const std::vector<uint8_t> s = hf::EncodeInterleavedTarp(p.LayoutPointers(),
                                                           p.CoefficientPointers(), plans,
                                                           Patches::kMinExponent).value();
  ASSERT_GT(s.size(), 100u);
  size_t previous_units = 0;
  std::vector<size_t> lengths;
  for (size_t present = 0; present < s.size(); present += 1 + present / 16) lengths.push_back(present);
  lengths.push_back(s.size());
  for (size_t present : lengths) {
    SCOPED_TRACE(present);
    auto cut = hf::DecodeInterleavedTarp(p.LayoutPointers(), plans, Patches::kMinExponent,
                                         s.data(), present, s.size(), UINT64_MAX);
    ASSERT_TRUE(cut.ok());
    const hf::InterleavedTarpDecoding &d = cut.value();
    EXPECT_GE(d.units_decoded, previous_units);
    previous_units = d.units_decoded;
    // The passes kept are exactly what the encoder coded: the same as a complete stream
    // of just those passes.
    std::vector<hf::TarpPlan> kept = plans;
    for (size_t i = 0; i < kept.size(); ++i) kept[i].passes = d.passes[i];
    const std::vector<uint8_t> exact = hf::EncodeInterleavedTarp(
        p.LayoutPointers(), p.CoefficientPointers(), kept, Patches::kMinExponent).value();
    auto reference = hf::DecodeInterleavedTarp(p.LayoutPointers(), kept, Patches::kMinExponent,
                                               exact.data(), exact.size(), exact.size(),
                                               UINT64_MAX);
    for (size_t i = 0; i < kept.size(); ++i)
      ASSERT_EQ(d.coefficients[i], reference.value().coefficients[i]) << "patch " << i;
  }
  EXPECT_EQ(previous_units, [&] {
    size_t all = 0;
    for (const hf::TarpPlan &plan : plans) all += static_cast<size_t>(plan.passes);
    return all;
  }());
  // A prefix loses at most the units that end in its last few bytes (the decoder's window).
  auto most = hf::DecodeInterleavedTarp(p.LayoutPointers(), plans, Patches::kMinExponent, s.data(),
                                        s.size() - 1, s.size(), UINT64_MAX);
  EXPECT_GE(most.value().units_decoded + 8, most.value().units_planned);
}

TEST(InterleavedTarp, TheSameBytesOnAnyNumberOfThreads) {
  // With threads, each bit plane's symbols are found with the patches side by side and coded
  // in order afterwards: the stream must be the one-thread stream at every pass count.
  for (hf::WaveletMode mode : {hf::WaveletMode::kShapeAdaptive, hf::WaveletMode::kZeroPadding}) {
    const Patches p = MakePatches(mode);
    std::mt19937 rng(11);
    for (int cut = 0; cut < 10; ++cut) {
      SCOPED_TRACE(cut);
      std::vector<hf::TarpPlan> plans;
      for (const hf::TarpEncoding &e : p.encodings) {
        const int passes = cut == 9 ? e.num_passes : static_cast<int>(rng() % (e.num_passes + 1));
        plans.push_back({e.max_exponent, passes});
      }
      const auto one = hf::EncodeInterleavedTarp(p.LayoutPointers(), p.CoefficientPointers(),
                                                 plans, Patches::kMinExponent, 1);
      ASSERT_TRUE(one.ok()) << one.status().message();
      for (int threads : {2, 3, 0}) {
        const auto many = hf::EncodeInterleavedTarp(p.LayoutPointers(), p.CoefficientPointers(),
                                                    plans, Patches::kMinExponent, threads);
        ASSERT_TRUE(many.ok()) << many.status().message();
        EXPECT_EQ(many.value(), one.value()) << threads << " threads";
      }
    }
  }
  // Bad arguments are refused on threads as on one.
  const Patches p = MakePatches(hf::WaveletMode::kShapeAdaptive);
  std::vector<hf::TarpPlan> plans;
  for (const hf::TarpEncoding &e : p.encodings) plans.push_back({e.max_exponent, e.num_passes + 1});
  EXPECT_FALSE(hf::EncodeInterleavedTarp(p.LayoutPointers(), p.CoefficientPointers(), plans,
                                         Patches::kMinExponent, 2)
                   .ok());
}

TEST(InterleavedTarp, ASymbolCacheGivesTheSameBytesAsNone) {
  // The budget attempts of a cut share a cache: each call must give the stream an encode
  // without it gives, whether it codes more passes than the calls before or fewer, on one
  // thread or several, and after a call on other coefficients or another e_max.
  const Patches adaptive = MakePatches(hf::WaveletMode::kShapeAdaptive);
  const Patches padded = MakePatches(hf::WaveletMode::kZeroPadding);
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    hf::TarpSymbolCache cache;
    std::mt19937 rng(5);
    for (int call = 0; call < 16; ++call) {
      SCOPED_TRACE(call);
      const Patches &p = call == 9 ? padded : adaptive;
      std::vector<hf::TarpPlan> plans;
      for (const hf::TarpEncoding &e : p.encodings) {
        const int passes = static_cast<int>(rng() % (e.num_passes + 1));
        // One call with a plane more on top of the first patch: its symbols all change.
        const bool higher = call == 12 && plans.empty();
        plans.push_back({e.max_exponent + (higher ? 1 : 0), passes});
      }
      const auto none = hf::EncodeInterleavedTarp(p.LayoutPointers(), p.CoefficientPointers(),
                                                  plans, Patches::kMinExponent, threads);
      const auto cached = hf::EncodeInterleavedTarp(p.LayoutPointers(), p.CoefficientPointers(),
                                                    plans, Patches::kMinExponent, threads, &cache);
      ASSERT_TRUE(none.ok()) << none.status().message();
      ASSERT_TRUE(cached.ok()) << cached.status().message();
      EXPECT_EQ(cached.value(), none.value());
    }
  }
}

TEST(InterleavedTarp, TheReconstructionIsWhatTheDecoderDecodes) {
  // The encoder measures its cuts on TarpReconstruction's coefficients instead of decoding
  // its stream: they must be the decoder's, bit for bit, at every pass count.
  for (hf::WaveletMode mode : {hf::WaveletMode::kShapeAdaptive, hf::WaveletMode::kZeroPadding}) {
    const Patches p = MakePatches(mode);
    int most = 0;
    for (const hf::TarpEncoding &e : p.encodings) most = std::max(most, e.num_passes);
    for (int passes = 0; passes <= most; ++passes) {
      SCOPED_TRACE(passes);
      std::vector<hf::TarpPlan> plans;
      for (const hf::TarpEncoding &e : p.encodings)
        plans.push_back({e.max_exponent, std::min(passes, e.num_passes)});
      const std::vector<uint8_t> s = hf::EncodeInterleavedTarp(
          p.LayoutPointers(), p.CoefficientPointers(), plans, Patches::kMinExponent).value();
      const auto decoded = hf::DecodeInterleavedTarp(p.LayoutPointers(), plans,
                                                     Patches::kMinExponent, s.data(), s.size(),
                                                     s.size(), UINT64_MAX);
      ASSERT_TRUE(decoded.ok());
      for (size_t i = 0; i < plans.size(); ++i) {
        std::vector<double> reconstructed = {1.0, 2.0};  // replaced
        hf::TarpReconstruction(p.layouts[i], p.coefficients[i], plans[i], &reconstructed);
        EXPECT_EQ(reconstructed, decoded.value().coefficients[i]) << "patch " << i;
      }
    }
  }
}

TEST(InterleavedTarp, TheMostSignificantPlanesOfEveryPatchComeFirst) {
  // Patch 0: planes 3..0 (7 passes); 1: 5..0 (11); 2: nothing; 3: planes 5..4, 2 passes.
  const std::vector<hf::TarpPlan> plans = {{3, 7}, {5, 11}, {0, 0}, {5, 2}};
  auto order = hf::InterleavedTarpOrder(plans, 0);
  ASSERT_TRUE(order.ok());
  // Per plane: the significance passes of all patches, then their refinement passes.
  const std::vector<std::pair<uint32_t, int>> expected = {
      {1, 0}, {3, 0},                   // plane 5
      {1, 1}, {3, 1}, {1, 2},           // plane 4
      {0, 0}, {1, 3}, {1, 4},           // plane 3: patch 0 starts
      {0, 1}, {1, 5}, {0, 2}, {1, 6},   // plane 2
      {0, 3}, {1, 7}, {0, 4}, {1, 8},   // plane 1
      {0, 5}, {1, 9}, {0, 6}, {1, 10},  // plane 0
  };
  std::vector<std::pair<uint32_t, int>> got;
  for (const hf::TarpUnit &u : order.value()) got.emplace_back(u.patch, u.pass);
  EXPECT_EQ(got, expected);
  // Plans the bit planes cannot hold are refused.
  EXPECT_FALSE(hf::InterleavedTarpOrder({{3, 8}}, 0).ok());  // 3..0 has 7 passes
  EXPECT_FALSE(hf::InterleavedTarpOrder({{3, -1}}, 0).ok());
}

// ---- Files -------------------------------------------------------------------------------

std::string EncodeTorus(double bpp, hfdraco::HeightFieldEncodeReport *report) {
  const hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.03);
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(torus.points, {});
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = bpp;
  draco::EncoderBuffer buffer;
  EXPECT_TRUE(hfdraco::EncodeHeightField(*pc, o, &buffer, report).ok());
  return std::string(buffer.data(), buffer.size());
}

hf::PointList DecodePositions(const std::string &bytes, size_t length, std::string *error) {
  auto decoded = hfdraco::DecodeBuffer(bytes.data(), length);
  if (!decoded.ok()) {
    *error = decoded.status().error_msg_string();
    return {};
  }
  return hfdraco::ExtractPositions(*decoded.value()).value();
}

double RmsDistance(const hf::PointList &a, const hf::PointList &b) {
  double sum = 0;
  for (size_t i = 0; i < a.size(); ++i) sum += (a[i] - b[i]).squaredNorm();
  return std::sqrt(sum / static_cast<double>(a.size()));
}

TEST(TruncatedFiles, APrefixOfTheWaveletDataDecodesCoarserAndADamagedHeaderIsAnError) {
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = EncodeTorus(2.0, &report);
  const size_t stream = report.wavelet_bits / 8;
  const size_t stream_start = bytes.size() - stream;
  const size_t header_start = stream_start - report.wavelet_header_bits / 8;
  ASSERT_GT(stream, 1000u);
  std::string error;
  const hf::PointList full = DecodePositions(bytes, bytes.size(), &error);
  ASSERT_FALSE(full.empty()) << error;

  // Cut inside the tarp stream: every point is still there, closer to the full decode the
  // more bytes are kept.
  double previous = INFINITY;
  for (double fraction : {0.0, 0.1, 0.25, 0.5, 0.75, 0.95}) {
    SCOPED_TRACE(fraction);
    const size_t length = stream_start + static_cast<size_t>(fraction * stream);
    const hf::PointList cut = DecodePositions(bytes, length, &error);
    ASSERT_EQ(cut.size(), full.size()) << error;
    const double distance = RmsDistance(cut, full);
    EXPECT_LT(distance, previous);
    previous = distance;
  }
  EXPECT_GT(previous, 0.0);
  EXPECT_EQ(RmsDistance(DecodePositions(bytes, bytes.size(), &error), full), 0.0);
  // Half the stream is still a recognisable torus: far better than no heights at all.
  const hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.03);
  const double half = hf::ComputeGeometryErrors(
      torus.points, DecodePositions(bytes, stream_start + stream / 2, &error)).value().e_units;
  const double none = hf::ComputeGeometryErrors(
      torus.points, DecodePositions(bytes, stream_start, &error)).value().e_units;
  EXPECT_LT(half, 0.5 * none);

  // Cut anywhere before the tarp stream: an error.
  for (size_t length : {size_t{0}, size_t{5}, size_t{11}, size_t{40}, header_start / 2,
                        header_start, header_start + 1, stream_start - 1}) {
    SCOPED_TRACE(length);
    error.clear();
    EXPECT_TRUE(DecodePositions(bytes, length, &error).empty());
    EXPECT_FALSE(error.empty());
  }
}

// A geometry section of one patch with the given grid, `mask_bytes` bytes of 0x55 as masks.
std::vector<uint8_t> CraftedGeometry(uint32_t width, uint32_t height, uint64_t mask_bytes) {
  hf::StreamHeader s;
  s.num_patches = 1;
  hf::PatchHeader p;
  p.width = width;
  p.height = height;
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  hf::WritePatchHeader(s, p, &w);
  w.WriteExpGolomb(mask_bytes, 10);
  std::vector<uint8_t> bytes = w.bytes();
  bytes.resize(bytes.size() + mask_bytes, 0x55);
  return bytes;
}

TEST(ResourceCaps, GridCellsAreTiedToTheMaskBytes) {
  size_t consumed = 0;
  // 2^26 cells from 100 mask bytes: refused before anything is allocated.
  auto start = std::chrono::steady_clock::now();
  std::vector<uint8_t> g = CraftedGeometry(8192, 8192, 100);
  auto parsed = hf::ParseGeometrySection(g.data(), g.size(), &consumed);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("cells per byte"), std::string::npos)
      << parsed.status().message();
  // More than 2^27 cells whatever the bytes.
  g = CraftedGeometry(32768, 32768, 1);
  parsed = hf::ParseGeometrySection(g.data(), g.size(), &consumed);
  ASSERT_FALSE(parsed.ok());
  EXPECT_NE(parsed.status().message().find("cells"), std::string::npos);
  EXPECT_LT(Seconds(start), 1.0);  // nothing was decoded
  // At the cap: 1024 cells per byte decode (to garbage masks, or an empty-patch error).
  g = CraftedGeometry(1024, 100, 100);
  parsed = hf::ParseGeometrySection(g.data(), g.size(), &consumed);
  if (!parsed.ok()) {
    EXPECT_EQ(parsed.status().message().find("per byte"), std::string::npos);
  }
  EXPECT_EQ(hf::MinMaskBytes(1024 * 100), 100u);
  EXPECT_EQ(hf::MinMaskBytes(1024 * 100 + 1), 101u);
}

TEST(ResourceCaps, CellPassesAreTiedToTheBytes) {
  // A valid geometry section (one full 256 x 256 patch), then position headers.
  hf::StreamHeader s;
  s.num_patches = 1;
  s.height_min_exponent = -20;
  hf::PatchHeader p;
  p.width = 256;
  p.height = 256;
  hf::ArithmeticEncoder masks;
  std::vector<uint8_t> mask(256 * 256, 1);
  // (the mask coder is exercised elsewhere; a full mask keeps this test independent of it)
  hf::BitWriter w;
  hf::WriteStreamHeader(s, &w);
  hf::WritePatchHeader(s, p, &w);
  std::vector<uint8_t> geometry;
  {
    hf::MaskModels models;
    ASSERT_TRUE(hf::EncodeMask(mask, 256, 256, &masks, &models).ok());
    std::vector<uint8_t> m = masks.Finish();
    m.resize(std::max<size_t>(m.size(), hf::MinMaskBytes(256 * 256)), 0);
    w.WriteExpGolomb(m.size(), 10);
    geometry = w.bytes();
    geometry.insert(geometry.end(), m.begin(), m.end());
  }
  size_t consumed = 0;
  auto parsed = hf::ParseGeometrySection(geometry.data(), geometry.size(), &consumed);
  ASSERT_TRUE(parsed.ok()) << parsed.status().message();
  hf::GeometrySection g = std::move(parsed).value();
  const size_t mask_bytes = g.mask_bytes;

  // 103 passes over 65536 cells declared with 10 stream bytes: refused, quickly.
  hf::PositionHeader ph;
  ph.patches.resize(1);
  ph.patches[0].passes = 103;
  ph.patches[0].max_exponent = 31;
  ph.stream_bytes = 10;
  hf::BitWriter pw;
  hf::WritePositionHeader(s, ph, &pw);
  std::vector<uint8_t> section = pw.bytes();
  section.resize(section.size() + 10, 0x3c);
  const auto start = std::chrono::steady_clock::now();
  auto points = hf::DecodePositionSection(&g, section.data(), section.size(), &consumed);
  ASSERT_FALSE(points.ok());
  EXPECT_NE(points.status().message().find("cell passes"), std::string::npos)
      << points.status().message();
  // The same, declared long enough but cut short (a truncated file): decodes the passes the
  // bytes present allow, within the budget they give.
  const uint64_t needed = hf::MinPositionStreamBytes(65536ull * 103, mask_bytes);
  ph.stream_bytes = static_cast<uint32_t>(needed);
  hf::BitWriter tw;
  hf::WritePositionHeader(s, ph, &tw);
  section = tw.bytes();
  section.resize(section.size() + 10, 0x3c);
  hf::PositionDecodeInfo info;
  points = hf::DecodePositionSection(&g, section.data(), section.size(), &consumed, &info);
  ASSERT_TRUE(points.ok()) << points.status().message();
  EXPECT_TRUE(info.truncated);
  EXPECT_LT(info.units_decoded, info.units_planned);
  EXPECT_LE(65536ull * info.units_decoded, hf::kMaxCellPassesPerByte * (mask_bytes + 10));
  EXPECT_LT(Seconds(start), 5.0);
}

TEST(ResourceCaps, BitPlanesStayWithinBinary64) {
  hf::StreamHeader s;
  s.height_min_exponent = -30;
  for (int planes : {50, 51, 52, 60}) {
    hf::WaveletStreamHeader h;
    h.passes = 1;
    h.max_exponent = static_cast<int8_t>(s.height_min_exponent + planes);
    hf::BitWriter w;
    hf::WriteWaveletStreamHeader(s, h, &w);
    hf::BitReader r(w.bytes().data(), w.bytes().size());
    // planes + 1 bit planes: 52 at most.
    EXPECT_EQ(hf::ParseWaveletStreamHeader(s, &r, &h).ok(), planes + 1 <= hf::kMaxBitplanes)
        << planes;
  }
  // And at 52 planes the largest reconstruction stays below 2^(e_max + 1): all-ones data
  // makes every coefficient significant at the top and refines it up at every plane.
  const int width = 4, height = 1, e_min = 0, e_max = hf::kMaxBitplanes - 1;
  const hf::WaveletLayout layout =
      hf::MakeWaveletLayout(std::vector<uint8_t>(4, 1), width, height,
                            hf::WaveletMode::kShapeAdaptive, 0).value();
  const std::vector<uint8_t> ones(4096, 0xff);
  auto decoded = hf::DecodeInterleavedTarp({&layout}, {{e_max, 2 * (e_max - e_min) + 1}}, e_min,
                                           ones.data(), ones.size(), ones.size(), UINT64_MAX);
  ASSERT_TRUE(decoded.ok());
  for (double c : decoded.value().coefficients[0]) EXPECT_LT(std::abs(c), std::ldexp(1.0, e_max + 1));
}

TEST(ResourceCaps, OtherAttributesAreCappedPerPoint) {
  // A height-field file with colours; its colour descriptor rewritten to 255 float64
  // components (2040 bytes per point) must be refused before Draco allocates them.
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.05);
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(sphere.points, {});
  hftest::AddColours(pc.get(), [](uint32_t) { return std::array<uint8_t, 3>{10, 20, 30}; });
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 8;
  o.colour_codec = hfdraco::HeightFieldEncoderOptions::ColourCodec::kDraco;  // Draco's descriptors
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(hfdraco::EncodeHeightField(*pc, o, &buffer).ok());
  std::string bytes(buffer.data(), buffer.size());
  ASSERT_TRUE(hfdraco::DecodeBuffer(bytes.data(), bytes.size()).ok());
  size_t consumed = 0;
  const auto *data = reinterpret_cast<const uint8_t *>(bytes.data());
  auto geometry = hf::ParseGeometrySection(data + 11, bytes.size() - 11, &consumed);
  ASSERT_TRUE(geometry.ok());
  size_t layer_bytes = 0;
  ASSERT_TRUE(hf::DecodePointLayer(geometry.value().stream, data + 11 + consumed,
                                   bytes.size() - 11 - consumed, &layer_bytes)
                  .ok());
  // [u8 decoders = 2][0x00][0xC8][varint 1][u8 type][u8 data type][u8 components]...
  const size_t at = 11 + consumed + layer_bytes;
  ASSERT_EQ(static_cast<uint8_t>(bytes[at]), 2);
  ASSERT_EQ(static_cast<uint8_t>(bytes[at + 1]), 0x00);
  ASSERT_EQ(static_cast<uint8_t>(bytes[at + 4]), draco::GeometryAttribute::COLOR);
  bytes[at + 5] = static_cast<char>(draco::DT_FLOAT64);
  bytes[at + 6] = static_cast<char>(255);
  auto decoded = hfdraco::DecodeBuffer(bytes.data(), bytes.size());
  ASSERT_FALSE(decoded.ok());
  EXPECT_NE(decoded.status().error_msg_string().find("bytes per point"), std::string::npos)
      << decoded.status().error_msg_string();
}

TEST(ResourceCaps, TheEncoderPadsWhereARegularMaskWouldBreakTheCap) {
  // A dense, perfectly regular plane: one rectangular patch whose mask costs far less than a
  // byte per 1024 cells. The encoder pads the mask stream, and the file decodes.
  hf::PointList points;
  for (int y = 0; y < 300; ++y)
    for (int x = 0; x < 300; ++x) points.emplace_back(0.01 * x, 0.01 * y, 0.0);
  auto prepared_or = hf::PrepareHeightField(points, nullptr, hf::CodecOptions());
  ASSERT_TRUE(prepared_or.ok()) << prepared_or.status().message();
  const hf::PreparedHeightField &prepared = prepared_or.value();
  uint64_t cells = 0;
  for (const hf::Patch &patch : prepared.patches.patches) cells += patch.frame.cell_count();
  EXPECT_EQ(prepared.mask_bits / 8, hf::MinMaskBytes(cells));  // padded to the cap
  hf::RateTarget target;
  target.kind = hf::RateTarget::Kind::kSectionBytes;
  target.value = 2000;
  auto section = hf::AllocatePositions(prepared, target);
  ASSERT_TRUE(section.ok());
  size_t consumed = 0;
  auto geometry = hf::ParseGeometrySection(prepared.geometry_section.data(),
                                           prepared.geometry_section.size(), &consumed);
  ASSERT_TRUE(geometry.ok()) << geometry.status().message();
  auto decoded = hf::DecodePositionSection(&geometry.value(), section.value().bytes.data(),
                                           section.value().bytes.size(), &consumed);
  ASSERT_TRUE(decoded.ok()) << decoded.status().message();
  EXPECT_EQ(decoded.value().size(), prepared.resampled_points);
}

}  // namespace

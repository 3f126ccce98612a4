// Colours coded on the patch grids (issue 17): the layer's colour coder, the colour header's
// syntax, and the whole path through hfdraco::EncodeHeightField and DecodeBuffer.
#include <cmath>
#include <fstream>
#include <iterator>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "draco_ext/point_conversion.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/layer_colours.h"
#include "hfcore/coding/syntax.h"
#include "hfcore/colour_metrics.h"
#include "hfcore/geometry/colour_resampling.h"
#include "hfdraco/hfdraco.h"
#include "util/draco_fixtures.h"
#include "util/surfaces.h"

namespace {

using ColourCodec = hfdraco::HeightFieldEncoderOptions::ColourCodec;

TEST(LayerColours, RoundTripWithinHalfAStep) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 255.0);
  hf::PointList colours(500);
  for (hf::Vec3 &c : colours) c = hf::Vec3(u(rng), u(rng), u(rng));
  for (int k : {0, 3, 8}) {
    hf::PointList encoder_view;
    const std::vector<uint8_t> bytes = hf::EncodeLayerColours(colours, k, &encoder_view);
    const hf::PointList decoded = hf::DecodeLayerColours(bytes.data(), bytes.size(), colours.size(), k);
    ASSERT_EQ(decoded.size(), colours.size());
    for (size_t i = 0; i < colours.size(); ++i) {
      EXPECT_EQ(decoded[i], encoder_view[i]) << k << " " << i;  // the encoder knows the result
      // Half a step, or the clamp to the scale at the coarsest steps.
      EXPECT_LE((decoded[i] - colours[i]).cwiseAbs().maxCoeff(), std::ldexp(1.0, k - 1) + 1e-9 +
                                                                     (k == 8 ? 128.0 : 0.0));
    }
  }
  // Coarser steps cost fewer bytes.
  EXPECT_LT(hf::EncodeLayerColours(colours, 4).size(), hf::EncodeLayerColours(colours, 0).size());
  // Garbage decodes to colours on the scale.
  std::vector<uint8_t> garbage(64);
  for (uint8_t &b : garbage) b = static_cast<uint8_t>(rng());
  for (const hf::Vec3 &c : hf::DecodeLayerColours(garbage.data(), garbage.size(), 1000, 0))
    EXPECT_TRUE(c.minCoeff() >= -400 && c.maxCoeff() <= 700);
}

TEST(ColourSyntax, HeaderRoundTripsAndIsChecked) {
  hf::ColourHeader h;
  h.planes.resize(6);
  h.planes[0] = {5, 7};
  h.planes[4] = {4, 1};
  h.layer_step_exponent = 3;
  h.layer_bytes = 1234;
  h.stream_bytes = {99999, 7, 0};
  hf::BitWriter w;
  hf::WriteColourHeader(h, true, &w);
  hf::BitReader r(w.bytes().data(), w.bytes().size());
  hf::ColourHeader back;
  ASSERT_TRUE(hf::ParseColourHeader(2, true, &r, &back).ok());
  EXPECT_EQ(back.min_exponent, h.min_exponent);
  EXPECT_EQ(back.planes[0].passes, 7u);
  EXPECT_EQ(back.planes[0].max_exponent, 5);
  EXPECT_EQ(back.planes[4].passes, 1u);
  EXPECT_EQ(back.layer_step_exponent, 3);
  EXPECT_EQ(back.layer_bytes, 1234u);
  EXPECT_EQ(back.stream_bytes, (std::vector<uint32_t>{99999, 7, 0}));
  // Version 1 (one stream of all planes) is still read.
  h.version = hf::kColourSyntaxVersionOneStream;
  h.stream_bytes = {4321};
  hf::BitWriter w1;
  hf::WriteColourHeader(h, true, &w1);
  hf::BitReader r1(w1.bytes().data(), w1.bytes().size());
  ASSERT_TRUE(hf::ParseColourHeader(2, true, &r1, &back).ok());
  EXPECT_EQ(back.version, hf::kColourSyntaxVersionOneStream);
  EXPECT_EQ(back.stream_bytes, (std::vector<uint32_t>{4321}));
  EXPECT_EQ(hf::ColourStreamPlanes(1, 0, 2), (std::vector<size_t>{0, 1, 2, 3, 4, 5}));
  EXPECT_TRUE(hf::ColourStreamPlanes(1, 1, 2).empty());
  EXPECT_EQ(hf::ColourStreamPlanes(2, 1, 2), (std::vector<size_t>{1, 4}));
  // A wrong version, and a header cut short, are corrupt.
  std::vector<uint8_t> bad = w.bytes();
  bad[0] ^= 0xC0;  // version 2 -> 14
  hf::BitReader r2(bad.data(), bad.size());
  const hf::Status s = hf::ParseColourHeader(2, true, &r2, &back);
  EXPECT_EQ(s.code(), hf::Status::kCorruptData);
  EXPECT_NE(s.message().find("version"), std::string::npos);
  hf::BitReader r3(w.bytes().data(), 2);
  EXPECT_FALSE(hf::ParseColourHeader(2, true, &r3, &back).ok());
}

TEST(ColourResampling, NearestMeansFollowTheMetric) {
  // Targets denser than the sources take their nearest source's colour.
  const hf::PointList sources = {hf::Vec3(0, 0, 0), hf::Vec3(1, 0, 0)};
  const hf::PointList rgb = {hf::Vec3(255, 0, 0), hf::Vec3(0, 0, 255)};
  const hf::PointList targets = {hf::Vec3(0.1, 0, 0), hf::Vec3(0.2, 0, 0), hf::Vec3(0.9, 0, 0)};
  auto out = hf::ResampleColoursByNearest(sources, rgb, targets, 1);
  ASSERT_TRUE(out.ok());
  EXPECT_LT((out.value()[1] - hf::Bt709YCbCr(rgb[0])).norm(), 1e-9);
  EXPECT_LT((out.value()[2] - hf::Bt709YCbCr(rgb[1])).norm(), 1e-9);
  // Sparser targets: the mean of the sources around them.
  auto one = hf::ResampleColoursByNearest(sources, rgb, {hf::Vec3(0.4, 0, 0)}, 1);
  ASSERT_TRUE(one.ok());
  const hf::Vec3 mean = (hf::Bt709YCbCr(rgb[0]) * 1.5 + hf::Bt709YCbCr(rgb[1]) * 0.5) / 2.0;
  EXPECT_LT((one.value()[0] - mean).norm(), 1e-9);
  EXPECT_FALSE(hf::ResampleColoursByNearest(sources, {rgb[0]}, targets).ok());
}

// A plane with a colour gradient on one half and a checkerboard on the other.
std::unique_ptr<draco::PointCloud> ColouredTerrain(hf::PointList *rgb_out) {
  const hftest::SampledSurface s = hftest::SampleTerrain(1.0, 0.006, 0.05, 2.0);
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(s.points, {});
  draco::GeometryAttribute colour;
  colour.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, true, 3, 0);
  const int id = pc->AddAttribute(colour, true, pc->num_points());
  rgb_out->resize(s.points.size());
  for (uint32_t i = 0; i < pc->num_points(); ++i) {
    const hf::Vec3 &p = s.points[i];
    uint8_t rgb[3];
    if (p.x() < 0.5) {
      rgb[0] = static_cast<uint8_t>(std::lround(std::clamp(255.0 * p.y(), 0.0, 255.0)));
      rgb[1] = static_cast<uint8_t>(std::lround(std::clamp(400.0 * p.x(), 0.0, 255.0)));
      rgb[2] = 90;
    } else {
      const bool dark = (static_cast<int>(std::floor(p.x() * 8)) + static_cast<int>(std::floor(p.y() * 8))) % 2;
      rgb[0] = rgb[1] = rgb[2] = dark ? 40 : 220;
    }
    pc->attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i), rgb);
    (*rgb_out)[i] = hf::Vec3(rgb[0], rgb[1], rgb[2]);
  }
  return pc;
}

std::string Encode(const draco::PointCloud &pc, const hfdraco::HeightFieldEncoderOptions &o,
                   hfdraco::HeightFieldEncodeReport *report = nullptr) {
  draco::EncoderBuffer buffer;
  const draco::Status status = hfdraco::EncodeHeightField(pc, o, &buffer, report);
  EXPECT_TRUE(status.ok()) << status.error_msg_string();
  return std::string(buffer.data(), buffer.size());
}

// Y, Cb, Cr PSNR of a decoded file against the input.
std::array<double, 3> ColourPsnr(const draco::PointCloud &input, const hf::PointList &input_rgb,
                                 const std::string &bytes, bool *has_colour = nullptr) {
  auto decoded = hfdraco::DecodeBuffer(bytes.data(), bytes.size());
  EXPECT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
  if (!decoded.ok()) return {0, 0, 0};
  const draco::PointCloud &out = *decoded.value();
  const draco::PointAttribute *c = out.GetNamedAttribute(draco::GeometryAttribute::COLOR);
  if (has_colour) *has_colour = c != nullptr;
  if (c == nullptr) return {0, 0, 0};
  EXPECT_EQ(c->data_type(), draco::DT_UINT8);
  auto errors = hf::ComputeColourErrors(hfdraco::ExtractPositions(input).value(), input_rgb,
                                        hfdraco::ExtractPositions(out).value(),
                                        hfdraco::ExtractColours(out));
  EXPECT_TRUE(errors.ok());
  return errors.ok() ? errors.value().psnr : std::array<double, 3>{0, 0, 0};
}

TEST(GridColours, RoundTripWithinTheRateAndAPsnrBound) {
  hf::PointList rgb;
  const std::unique_ptr<draco::PointCloud> pc = ColouredTerrain(&rgb);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 6.0;
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = Encode(*pc, o, &report);
  EXPECT_TRUE(report.colour_coded);
  EXPECT_GT(report.colour_bits, 0u);
  EXPECT_LE(8.0 * bytes.size(), 6.0 * pc->num_points());
  EXPECT_EQ(report.container_bits + report.stream_header_bits + report.patch_header_bits +
                report.mask_bits + report.layer_bits + report.wavelet_header_bits +
                report.wavelet_bits + report.colour_bits,
            8 * bytes.size());
  const std::array<double, 3> psnr = ColourPsnr(*pc, rgb, bytes);
  EXPECT_GT(psnr[0], 30.0);
  EXPECT_GT(psnr[1], 30.0);
  EXPECT_GT(psnr[2], 30.0);
  // Pinned share: the colour section takes what it is given, and the file stays in -bpp.
  o.colour_bits_per_point = 0.5;
  hfdraco::HeightFieldEncodeReport pinned;
  const std::string small = Encode(*pc, o, &pinned);
  EXPECT_LE(pinned.colour_bits, 0.5 * pc->num_points());
  EXPECT_GT(pinned.colour_bits, 0.4 * pc->num_points());
  EXPECT_LE(8.0 * small.size(), 6.0 * pc->num_points());
  const std::array<double, 3> coarse = ColourPsnr(*pc, rgb, small);
  EXPECT_LT(coarse[0], psnr[0]);  // fewer colour bits, a coarser colour
  EXPECT_GT(coarse[0], 20.0);
  // Stock colours remain: Draco's coder, the nearest input point's exact colour.
  o.colour_bits_per_point = 0;
  o.colour_codec = ColourCodec::kDraco;
  hfdraco::HeightFieldEncodeReport stock;
  const std::string stock_bytes = Encode(*pc, o, &stock);
  EXPECT_FALSE(stock.colour_coded);
  bool has_colour = false;
  ColourPsnr(*pc, rgb, stock_bytes, &has_colour);
  EXPECT_TRUE(has_colour);
}

TEST(GridColours, TruncationGivesCoarserColoursAndDamageNoCrash) {
  hf::PointList rgb;
  const std::unique_ptr<draco::PointCloud> pc = ColouredTerrain(&rgb);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 4.0;
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = Encode(*pc, o, &report);
  ASSERT_TRUE(report.colour_coded);
  const double full = ColourPsnr(*pc, rgb, bytes)[0];
  // The colour stream ends the file: cut into it, colours get coarser, positions stay.
  const size_t colour_bytes = report.colour_bits / 8;
  const std::string cut = bytes.substr(0, bytes.size() - colour_bytes / 2);
  bool has_colour = false;
  const double half = ColourPsnr(*pc, rgb, cut, &has_colour)[0];
  EXPECT_TRUE(has_colour);
  EXPECT_LT(half, full);
  EXPECT_GT(half, 10.0);
  // Cut before the colour section: every point grey, but a cloud.
  const std::string none = bytes.substr(0, bytes.size() - colour_bytes);
  auto grey = hfdraco::DecodeBuffer(none.data(), none.size());
  ASSERT_TRUE(grey.ok()) << grey.status().error_msg_string();
  const hf::PointList grey_rgb = hfdraco::ExtractColours(*grey.value());
  ASSERT_FALSE(grey_rgb.empty());
  EXPECT_EQ(grey_rgb[0], hf::Vec3(128, 128, 128));
  // Damaged colour bytes: an error or a cloud, never a crash.
  std::mt19937 rng(11);
  for (int trial = 0; trial < 40; ++trial) {
    std::string damaged = bytes;
    const size_t at = bytes.size() - colour_bytes + rng() % colour_bytes;
    damaged[at] ^= static_cast<char>(1 << (rng() % 8));
    auto result = hfdraco::DecodeBuffer(damaged.data(), damaged.size());
    if (result.ok()) {
      EXPECT_NE(result.value()->GetNamedAttribute(draco::GeometryAttribute::COLOR), nullptr);
    }
  }
}

// FNV-1a of every point's float32 x, y, z and 8-bit R, G, B, in order (a PLY's vertex data).
uint64_t PositionsAndColoursHash(const draco::PointCloud &pc) {
  const draco::PointAttribute *xyz = pc.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute *rgb = pc.GetNamedAttribute(draco::GeometryAttribute::COLOR);
  EXPECT_NE(xyz, nullptr);
  EXPECT_NE(rgb, nullptr);
  if (xyz == nullptr || rgb == nullptr) return 0;
  uint64_t hash = 0xcbf29ce484222325ull;
  const auto add = [&hash](const void *data, size_t size) {
    for (size_t k = 0; k < size; ++k) {
      hash ^= static_cast<const uint8_t *>(data)[k];
      hash *= 0x100000001b3ull;
    }
  };
  for (draco::PointIndex i(0); i < pc.num_points(); ++i) {
    float p[3];
    uint8_t c[3];
    xyz->GetMappedValue(i, p);
    rgb->GetMappedValue(i, c);
    add(p, sizeof(p));
    add(c, sizeof(c));
  }
  return hash;
}

// testdata/colour_v1.drc: made by the encoder of colour syntax version 1 (one tarp stream of
// all planes; commit a5a4e8f, hfdraco_make_surface -n 4000 -colors, then hfdraco_encoder
// -method heightfield -bpp 8). Version 2 writes a stream per channel; version 1 files must still
// decode, on any thread count, to what that commit's decoder gave (the hash of its PLY's vertex
// data).
TEST(GridColours, VersionOneFilesStillDecode) {
  std::ifstream in(std::string(HFDRACO_TESTDATA_DIR) + "/colour_v1.drc", std::ios::binary);
  ASSERT_TRUE(in) << "testdata/colour_v1.drc missing";
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const int threads : {1, 2, 3}) {
    auto decoded = hfdraco::DecodeBuffer(bytes.data(), bytes.size(), threads);
    ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
    ASSERT_EQ(decoded.value()->num_points(), 5966u);
    EXPECT_EQ(PositionsAndColoursHash(*decoded.value()), 0x583e5bee6cb4e6acull)
        << threads << " threads";
  }
}

// The three colour streams and the position stream are decoded as tasks on the decoder's
// threads: the same cloud for any count, whole or cut inside the colour or position section.
TEST(GridColours, SameCloudForAnyThreadCountWholeOrCut) {
  hf::PointList rgb;
  const std::unique_ptr<draco::PointCloud> pc = ColouredTerrain(&rgb);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 5.0;
  hfdraco::HeightFieldEncodeReport report;
  const std::string bytes = Encode(*pc, o, &report);
  ASSERT_TRUE(report.colour_coded);
  const size_t colour_bytes = report.colour_bits / 8;
  for (const size_t cut : {size_t{0}, colour_bytes / 3, 2 * colour_bytes / 3, colour_bytes + 40}) {
    SCOPED_TRACE("cut " + std::to_string(cut));
    const std::string file = bytes.substr(0, bytes.size() - cut);
    uint64_t reference = 0;
    for (const int threads : {1, 2, 3}) {
      auto decoded = hfdraco::DecodeBuffer(file.data(), file.size(), threads);
      ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
      const uint64_t hash = PositionsAndColoursHash(*decoded.value());
      if (threads == 1) reference = hash;
      EXPECT_EQ(hash, reference) << threads << " threads";
    }
  }
}

TEST(GridColours, BadColourOptionsAreRefused) {
  hf::PointList rgb;
  const std::unique_ptr<draco::PointCloud> pc = ColouredTerrain(&rgb);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 2.0;
  o.colour_bits_per_point = 2.0;
  draco::EncoderBuffer buffer;
  draco::Status s = hfdraco::EncodeHeightField(*pc, o, &buffer);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error_msg_string().find("colour bits per point"), std::string::npos);
  o.colour_bits_per_point = 0;
  o.colour_weight = -1;
  s = hfdraco::EncodeHeightField(*pc, o, &buffer);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.error_msg_string().find("colour weight"), std::string::npos);
}

}  // namespace

namespace {

// Normals derived from the decoded height fields (issue 17 item 5): no bits, close to the
// surface's, the same for any thread count, and still there in a cut file.
TEST(DerivedNormalsInFiles, ZeroBitsCloseToTheSurfaceAndThreadIndependent) {
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.03);
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(sphere.points, sphere.normals);
  hfdraco::HeightFieldEncoderOptions o;
  o.bits_per_point = 4.0;
  o.normals = hfdraco::HeightFieldEncoderOptions::NormalsMode::kDerived;
  hfdraco::HeightFieldEncodeReport report;
  const std::string derived = Encode(*pc, o, &report);
  EXPECT_TRUE(report.normals_derived);
  EXPECT_LE(8.0 * derived.size(), 4.0 * pc->num_points());
  // Coded normals cost bits the derived ones leave to the geometry.
  o.normals = hfdraco::HeightFieldEncoderOptions::NormalsMode::kCoded;
  hfdraco::HeightFieldEncodeReport coded_report;
  Encode(*pc, o, &coded_report);
  EXPECT_GT(report.wavelet_bits, coded_report.wavelet_bits);
  for (int threads : {1, 2}) {
    auto decoded = hfdraco::DecodeBuffer(derived.data(), derived.size(), threads);
    ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
    const draco::PointCloud &out = *decoded.value();
    const draco::PointAttribute *normals = out.GetNamedAttribute(draco::GeometryAttribute::NORMAL);
    ASSERT_NE(normals, nullptr);
    EXPECT_EQ(normals->data_type(), draco::DT_FLOAT32);
    const hf::PointList positions = hfdraco::ExtractPositions(out).value();
    size_t close = 0;
    for (uint32_t i = 0; i < out.num_points(); ++i) {
      float n[3];
      normals->GetValue(normals->mapped_index(draco::PointIndex(i)), n);
      const hf::Vec3 v(n[0], n[1], n[2]);
      EXPECT_NEAR(v.norm(), 1.0, 1e-5);
      close += v.dot(positions[i].normalized()) > std::cos(10.0 * M_PI / 180.0);
    }
    EXPECT_GE(close, 0.98 * out.num_points()) << threads;
  }
  // The two thread counts decode the same normals: the decoder's, as the encoder saw them.
  auto one = hfdraco::DecodeBuffer(derived.data(), derived.size(), 1);
  auto two = hfdraco::DecodeBuffer(derived.data(), derived.size(), 2);
  ASSERT_TRUE(one.ok() && two.ok());
  const hf::PointList n1 = hfdraco::ExtractVec3Attribute(*one.value(), draco::GeometryAttribute::NORMAL);
  const hf::PointList n2 = hfdraco::ExtractVec3Attribute(*two.value(), draco::GeometryAttribute::NORMAL);
  EXPECT_EQ(n1, n2);
  // Cut into the position stream: coarser heights, normals derived from them.
  const std::string cut = derived.substr(0, derived.size() * 9 / 10);
  auto coarse = hfdraco::DecodeBuffer(cut.data(), cut.size());
  ASSERT_TRUE(coarse.ok()) << coarse.status().error_msg_string();
  EXPECT_NE(coarse.value()->GetNamedAttribute(draco::GeometryAttribute::NORMAL), nullptr);
}

}  // namespace

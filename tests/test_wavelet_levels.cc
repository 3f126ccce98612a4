// Per-patch wavelet levels (hfcore/encoder.h ChooseWaveletLevels, syntax version 5): at a low
// rate small grids get fewer levels, the rewritten geometry section names them, decodes with
// them, and the cut in the same budget has less height distortion.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "hfcore/coding/wavelet.h"
#include "hfcore/decoder.h"
#include "hfcore/encoder.h"
#include "util/surfaces.h"

namespace {

hf::PreparedHeightField SparseTorus() {
  const hftest::SampledSurface torus = hftest::SampleTorus(1.0, 0.35, 0.03);
  hf::CodecOptions options;
  options.geometry.parameterization.sampling_scale = 0.15;  // small grids, as at low rates
  auto prepared = hf::PrepareHeightField(torus.points, &torus.normals, options);
  EXPECT_TRUE(prepared.ok()) << prepared.status().message();
  return prepared.ok() ? std::move(prepared).value() : hf::PreparedHeightField();
}

hf::PositionSection Cut(const hf::PreparedHeightField &p, double bytes) {
  hf::RateTarget target;
  target.kind = hf::RateTarget::Kind::kSectionBytes;
  target.value = bytes;
  auto section = hf::AllocatePositions(p, target);
  EXPECT_TRUE(section.ok()) << section.status().message();
  return section.ok() ? std::move(section).value() : hf::PositionSection();
}

TEST(WaveletLevels, LowRatesGiveSmallGridsFewerLevelsAndTheSectionDecodes) {
  const hf::PreparedHeightField full = SparseTorus();
  ASSERT_GE(full.patches.patches.size(), 3u);
  ASSERT_FALSE(full.stream.per_patch_levels);
  hf::RateTarget lossless;
  const size_t all_bytes = hf::AllocatePositions(full, lossless).value().bytes.size();
  const double budget = 0.1 * static_cast<double>(all_bytes);
  const hf::PositionSection before = Cut(full, budget);
  ASSERT_GT(before.lambda, 0.0);

  size_t changed = 0;
  auto chosen_or = hf::ChooseWaveletLevels(full, before.lambda, 2, &changed);
  ASSERT_TRUE(chosen_or.ok()) << chosen_or.status().message();
  const hf::PreparedHeightField &chosen = chosen_or.value();
  ASSERT_GT(changed, 0u);
  EXPECT_TRUE(chosen.stream.per_patch_levels);
  size_t fewer = 0;
  for (size_t i = 0; i < chosen.headers.size(); ++i) {
    const hf::Patch &p = chosen.patches.patches[i];
    const int asked = hf::PatchWaveletLevels(chosen.stream, chosen.headers[i]);
    EXPECT_GE(asked, 1);
    EXPECT_LE(asked, chosen.stream.wavelet_levels);
    EXPECT_EQ(chosen.layouts[i].levels.size(),
              static_cast<size_t>(hf::EffectiveWaveletLevels(p.frame.width, p.frame.height, asked)));
    fewer += asked < chosen.stream.wavelet_levels;
  }
  EXPECT_EQ(fewer, changed);

  // In the same budget the cut is better.
  const hf::PositionSection after = Cut(chosen, budget);
  EXPECT_LT(after.distortion, before.distortion);
  EXPECT_LE(after.bytes.size(), static_cast<size_t>(budget));

  // The decoder reads the levels from the section and gets every point back losslessly.
  size_t consumed = 0;
  auto geometry = hf::ParseGeometrySection(chosen.geometry_section.data(),
                                           chosen.geometry_section.size(), &consumed);
  ASSERT_TRUE(geometry.ok()) << geometry.status().message();
  EXPECT_EQ(consumed, chosen.geometry_section.size());
  for (size_t i = 0; i < chosen.layouts.size(); ++i)
    EXPECT_EQ(geometry.value().layouts[i].levels.size(), chosen.layouts[i].levels.size()) << i;
  auto section = hf::AllocatePositions(chosen, lossless);
  ASSERT_TRUE(section.ok());
  auto points = hf::DecodePositionSection(&geometry.value(), section.value().bytes.data(),
                                          section.value().bytes.size(), &consumed);
  ASSERT_TRUE(points.ok()) << points.status().message();
  const hf::PointList expected = hf::ReconstructPoints(chosen.patches);
  ASSERT_EQ(points.value().size(), expected.size());
  double worst = 0;
  for (size_t i = 0; i < expected.size(); ++i)
    worst = std::max(worst, (points.value()[i] - expected[i]).norm());
  EXPECT_LT(worst, 1e-5);
}

TEST(WaveletLevels, NoPriceOrOneLevelLeavesTheFieldAsItIs) {
  const hf::PreparedHeightField full = SparseTorus();
  size_t changed = 7;
  auto same = hf::ChooseWaveletLevels(full, 0.0, 2, &changed);
  ASSERT_TRUE(same.ok());
  EXPECT_EQ(changed, 0u);
  EXPECT_EQ(same.value().geometry_section, full.geometry_section);
  hf::PreparedHeightField one = full;
  one.stream.wavelet_levels = 1;  // nothing fewer to choose
  auto unchanged = hf::ChooseWaveletLevels(one, 1e3, 2, &changed);
  ASSERT_TRUE(unchanged.ok());
  EXPECT_EQ(changed, 0u);
  EXPECT_FALSE(unchanged.value().stream.per_patch_levels);
}

}  // namespace

// The height-field method through the command-line tools.
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>

#include <gtest/gtest.h>

#include "draco/compression/encode.h"

#include "util/draco_fixtures.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

using hftest::RunCommand;
using hftest::ToolPath;

class HeightFieldTools : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per test: ctest runs the tests of this file in parallel.
    dir_ = hftest::TempDir(std::string("heightfield_tools_") +
                           ::testing::UnitTest::GetInstance()->current_test_info()->name());
    input_ = dir_ + "/terrain.ply";
    const hftest::SampledSurface terrain = hftest::SampleTerrain(1.0, 0.008, 0.05, 9.0);
    ASSERT_TRUE(hftest::WriteWithDraco(*hftest::MakeDracoPointCloud(terrain.points, {}), input_));
  }
  std::string dir_, input_;
};

TEST_F(HeightFieldTools, EncodeDecodeMeasure) {
  const std::string drc = dir_ + "/t.drc", ply = dir_ + "/t.ply", dump = dir_ + "/res.ply";
  auto enc = RunCommand(ToolPath("hfdraco_encoder") + " -i " + input_ + " -o " + drc +
                        " -method heightfield -bpp 2 -quiet -dump_resampled " + dump);
  ASSERT_EQ(enc.exit_code, 0) << enc.output;
  EXPECT_NE(enc.output.find("Method: heightfield"), std::string::npos) << enc.output;
  EXPECT_NE(enc.output.find("Target: 2.0000 bits per input point (met)"), std::string::npos);
  EXPECT_NE(enc.output.find(" patch "), std::string::npos);  // the per-patch table
  EXPECT_TRUE(hftest::FileExists(dump));

  auto dec = RunCommand(ToolPath("hfdraco_decoder") + " -i " + drc + " -o " + ply);
  ASSERT_EQ(dec.exit_code, 0) << dec.output;
  EXPECT_TRUE(hftest::FileExists(ply));
  // -threads changes the time only: the same PLY bytes on one thread and on three.
  for (int threads : {1, 3}) {
    const std::string threaded = dir_ + "/t" + std::to_string(threads) + ".ply";
    auto again = RunCommand(ToolPath("hfdraco_decoder") + " -threads " + std::to_string(threads) +
                            " -i " + drc + " -o " + threaded);
    ASSERT_EQ(again.exit_code, 0) << again.output;
    EXPECT_EQ(hftest::ReadFileBytes(threaded), hftest::ReadFileBytes(ply)) << threads;
  }

  auto metrics = RunCommand(ToolPath("hfdraco_metrics") + " -json " + input_ + " " + drc);
  ASSERT_EQ(metrics.exit_code, 0) << metrics.output;
  EXPECT_NE(metrics.output.find("\"e_units\""), std::string::npos);
  auto metrics_ply = RunCommand(ToolPath("hfdraco_metrics") + " -json " + input_ + " " + ply);
  ASSERT_EQ(metrics_ply.exit_code, 0);
  // Same numbers from the .drc (decoded in the tool) and from the decoded PLY.
  auto numbers = [](const std::string &json) {
    const size_t begin = json.find("\"original_points\"");
    return json.substr(begin, json.find("\"seconds\"") - begin);
  };
  EXPECT_EQ(numbers(metrics.output), numbers(metrics_ply.output));
}

TEST_F(HeightFieldTools, StockDracoDecoderRefusesCleanly) {
  if (!hftest::FileExists("/usr/bin/draco_decoder")) GTEST_SKIP() << "draco_decoder not installed";
  const std::string drc = dir_ + "/t.drc";
  ASSERT_EQ(RunCommand(ToolPath("hfdraco_encoder") + " -i " + input_ + " -o " + drc +
                       " -method heightfield -quiet")
                .exit_code,
            0);
  auto stock = RunCommand("/usr/bin/draco_decoder -i " + drc + " -o " + dir_ + "/stock.ply");
  EXPECT_NE(stock.exit_code, 0);
  // draco_decoder exits with -1 (255); 129..159 would be a signal.
  EXPECT_FALSE(stock.exit_code > 128 && stock.exit_code < 160) << "draco_decoder crashed";
  EXPECT_NE(stock.output.find("Unsupported encoding method"), std::string::npos) << stock.output;
}

TEST_F(HeightFieldTools, QualityTargetIsReported) {
  auto enc = RunCommand(ToolPath("hfdraco_encoder") + " -i " + input_ + " -o " + dir_ +
                        "/q.drc -method heightfield -psnr 75 -quiet");
  ASSERT_EQ(enc.exit_code, 0) << enc.output;
  EXPECT_NE(enc.output.find("Target: PSNR 75.00 dB"), std::string::npos) << enc.output;
  EXPECT_NE(enc.output.find("(met)"), std::string::npos) << enc.output;
}

TEST_F(HeightFieldTools, UnreachableRateIsNamedWithTheSmallestSize) {
  const std::string drc = dir_ + "/tiny.drc";
  auto enc = RunCommand(ToolPath("hfdraco_encoder") + " -i " + input_ + " -o " + drc +
                        " -method heightfield -bpp 0.002 -quiet");
  ASSERT_EQ(enc.exit_code, 0) << enc.output;
  EXPECT_NE(enc.output.find("warning: the target of 0.0020 bits per point cannot be met; the "
                            "smallest reachable size is "),
            std::string::npos)
      << enc.output;
  // No attributes besides the positions: nothing else to blame.
  EXPECT_EQ(enc.output.find("coder carries"), std::string::npos) << enc.output;
  // The size named is the file written.
  const std::string named = "smallest reachable size is " + std::to_string(hftest::FileSize(drc)) +
                            " bytes";
  EXPECT_NE(enc.output.find(named), std::string::npos) << enc.output;
}

// Where the attributes Draco codes fill the file (a LAS file's intensity), the warning says so.
TEST_F(HeightFieldTools, UnreachableRateNamesTheAttributesThatFillTheFile) {
  const hftest::SampledSurface terrain = hftest::SampleTerrain(1.0, 0.01, 0.05, 9.0);
  std::unique_ptr<draco::PointCloud> pc = hftest::MakeDracoPointCloud(terrain.points, {});
  draco::GeometryAttribute generic;
  generic.Init(draco::GeometryAttribute::GENERIC, nullptr, 1, draco::DT_UINT16, false, 2, 0);
  const int id = pc->AddAttribute(generic, true, static_cast<uint32_t>(pc->num_points()));
  uint32_t state = 12345;
  for (draco::PointIndex i(0); i < pc->num_points(); ++i) {
    state = state * 1664525u + 1013904223u;  // noise: about 16 bits a point whatever the coder
    const uint16_t value = static_cast<uint16_t>(state >> 16);
    pc->attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i.value()), &value);
  }
  draco::Encoder encoder;
  encoder.SetEncodingMethod(draco::POINT_CLOUD_SEQUENTIAL_ENCODING);
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(encoder.EncodePointCloudToBuffer(*pc, &buffer).ok());
  const std::string input = dir_ + "/noisy.drc", drc = dir_ + "/noisy_hf.drc";
  {
    std::FILE *f = std::fopen(input.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    ASSERT_EQ(std::fwrite(buffer.data(), 1, buffer.size(), f), buffer.size());
    std::fclose(f);
  }
  auto enc = RunCommand(ToolPath("hfdraco_encoder") + " -i " + input + " -o " + drc +
                        " -method heightfield -bpp 4 -quiet");
  ASSERT_EQ(enc.exit_code, 0) << enc.output;
  EXPECT_NE(enc.output.find("cannot be met"), std::string::npos) << enc.output;
  EXPECT_NE(enc.output.find("bits per point are the attributes Draco's coder carries (GENERIC)"),
            std::string::npos)
      << enc.output;
  // Without them the rate is met, and no such warning.
  auto skipped = RunCommand(ToolPath("hfdraco_encoder") + " -i " + input + " -o " + drc +
                            " -method heightfield -bpp 4 -quiet --skip GENERIC");
  ASSERT_EQ(skipped.exit_code, 0) << skipped.output;
  EXPECT_EQ(skipped.output.find("warning"), std::string::npos) << skipped.output;
}

TEST_F(HeightFieldTools, MeshesNeedPointCloudFlag) {
  const std::string mesh = dir_ + "/torus.ply";
  ASSERT_TRUE(hftest::WriteWithDraco(*hftest::MakeTorusMesh(60, 30, false, false), mesh));
  auto refused = RunCommand(ToolPath("hfdraco_encoder") + " -i " + mesh + " -o " + dir_ +
                            "/m.drc -method heightfield -quiet");
  EXPECT_EQ(refused.exit_code, 1);
  EXPECT_NE(refused.output.find("add -point_cloud"), std::string::npos) << refused.output;
  auto ok = RunCommand(ToolPath("hfdraco_encoder") + " -i " + mesh + " -o " + dir_ +
                       "/m.drc -method heightfield -point_cloud -quiet");
  EXPECT_EQ(ok.exit_code, 0) << ok.output;
}

TEST_F(HeightFieldTools, TruncatedFileFailsWithAMessage) {
  const std::string drc = dir_ + "/t.drc";
  ASSERT_EQ(RunCommand(ToolPath("hfdraco_encoder") + " -i " + input_ + " -o " + drc +
                       " -method heightfield -quiet")
                .exit_code,
            0);
  const std::string bytes = hftest::ReadFileBytes(drc);
  hftest::WriteFileBytes(dir_ + "/cut.drc", bytes.substr(0, 30));
  auto dec = RunCommand(ToolPath("hfdraco_decoder") + " -i " + dir_ + "/cut.drc -o " + dir_ +
                        "/cut.ply");
  EXPECT_EQ(dec.exit_code, 1) << dec.output;
  EXPECT_NE(dec.output.find("error"), std::string::npos) << dec.output;
  EXPECT_FALSE(hftest::FileExists(dir_ + "/cut.ply"));
}

// hfdraco_bench's geometry-only row (-color_codecs none) beside the grid-colour one, at the
// same rate: no colour bits and no colour PSNR in it, colour bits and PSNR in the other.
TEST_F(HeightFieldTools, BenchComparesColouredAndGeometryOnlyFiles) {
  const std::string coloured = dir_ + "/coloured.ply";
  ASSERT_EQ(RunCommand(ToolPath("hfdraco_make_surface") + " -n 3000 -colors -o " + coloured)
                .exit_code,
            0);
  const auto run = RunCommand(ToolPath("hfdraco_bench") + " -i " + coloured +
                              " -codecs heightfield -bpp 5 -color_codecs heightfield,none "
                              "-runs 1 -no_memory -threads 1 -quiet");
  ASSERT_EQ(run.exit_code, 0) << run.output;
  const size_t grid = run.output.find("bpp=5 col=grid");
  const size_t none = run.output.find("bpp=5 col=none");
  ASSERT_NE(grid, std::string::npos) << run.output;
  ASSERT_NE(none, std::string::npos) << run.output;
  const auto line = [&run](size_t at) {
    const size_t end = run.output.find('\n', run.output.find('\n', at) + 1);  // row + extras
    return run.output.substr(at, end - at);
  };
  EXPECT_NE(line(none).find("colour_bits=0"), std::string::npos) << line(none);
  EXPECT_EQ(line(grid).find("colour_bits=0"), std::string::npos) << line(grid);
  // Colour PSNR columns: numbers for the grid row, dashes for the geometry-only one.
  EXPECT_NE(line(none).find("      -       -       -"), std::string::npos) << line(none);
  EXPECT_EQ(line(grid).find("      -       -       -"), std::string::npos) << line(grid);
  const auto bad = RunCommand(ToolPath("hfdraco_bench") + " -i " + coloured +
                              " -color_codecs heightfield,grey");
  EXPECT_EQ(bad.exit_code, 1);
  EXPECT_NE(bad.output.find("unknown colour codec 'grey'"), std::string::npos) << bad.output;
}

}  // namespace

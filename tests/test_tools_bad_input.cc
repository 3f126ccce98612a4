// Bad input to hfdraco_encoder / hfdraco_decoder: every case must end in a clear message and a
// non-zero exit code, never a crash (an exit code >= 128 means a signal) or an output file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "draco_ext/method_ids.h"
#include "util/draco_fixtures.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

std::string CurrentTestName() {
  return ::testing::UnitTest::GetInstance()->current_test_info()->name();
}

class ToolsBadInputTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = hftest::TempDir("bad_input_" + CurrentTestName());
    encoder_ = hftest::ToolPath("hfdraco_encoder");
    decoder_ = hftest::ToolPath("hfdraco_decoder");
    ASSERT_TRUE(hftest::FileExists(encoder_)) << encoder_;
    ASSERT_TRUE(hftest::FileExists(decoder_)) << decoder_;
    const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.08);
    ASSERT_TRUE(
        hftest::WriteWithDraco(*hftest::MakeDracoPointCloud(sphere.points, {}), Path("good.ply")));
    const hftest::CommandResult encoded =
        hftest::RunCommand(encoder_ + " -i " + Path("good.ply") + " -o " + Path("good.drc"));
    ASSERT_EQ(encoded.exit_code, 0) << encoded.output;
    good_drc_ = hftest::ReadFileBytes(Path("good.drc"));
    ASSERT_GT(good_drc_.size(), 100u);
  }

  std::string Path(const std::string &name) const { return dir_ + "/" + name; }

  // Runs `command`; expects a failure exit (not a signal), `message` in the output and no file
  // at `must_not_exist` (if given).
  void ExpectCleanFailure(const std::string &command, const std::string &message,
                          const std::string &must_not_exist = "") {
    SCOPED_TRACE(command);
    const hftest::CommandResult result = hftest::RunCommand(command);
    EXPECT_NE(result.exit_code, 0) << result.output;
    EXPECT_GT(result.exit_code, 0) << "could not run the tool";
    EXPECT_LT(result.exit_code, 128) << "killed by a signal\n" << result.output;
    EXPECT_NE(result.output.find(message), std::string::npos)
        << "expected '" << message << "' in:\n"
        << result.output;
    if (!must_not_exist.empty()) {
      EXPECT_FALSE(hftest::FileExists(must_not_exist));
    }
  }

  std::string dir_, encoder_, decoder_, good_drc_;
};

TEST_F(ToolsBadInputTest, MissingInputFile) {
  const std::string out = Path("out.drc");
  ExpectCleanFailure(encoder_ + " -i " + Path("nope.ply") + " -o " + out, "no such file", out);
  ExpectCleanFailure(decoder_ + " -i " + Path("nope.drc") + " -o " + Path("out.ply"),
                     "no such file", Path("out.ply"));
  ExpectCleanFailure(encoder_ + " -i " + dir_ + " -o " + out, "not a regular file", out);
}

TEST_F(ToolsBadInputTest, EmptyFile) {
  hftest::WriteFileBytes(Path("empty.drc"), "");
  hftest::WriteFileBytes(Path("empty.ply"), "");
  ExpectCleanFailure(decoder_ + " -i " + Path("empty.drc") + " -o " + Path("o.ply"), "is empty",
                     Path("o.ply"));
  ExpectCleanFailure(encoder_ + " -i " + Path("empty.ply") + " -o " + Path("o.drc"), "is empty",
                     Path("o.drc"));
  ExpectCleanFailure(encoder_ + " -i " + Path("empty.drc") + " -o " + Path("o.drc"), "is empty",
                     Path("o.drc"));
}

TEST_F(ToolsBadInputTest, NotADracoFile) {
  hftest::WriteFileBytes(Path("text.drc"), "this is not a Draco bitstream at all\n");
  hftest::WriteFileBytes(Path("short.drc"), "DR");  // a prefix of the magic: truncated
  hftest::WriteFileBytes(Path("dracx.drc"), "DRACX\x02\x02\x00\x01\x00\x00 and more");
  ExpectCleanFailure(decoder_ + " -i " + Path("text.drc") + " -o " + Path("o.ply"),
                     "not a Draco file", Path("o.ply"));
  ExpectCleanFailure(decoder_ + " -i " + Path("good.ply") + " -o " + Path("o.ply"),
                     "not a Draco file", Path("o.ply"));
  ExpectCleanFailure(decoder_ + " -i " + Path("short.drc") + " -o " + Path("o.ply"),
                     "truncated Draco file: 2 bytes", Path("o.ply"));
  ExpectCleanFailure(decoder_ + " -i " + Path("dracx.drc") + " -o " + Path("o.ply"),
                     "not a Draco file", Path("o.ply"));
  ExpectCleanFailure(encoder_ + " -i " + Path("text.drc") + " -o " + Path("o.drc"),
                     "not a Draco file", Path("o.drc"));
  // Unknown extension and no Draco magic.
  hftest::WriteFileBytes(Path("points.xyz"), "0 0 0\n1 1 1\n");
  ExpectCleanFailure(encoder_ + " -i " + Path("points.xyz") + " -o " + Path("o.drc"),
                     "unsupported input format", Path("o.drc"));
}

TEST_F(ToolsBadInputTest, TruncatedDracoFile) {
  const size_t size = good_drc_.size();
  const std::vector<size_t> lengths = {5, 8, 10, 11, 12, 16, 24, size / 4, size / 2, size - 8};
  for (size_t length : lengths) {
    SCOPED_TRACE("truncated to " + std::to_string(length) + " of " + std::to_string(size));
    const std::string drc = Path("cut_" + std::to_string(length) + ".drc");
    const std::string out = Path("cut_" + std::to_string(length) + ".ply");
    hftest::WriteFileBytes(drc, good_drc_.substr(0, length));
    const std::string message = length < 11 ? "truncated Draco file" : "decode failed";
    ExpectCleanFailure(decoder_ + " -i " + drc + " -o " + out, message, out);
    ExpectCleanFailure(encoder_ + " -i " + drc + " -o " + Path("re.drc"), message, Path("re.drc"));
  }
}

TEST_F(ToolsBadInputTest, UnsupportedGeometryTypeAndMethod) {
  std::string bytes = good_drc_;
  bytes[7] = 5;  // encoder type byte: neither point cloud nor mesh
  hftest::WriteFileBytes(Path("type.drc"), bytes);
  ExpectCleanFailure(decoder_ + " -i " + Path("type.drc") + " -o " + Path("o.ply"),
                     "unsupported Draco geometry type 5", Path("o.ply"));
  bytes = good_drc_;
  bytes[8] = 7;  // unknown stock method byte
  hftest::WriteFileBytes(Path("method.drc"), bytes);
  ExpectCleanFailure(decoder_ + " -i " + Path("method.drc") + " -o " + Path("o.ply"),
                     "decode failed", Path("o.ply"));
  bytes[8] = static_cast<char>(hfdraco::kHeightFieldEncodingMethod);
  hftest::WriteFileBytes(Path("hf.drc"), bytes);
  ExpectCleanFailure(decoder_ + " -i " + Path("hf.drc") + " -o " + Path("o.ply"), "height-field",
                     Path("o.ply"));
  ExpectCleanFailure(encoder_ + " -i " + Path("hf.drc") + " -o " + Path("o.drc"), "height-field",
                     Path("o.drc"));
}

TEST_F(ToolsBadInputTest, UnknownFlagsAndMissingValues) {
  const std::string in = " -i " + Path("good.ply");
  const std::string out = Path("o.drc");
  const std::string o = " -o " + out;
  struct Case {
    std::string args;
    std::string message;
  };
  const std::vector<Case> encoder_cases = {
      {in + o + " -frobnicate", "unknown flag '-frobnicate'"},
      {in + o + " -qp", "flag -qp needs a value"},
      {in + o + " -cl", "flag -cl needs a value"},
      {in + " -o", "flag -o needs a value"},
      {" -i", "flag -i needs a value"},
      {" -i -o " + out, "flag -i needs a value"},
      {in + o + " --skip", "flag --skip needs a value"},
      {in + o + " -method", "flag -method needs a value"},
      {in + o + " -qp abc", "-qp abc: expects an integer"},
      {in + o + " -qp 12x", "-qp 12x: expects an integer"},
      {in + o + " -qp 31", "maximum number of quantization bits"},
      {in + o + " -qp -1", "position attribute cannot be skipped"},
      {in + o + " -cl 11", "compression level must be in [0, 10]"},
      {in + o + " -cl -1", "compression level must be in [0, 10]"},
      {in + o + " --skip COLOR", "must be NORMAL, TEX_COORD or GENERIC"},
      {in + o + " -method octree", "must be heightfield, kd_tree, sequential or edgebreaker"},
      {in + o + " -bpp 2", "-bpp only applies to -method heightfield"},
      {in + o + " -method heightfield -bpp 2 -psnr 70", "give only one of -bpp, -bytes, -psnr"},
      {in + o + " -method heightfield -bpp -1", "expects a rate in (0, 1000]"},
      {o, "-i <input> is required"},
      {"", "-i <input> is required"},
  };
  for (const Case &c : encoder_cases) ExpectCleanFailure(encoder_ + c.args, c.message, out);

  const std::string drc = " -i " + Path("good.drc");
  std::filesystem::create_directories(Path("sub.ply"));
  const std::vector<Case> decoder_cases = {
      {drc + " -o " + Path("o.ply") + " -x", "unknown flag '-x'"},
      {drc + " -o", "flag -o needs a file name"},
      {" -i", "flag -i needs a file name"},
      {" -o " + Path("o.ply"), "-i <input> is required"},
      {drc + " -o " + Path("o.xyz"), "unsupported output extension"},
      {drc + " -o " + Path("good.ply/o.ply"), "is not a directory"},
      {drc + " -o " + dir_ + "/sub.ply", "is a directory"},
      {drc + " -o " + Path("o.ply") + " -threads", "-threads needs an integer in [1, 1024]"},
      {drc + " -o " + Path("o.ply") + " -threads 0", "-threads needs an integer in [1, 1024]"},
      {drc + " -o " + Path("o.ply") + " -threads 2x", "-threads needs an integer in [1, 1024]"},
  };
  for (const Case &c : decoder_cases) {
    ExpectCleanFailure(decoder_ + c.args, c.message, Path("o.ply"));
  }
}

TEST_F(ToolsBadInputTest, HelpListsEveryFlag) {
  const hftest::CommandResult help = hftest::RunCommand(encoder_ + " -h");
  EXPECT_EQ(help.exit_code, 0);
  for (const char *flag :
       {"-i ", "-o ", "-point_cloud", "-method ", "kd_tree", "sequential", "edgebreaker", "-qp ",
        "-qt ", "-qn ", "-qg ", "-cl ", "--skip ", "--metadata", "-preserve_polygons", "default=11",
        "default=10", "default=8", "default=7"}) {
    EXPECT_NE(help.output.find(flag), std::string::npos) << flag << "\n" << help.output;
  }
  const hftest::CommandResult decoder_help = hftest::RunCommand(decoder_ + " -h");
  EXPECT_EQ(decoder_help.exit_code, 0);
  EXPECT_NE(decoder_help.output.find("-o <output>"), std::string::npos);
  EXPECT_NE(decoder_help.output.find("-threads <n>"), std::string::npos);
}

TEST_F(ToolsBadInputTest, EmptyPointCloud) {
  const std::string empty_cloud =
      "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\n"
      "property float z\nend_header\n";
  hftest::WriteFileBytes(Path("no_points.ply"), empty_cloud);
  ExpectCleanFailure(encoder_ + " -i " + Path("no_points.ply") + " -o " + Path("o.drc"),
                     "no points", Path("o.drc"));
  ExpectCleanFailure(
      encoder_ + " -point_cloud -i " + Path("no_points.ply") + " -o " + Path("o.drc"), "no points",
      Path("o.drc"));
}

TEST_F(ToolsBadInputTest, NonFiniteCoordinates) {
  hf::PointList points = hftest::SampleSphere(1.0, 0.2).points;
  points[3].x() = std::nan("");
  ASSERT_TRUE(hftest::WriteWithDraco(*hftest::MakeDracoPointCloud(points, {}), Path("nan.ply")));
  ExpectCleanFailure(encoder_ + " -i " + Path("nan.ply") + " -o " + Path("o.drc"),
                     "point 3 has a non-finite coordinate", Path("o.drc"));
  points[3].x() = 0.0;
  points[7].z() = -HUGE_VAL;
  ASSERT_TRUE(hftest::WriteWithDraco(*hftest::MakeDracoPointCloud(points, {}), Path("inf.ply")));
  ExpectCleanFailure(encoder_ + " -point_cloud -i " + Path("inf.ply") + " -o " + Path("o.drc"),
                     "point 7 has a non-finite coordinate", Path("o.drc"));
}

TEST_F(ToolsBadInputTest, MalformedPly) {
  hftest::WriteFileBytes(Path("bad.ply"), "ply\nformat ascii 1.0\nelement vertex 3\nend_he");
  ExpectCleanFailure(encoder_ + " -i " + Path("bad.ply") + " -o " + Path("o.drc"), "failed to read",
                     Path("o.drc"));
  ExpectCleanFailure(encoder_ + " -point_cloud -i " + Path("bad.ply") + " -o " + Path("o.drc"),
                     "failed to read", Path("o.drc"));
}

TEST_F(ToolsBadInputTest, UnwritableOutput) {
  // Draco's writers throw (and abort the tool) when the parent "directory" is a file.
  ExpectCleanFailure(encoder_ + " -i " + Path("good.ply") + " -o " + Path("good.ply/o.drc"),
                     "is not a directory");
  ExpectCleanFailure(encoder_ + " -i " + Path("good.ply") + " -o " + dir_, "is a directory");
  // Missing directories are created, as draco_encoder / draco_decoder do.
  const hftest::CommandResult encoded =
      hftest::RunCommand(encoder_ + " -i " + Path("good.ply") + " -o " + Path("new_dir/a/o.drc"));
  EXPECT_EQ(encoded.exit_code, 0) << encoded.output;
  EXPECT_EQ(hftest::ReadFileBytes(Path("new_dir/a/o.drc")), good_drc_);
  const hftest::CommandResult decoded =
      hftest::RunCommand(decoder_ + " -i " + Path("good.drc") + " -o " + Path("new_dir/b/o.ply"));
  EXPECT_EQ(decoded.exit_code, 0) << decoded.output;
  EXPECT_TRUE(hftest::FileExists(Path("new_dir/b/o.ply")));
}

}  // namespace

// Determinism (issue 6): the tools write identical bytes for identical input and flags, across
// separate runs and thread counts, for every rate target and coder variant.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/test_env.h"

namespace {

class Determinism : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(hftest::TempDir("determinism"));
    const hftest::CommandResult made = hftest::RunCommand(
        hftest::ToolPath("hfdraco_make_surface") + " -n 4000 -o " + *dir_ + "/in.ply");
    ASSERT_EQ(made.exit_code, 0) << made.output;
  }
  static void TearDownTestSuite() { delete dir_; }

  // Runs the encoder with `flags` and returns the file it wrote.
  static std::string Encode(const std::string &flags, const std::string &name) {
    const std::string out = *dir_ + "/" + name + ".drc";
    const hftest::CommandResult r =
        hftest::RunCommand(hftest::ToolPath("hfdraco_encoder") + " -i " + *dir_ + "/in.ply -o " +
                           out + " -method heightfield -quiet " + flags);
    EXPECT_EQ(r.exit_code, 0) << flags << "\n" << r.output;
    return hftest::ReadFileBytes(out);
  }

  static std::string *dir_;
};
std::string *Determinism::dir_ = nullptr;

TEST_F(Determinism, SameBytesAcrossRunsAndThreadCounts) {
  const std::vector<std::string> flag_sets = {
      "-bpp 2",
      "-bpp 0.6 -zero_padding",
      "-bytes 900 -levels 2",
      "-all_bitplanes -precompensate 0",
      "-psnr 62 -max_patches 12",
      "-bpp 3 -scale 1.5 -split_angle 40 -merge_angle 50",
  };
  for (size_t k = 0; k < flag_sets.size(); ++k) {
    SCOPED_TRACE(flag_sets[k]);
    const std::string one = Encode(flag_sets[k] + " -threads 1", "one");
    const std::string two = Encode(flag_sets[k] + " -threads 2", "two");
    const std::string again = Encode(flag_sets[k] + " -threads 2", "again");
    ASSERT_GT(one.size(), 100u);
    EXPECT_TRUE(one == two) << "threads 1 and 2 differ";
    EXPECT_TRUE(two == again) << "two runs differ";
  }
}

TEST_F(Determinism, DifferentFlagsGiveDifferentFiles) {
  // The flags reach the coder (a test of the test: the files above are not trivially equal).
  EXPECT_NE(Encode("-bpp 2", "a"), Encode("-bpp 1", "b"));
  EXPECT_NE(Encode("-bpp 2", "c"), Encode("-bpp 2 -zero_padding", "d"));
}

TEST_F(Determinism, GltfCompressIsDeterministic) {
  const std::string gltf = hftest::ToolPath("hfdraco_gltf");
  std::vector<std::string> outputs;
  for (const char *threads : {"1", "2", "2"}) {
    const std::string out = *dir_ + "/out" + std::to_string(outputs.size()) + ".glb";
    const hftest::CommandResult r = hftest::RunCommand(gltf + " compress " + *dir_ + "/in.ply " +
                                                       out + " -quiet -bpp 1.5 -threads " + threads);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    outputs.push_back(hftest::ReadFileBytes(out));
  }
  EXPECT_TRUE(outputs[0] == outputs[1]);
  EXPECT_TRUE(outputs[1] == outputs[2]);
}

}  // namespace

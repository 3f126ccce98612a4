// Fuzz findings (issue 6). Every input kept in testdata/regressions/<target>/ is replayed
// through that target's harness (fuzz/harness.h), which must find nothing wrong; the tests
// below then check, finding by finding, what the fix does. testdata/regressions/README.md
// lists the findings.
#include <filesystem>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "draco_ext/gltf_document.h"
#include "draco_ext/gltf_expand.h"
#include "fuzz/harness.h"
#include "hfcore/coding/bit_io.h"
#include "hfcore/coding/syntax.h"
#include "util/test_env.h"

namespace {

namespace fs = std::filesystem;

struct Target {
  const char *name;
  std::string (*run)(const uint8_t *, size_t);
};
const Target kTargets[] = {
    {"decode", hfdraco::fuzz::RunDecode},         {"headers", hfdraco::fuzz::RunHeaders},
    {"mask", hfdraco::fuzz::RunMask},             {"tarp", hfdraco::fuzz::RunTarp},
    {"gltf_expand", hfdraco::fuzz::RunGltfExpand},
};

TEST(FuzzRegressions, EveryKeptInputPassesItsTarget) {
  size_t replayed = 0;
  for (const Target &target : kTargets) {
    const fs::path dir = hftest::TestDataPath(std::string("regressions/") + target.name);
    if (!fs::is_directory(dir)) continue;
    for (const fs::directory_entry &entry : fs::directory_iterator(dir)) {
      if (!entry.is_regular_file()) continue;
      SCOPED_TRACE(entry.path().string());
      const std::string bytes = hftest::ReadFileBytes(entry.path().string());
      const std::string problem =
          target.run(reinterpret_cast<const uint8_t *>(bytes.data()), bytes.size());
      EXPECT_EQ(problem, "");
      ++replayed;
    }
  }
  EXPECT_GE(replayed, 2u);
}

// tarp/planes-beyond-binary64.bin: a patch with 64 bit planes, all refinements "up": its
// reconstruction 1.5 T + T/2 + T/4 + ... rounded to 2^(e_max + 1) in binary64, past the
// documented bound. Fix: at most 52 planes (syntax.h kMaxBitplanes), refused by the parser.
TEST(FuzzRegressions, SixtyFourBitPlanesAreRefused) {
  hf::StreamHeader s;
  s.height_min_exponent = 0;
  for (uint32_t passes : {1u, 127u}) {
    hf::WaveletStreamHeader h;
    h.max_exponent = 63;
    h.passes = passes;
    hf::BitWriter w;
    hf::WriteWaveletStreamHeader(s, h, &w);
    hf::BitReader r(w.bytes().data(), w.bytes().size());
    const hf::Status status = hf::ParseWaveletStreamHeader(s, &r, &h);
    EXPECT_FALSE(status.ok()) << passes;
    EXPECT_EQ(status.code(), hf::Status::kCorruptData);
    EXPECT_NE(status.message().find(passes == 1 ? "bit-plane" : "passes"), std::string::npos)
        << status.message();
  }
}

// gltf_expand/draco-sequential-huge-point-count.gltf: a KHR_draco_mesh_compression stream
// (Draco's sequential point-cloud method) whose point count says 67,108,864: Draco 1.5.5
// allocates 805 MB for the positions before it finds the data missing. Draco's behaviour,
// not ours (docs/bitstream.md, "Limits"): the expand must fail with a message naming the
// primitive, and the fuzz harness skips such streams so that it looks for our problems.
TEST(FuzzRegressions, DracoStreamWithAnAbsurdPointCountFailsCleanly) {
  const std::string path =
      hftest::TestDataPath("regressions/gltf_expand/draco-sequential-huge-point-count.gltf");
  const std::string bytes = hftest::ReadFileBytes(path);
  ASSERT_FALSE(bytes.empty());
  auto document = hfdraco::ParseGltf(reinterpret_cast<const uint8_t *>(bytes.data()),
                                     bytes.size(), "");
  ASSERT_TRUE(document.ok()) << document.status().error_msg_string();
  hfdraco::GltfDocument asset = std::move(document).value();
  const draco::Status status = hfdraco::ExpandGltf(&asset);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error_msg_string().find("/meshes/0/primitives/0"), std::string::npos)
      << status.error_msg_string();
}

}  // namespace

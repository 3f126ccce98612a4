// The tiler (hfdraco_tiles, src/draco_ext/tiles): streamed PLY/LAS input, octree tiling, the
// 3D Tiles 1.1 tileset, every tile decoding, the union of the leaves against the input and
// against a one-file encode, thread-count independence, and bad input.
#include <gtest/gtest.h>

#include <sys/resource.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "draco/attributes/geometry_attribute.h"
#include "draco_ext/gltf_document.h"
#include "draco_ext/las_reader.h"
#include "draco_ext/point_conversion.h"
#include "draco_ext/tiles/octree_split.h"
#include "draco_ext/tiles/tile_reader.h"
#include "draco_ext/tiles/tiler.h"
#include "hfcore/metrics.h"
#include "hfdraco/hfdraco.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

// Binary little-endian PLY of float positions.
void WritePly(const std::string &path, const hf::PointList &points) {
  std::ofstream out(path, std::ios::binary);
  out << "ply\nformat binary_little_endian 1.0\nelement vertex " << points.size()
      << "\nproperty float x\nproperty float y\nproperty float z\nend_header\n";
  for (const hf::Vec3 &p : points) {
    const float v[3] = {static_cast<float>(p[0]), static_cast<float>(p[1]),
                        static_cast<float>(p[2])};
    out.write(reinterpret_cast<const char *>(v), sizeof(v));
  }
}

// The scene: a bumpy terrain of 62,500 points over [0, 1]^2.
hf::PointList Scene() { return hftest::SampleTerrain(1.0, 0.004, 0.05, 12.0).points; }

// Fast settings: a fixed grid density (one encode per tile) and small tiles (16 leaves).
const char kTileFlags[] = " -bpp 3 -scale 1 -tile_points 6000 -quiet";

std::string Tiles(const std::string &args) {
  return hftest::ToolPath("hfdraco_tiles") + " " + args + " 2>&1";
}

// Tiles the scene once per process and thread count (ctest runs each test in a process of its
// own, so only the runs a test needs are made).
class TilesTest : public ::testing::Test {
 protected:
  static const std::string &Dir() {
    static const std::string dir = [] {
      const std::string d = hftest::TempDir("tiles");
      WritePly(d + "/terrain.ply", Scene());
      return d;
    }();
    return dir;
  }
  static const hftest::CommandResult &Run(int threads) {
    static std::map<int, hftest::CommandResult> runs;
    auto found = runs.find(threads);
    if (found == runs.end()) {
      const std::string out = Dir() + "/threads" + std::to_string(threads);
      found = runs.emplace(threads, hftest::RunCommand(Tiles(Dir() + "/terrain.ply " + out +
                                                             kTileFlags + " -threads " +
                                                             std::to_string(threads))))
                  .first;
    }
    return found->second;
  }
  static std::string Out(int threads) { return Dir() + "/threads" + std::to_string(threads); }
};

struct Box {
  double lo[3], hi[3];
};
Box BoxOf(const Json &tile) {
  const Json &b = tile["boundingVolume"]["box"];
  Box box;
  for (int c = 0; c < 3; ++c) {
    // Axis-aligned boxes: half-axis c is along axis c.
    const double half = b[3 + 3 * c + c].get<double>();
    box.lo[c] = b[c].get<double>() - half;
    box.hi[c] = b[c].get<double>() + half;
  }
  return box;
}

struct Visit {
  int tiles = 0, leaves = 0, max_depth = 0;
  std::vector<std::string> uris, leaf_uris;
};

void CheckTile(const Json &tile, const Json *parent, int depth, Visit *visit) {
  SCOPED_TRACE("tile at depth " + std::to_string(depth));
  ++visit->tiles;
  visit->max_depth = std::max(visit->max_depth, depth);
  ASSERT_TRUE(tile.contains("boundingVolume"));
  ASSERT_TRUE(tile["boundingVolume"].contains("box"));
  const Json &box = tile["boundingVolume"]["box"];
  ASSERT_TRUE(box.is_array());
  ASSERT_EQ(box.size(), 12u);
  for (const Json &v : box) ASSERT_TRUE(v.is_number());
  // Off-diagonal half-axis entries are 0 (axis-aligned), diagonal ones positive.
  for (int axis = 0; axis < 3; ++axis) {
    for (int c = 0; c < 3; ++c) {
      const double v = box[3 + 3 * axis + c].get<double>();
      if (axis == c) EXPECT_GT(v, 0);
      else EXPECT_EQ(v, 0);
    }
  }
  ASSERT_TRUE(tile.contains("geometricError"));
  ASSERT_TRUE(tile["geometricError"].is_number());
  EXPECT_GE(tile["geometricError"].get<double>(), 0);
  EXPECT_EQ(tile.value("refine", ""), "REPLACE");
  const bool leaf = !tile.contains("children");
  if (tile.contains("content")) {
    visit->uris.push_back(tile["content"]["uri"].get<std::string>());
    if (leaf) visit->leaf_uris.push_back(visit->uris.back());
  } else {
    EXPECT_FALSE(leaf) << "a leaf without content";
  }
  if (parent != nullptr) {
    const Box inner = BoxOf(tile), outer = BoxOf(*parent);
    for (int c = 0; c < 3; ++c) {
      const double slack = 1e-6 * (1 + std::abs(outer.hi[c]));
      EXPECT_GE(inner.lo[c], outer.lo[c] - slack) << "axis " << c;
      EXPECT_LE(inner.hi[c], outer.hi[c] + slack) << "axis " << c;
    }
    EXPECT_LE(tile["geometricError"].get<double>(), (*parent)["geometricError"].get<double>());
  }
  if (leaf) {
    ++visit->leaves;
    return;
  }
  ASSERT_TRUE(tile["children"].is_array());
  ASSERT_FALSE(tile["children"].empty());
  for (const Json &child : tile["children"]) CheckTile(child, &tile, depth + 1, visit);
}

Json LoadJson(const std::string &path) {
  std::ifstream in(path);
  return Json::parse(in, nullptr, false);
}

// Decoded points of a tile's .glb (y-up as stored).
size_t DecodedPointsOfGlb(const std::string &path, std::string *error) {
  auto document = hfdraco::LoadGltfFile(path);
  if (!document.ok()) {
    *error = document.status().error_msg_string();
    return 0;
  }
  const hfdraco::GltfJson &primitive = document.value().json["meshes"][0]["primitives"][0];
  if (!primitive.contains("extensions") ||
      !primitive["extensions"].contains(hfdraco::kHeightFieldGltfExtension)) {
    *error = "no " + std::string(hfdraco::kHeightFieldGltfExtension);
    return 0;
  }
  const int view =
      primitive["extensions"][hfdraco::kHeightFieldGltfExtension]["bufferView"].get<int>();
  if (document.value().json.value("extensionsRequired", hfdraco::GltfJson::array()) !=
      hfdraco::GltfJson::array({hfdraco::kHeightFieldGltfExtension})) {
    *error = "extensionsRequired should name the extension";
    return 0;
  }
  auto bytes = hfdraco::GetBufferViewBytes(document.value(), view);
  if (!bytes.ok()) {
    *error = bytes.status().error_msg_string();
    return 0;
  }
  auto decoded = hfdraco::DecodeBuffer(reinterpret_cast<const char *>(bytes.value().data),
                                       bytes.value().size);
  if (!decoded.ok()) {
    *error = decoded.status().error_msg_string();
    return 0;
  }
  return decoded.value()->num_points();
}

TEST_F(TilesTest, WritesA3DTiles11Tileset) {
  ASSERT_EQ(Run(1).exit_code, 0) << Run(1).output;
  const Json tileset = LoadJson(Out(1) + "/tileset.json");
  ASSERT_FALSE(tileset.is_discarded());
  ASSERT_TRUE(tileset.contains("asset"));
  EXPECT_EQ(tileset["asset"].value("version", ""), "1.1");
  ASSERT_TRUE(tileset.contains("geometricError"));
  ASSERT_TRUE(tileset.contains("root"));
  const Json &root = tileset["root"];
  EXPECT_GE(tileset["geometricError"].get<double>(), root["geometricError"].get<double>());
  ASSERT_TRUE(root.contains("transform"));
  ASSERT_EQ(root["transform"].size(), 16u);
  EXPECT_EQ(root["transform"][15].get<double>(), 1.0);
  Visit visit;
  CheckTile(root, nullptr, 0, &visit);
  EXPECT_GE(visit.leaves, 8);
  EXPECT_GE(visit.max_depth, 2) << "at least a root, internal tiles and leaves";
  // Errors shrink towards the leaves: the root's is above every leaf's.
  EXPECT_GT(root["geometricError"].get<double>(), 0);
  std::vector<const Json *> stack = {&root};
  while (!stack.empty()) {
    const Json *tile = stack.back();
    stack.pop_back();
    if (!tile->contains("children")) {
      EXPECT_LT((*tile)["geometricError"].get<double>(), root["geometricError"].get<double>());
    } else {
      for (const Json &child : (*tile)["children"]) stack.push_back(&child);
    }
  }
  // Every content decodes to points; no work folder left.
  for (const std::string &uri : visit.uris) {
    std::string error;
    EXPECT_GT(DecodedPointsOfGlb(Out(1) + "/" + uri, &error), 0u) << uri << ": " << error;
  }
  EXPECT_FALSE(fs::exists(Out(1) + "/.work"));
  EXPECT_FALSE(fs::exists(Out(1) + "/tileset.json.tmp"));
}

// Every tile is a valid glTF 2.0 asset for the Khronos glTF-Validator (skipped where it is not
// installed: scripts/setup.sh puts it into <build>/node).
TEST_F(TilesTest, TilesPassTheGltfValidator) {
  ASSERT_EQ(Run(1).exit_code, 0) << Run(1).output;
  const std::string package = std::string(HFDRACO_NODE_DIR) + "/node_modules/gltf-validator";
  if (!hftest::FileExists(package + "/package.json")) {
    GTEST_SKIP() << "gltf-validator is not installed in " << package;
  }
  if (hftest::RunCommand("node --version").exit_code != 0) GTEST_SKIP() << "no node on PATH";
  // The root (internal) and the last tile (a leaf); node takes ~0.7 s a file, so not all.
  const std::string tiles = Out(1) + "/tiles/";
  size_t count = 0;
  for (const auto &entry : fs::directory_iterator(tiles)) count += entry.is_regular_file();
  ASSERT_GT(count, 8u);
  for (const std::string &name : {std::string("0.glb"), std::to_string(count - 1) + ".glb"}) {
    ASSERT_TRUE(fs::exists(tiles + name)) << name;
    const auto r = hftest::RunCommand("node " + std::string(HFDRACO_GLTF_VALIDATE_SCRIPT) + " " +
                                      package + " " + tiles + name);
    EXPECT_NE(r.output.find("errors=0 warnings=0"), std::string::npos) << name << ": " << r.output;
  }
}

TEST_F(TilesTest, SameBytesForOneAndTwoThreads) {
  ASSERT_EQ(Run(1).exit_code, 0) << Run(1).output;
  ASSERT_EQ(Run(2).exit_code, 0) << Run(2).output;
  std::map<std::string, std::string> a, b;
  for (const auto &[root, files] : {std::pair{Out(1), &a}, std::pair{Out(2), &b}}) {
    for (const auto &entry : fs::recursive_directory_iterator(root)) {
      if (!entry.is_regular_file()) continue;
      (*files)[fs::relative(entry.path(), root).string()] =
          hftest::ReadFileBytes(entry.path().string());
    }
  }
  ASSERT_GT(a.size(), 8u);
  ASSERT_EQ(a.size(), b.size());
  for (const auto &[name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << name;
    EXPECT_TRUE(bytes == b[name]) << name << " differs between -threads 1 and 2";
  }
}

// The leaves' union against the input, and against one file encoded with the same options:
// the seams (overlapping margins, the default) must not make it much worse (the MLS term E_rms
// sees seams; D1 is dominated by the resampling at this grid density).
TEST_F(TilesTest, UnionOfLeavesIsCloseToTheInput) {
  ASSERT_EQ(Run(1).exit_code, 0) << Run(1).output;
  auto leaves = hfdraco::DecodeTilesetLeaves(Out(1) + "/tileset.json");
  ASSERT_TRUE(leaves.ok()) << leaves.status().error_msg_string();
  const hf::PointList input = Scene();
  auto decoded = hfdraco::ExtractPositions(*leaves.value());
  ASSERT_TRUE(decoded.ok());
  // Every input point is covered within a few spacings.
  EXPECT_GT(decoded.value().size(), input.size() / 2);
  hf::MetricsOptions metrics;
  metrics.threads = 2;
  auto tiled = hf::ComputeGeometryErrors(input, decoded.value(), metrics);
  ASSERT_TRUE(tiled.ok());
  EXPECT_LT(tiled.value().hausdorff, 0.02);  // 5 spacings
  EXPECT_GT(tiled.value().d1_psnr, 55.0);

  // One file, the same rate and density.
  auto cloud = std::make_unique<draco::PointCloud>();
  {
    cloud->set_num_points(static_cast<uint32_t>(input.size()));
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
    draco::PointAttribute *a = cloud->attribute(cloud->AddAttribute(ga, true, input.size()));
    for (size_t i = 0; i < input.size(); ++i) {
      const float v[3] = {static_cast<float>(input[i][0]), static_cast<float>(input[i][1]),
                          static_cast<float>(input[i][2])};
      a->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), v);
    }
  }
  hfdraco::HeightFieldEncoderOptions options;
  options.bits_per_point = 3;
  options.sampling_scale = 1;
  options.threads = 2;
  draco::EncoderBuffer buffer;
  ASSERT_TRUE(hfdraco::EncodeHeightField(*cloud, options, &buffer).ok());
  auto single = hfdraco::DecodeBuffer(buffer.data(), buffer.size());
  ASSERT_TRUE(single.ok());
  auto single_points = hfdraco::ExtractPositions(*single.value());
  ASSERT_TRUE(single_points.ok());
  auto reference = hf::ComputeGeometryErrors(input, single_points.value(), metrics);
  ASSERT_TRUE(reference.ok());
  std::printf("union of %zu leaves' points: D1 %.4g (one file %.4g), E_rms %.4g units (one "
              "file %.4g), Hausdorff %.4g (one file %.4g)\n",
              decoded.value().size(), tiled.value().d1_rms, reference.value().d1_rms,
              tiled.value().e_units, reference.value().e_units, tiled.value().hausdorff,
              reference.value().hausdorff);
  EXPECT_LT(tiled.value().d1_rms, 1.15 * reference.value().d1_rms);
  EXPECT_LT(tiled.value().hausdorff, 2.0 * reference.value().hausdorff);
  // Seams show in the MLS term: measured 0.018 units of 1e-4 d_B against 0.003 for one file
  // (0.046 with -seams own); bounded here so that it does not get worse unnoticed.
  EXPECT_LT(tiled.value().e_units, 0.06);
}

// Leaves of a few points (an outlier far from the rest) cannot be height fields: they are coded
// with Draco's kd-tree and still decode.
TEST(TilesSmall, TinyTilesAreCodedWithDracosKdTree) {
  const std::string dir = hftest::TempDir("tiles_tiny");
  hf::PointList points = hftest::SamplePlane(1.0, 0.02, 0.001).points;
  const hf::Vec3 outlier(5.0, 5.0, 5.0);
  points.push_back(outlier);
  WritePly(dir + "/in.ply", points);
  auto run = hftest::RunCommand(
      Tiles(dir + "/in.ply " + dir + "/out -scale 1 -tile_points 300 -seams own -quiet"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  auto leaves = hfdraco::DecodeTilesetLeaves(dir + "/out/tileset.json");
  ASSERT_TRUE(leaves.ok()) << leaves.status().error_msg_string();
  auto decoded = hfdraco::ExtractPositions(*leaves.value());
  ASSERT_TRUE(decoded.ok());
  double nearest = 1e9;
  for (const hf::Vec3 &p : decoded.value()) nearest = std::min(nearest, (p - outlier).norm());
  EXPECT_LT(nearest, 1e-3);
  EXPECT_GT(decoded.value().size(), points.size() / 2);
}

TEST(TilesBudget, TooSmallABudgetIsRefused) {
  const std::string dir = hftest::TempDir("tiles_budget");
  WritePly(dir + "/in.ply", hftest::SamplePlane(1.0, 0.05, 0.0).points);
  auto tiny = hftest::RunCommand(Tiles(dir + "/in.ply " + dir + "/out -memory_mb 33 -quiet"));
  EXPECT_NE(tiny.exit_code, 0);
  EXPECT_NE(tiny.output.find("memory budget too small"), std::string::npos) << tiny.output;
  EXPECT_NE(tiny.output.find("-memory_mb"), std::string::npos) << tiny.output;
  auto big_tiles = hftest::RunCommand(
      Tiles(dir + "/in.ply " + dir + "/out -memory_mb 64 -tile_points 1000000 -quiet"));
  EXPECT_NE(big_tiles.exit_code, 0);
  EXPECT_NE(big_tiles.output.find("allows at most -tile_points"), std::string::npos)
      << big_tiles.output;
  EXPECT_FALSE(fs::exists(dir + "/out/tileset.json"));
  // The cap is what -help says.
  EXPECT_EQ(hfdraco::MaxTilePoints(33, 1), 0u);
  EXPECT_GE(hfdraco::MaxTilePoints(2048, 1), hfdraco::kDefaultTilePoints);
  auto missing_value = hftest::RunCommand(Tiles(dir + "/in.ply " + dir + "/out -memory_mb"));
  EXPECT_NE(missing_value.exit_code, 0);
  EXPECT_NE(missing_value.output.find("needs a value"), std::string::npos) << missing_value.output;
}

// The budget holds: 250,000 points tiled under -memory_mb 64 peak below 64 MiB (resident, the
// largest of this test's child processes: the tiler is its only one), and the budget's tile
// cap splits the input into enough leaves.
TEST(TilesBudget, PeakMemoryStaysWithinTheBudget) {
  const std::string dir = hftest::TempDir("tiles_peak");
  WritePly(dir + "/in.ply", hftest::SampleTerrain(1.0, 0.002, 0.05, 12.0).points);
  const auto run = hftest::RunCommand(Tiles(dir + "/in.ply " + dir + "/out -memory_mb 64 -bpp 2 -scale 1 -quiet"));
  ASSERT_EQ(run.exit_code, 0) << run.output;
  struct rusage usage {};
  ASSERT_EQ(getrusage(RUSAGE_CHILDREN, &usage), 0);
  const double peak_mib = static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss in KiB
  RecordProperty("peak_mib", std::to_string(peak_mib));
  EXPECT_LT(peak_mib, 64.0);
  EXPECT_GT(peak_mib, 1.0);
  std::ifstream in(dir + "/out/tileset.json");
  const Json tileset = Json::parse(in);
  size_t leaves = 0;
  std::vector<const Json *> stack = {&tileset["root"]};
  while (!stack.empty()) {
    const Json &t = *stack.back();
    stack.pop_back();
    if (!t.contains("children") || t["children"].empty()) ++leaves;
    if (t.contains("children"))
      for (const Json &c : t["children"]) stack.push_back(&c);
  }
  EXPECT_GE(leaves * hfdraco::MaxTilePoints(64, 1), 250000u) << leaves << " leaves";
}

TEST(TilesBadInput, TruncatedInputLeavesNoTileset) {
  const std::string dir = hftest::TempDir("tiles_truncated");
  WritePly(dir + "/in.ply", hftest::SamplePlane(1.0, 0.02, 0.0).points);
  std::string bytes = hftest::ReadFileBytes(dir + "/in.ply");
  hftest::WriteFileBytes(dir + "/cut.ply", bytes.substr(0, bytes.size() / 2));
  // A complete tileset from an earlier run must not survive a failed one.
  auto ok = hftest::RunCommand(Tiles(dir + "/in.ply " + dir + "/out -scale 1 -quiet"));
  ASSERT_EQ(ok.exit_code, 0) << ok.output;
  ASSERT_TRUE(fs::exists(dir + "/out/tileset.json"));
  auto cut = hftest::RunCommand(Tiles(dir + "/cut.ply " + dir + "/out -scale 1 -quiet"));
  EXPECT_NE(cut.exit_code, 0);
  EXPECT_NE(cut.output.find("truncated"), std::string::npos) << cut.output;
  EXPECT_FALSE(fs::exists(dir + "/out/tileset.json"));
  EXPECT_FALSE(fs::exists(dir + "/out/.work"));
  EXPECT_FALSE(fs::exists(dir + "/out/tiles"));
}

// A full disk, made by a file-size limit on the tool's process (ulimit -f; SIGXFSZ ignored, so
// that a write past it fails as on a full disk): a write that fails stops the run with a clear
// error, exit 1, and nothing in OUT_DIR, whether it is a spill file or tileset.json that fails.
TEST(TilesBadInput, WriteFailuresLeaveNoTileset) {
  const std::string dir = hftest::TempDir("tiles_disk_full");
  WritePly(dir + "/in.ply", hftest::SamplePlane(1.0, 0.007, 0.0).points);
  const std::string flags = " -bpp 3 -scale 1 -tile_points 600 -seams own -quiet";
  auto whole = hftest::RunCommand(Tiles(dir + "/in.ply " + dir + "/whole" + flags));
  ASSERT_EQ(whole.exit_code, 0) << whole.output;
  const uintmax_t largest_spill_bound = 600 * 16 * 2;  // a leaf of 600 points, twice over
  const uintmax_t tileset = fs::file_size(dir + "/whole/tileset.json");
  ASSERT_GT(tileset, largest_spill_bound + 4096) << "the tileset must outgrow the spill files";
  struct Case {
    uintmax_t limit_bytes;
    const char *fails;  // what the error names
  };
  const Case cases[] = {{4096, "spill file"}, {largest_spill_bound + 2048, "tileset.json"}};
  for (const Case &c : cases) {
    SCOPED_TRACE(c.fails);
    const std::string out = dir + "/out";
    const auto run = hftest::RunCommand("trap '' 25; ulimit -f " +
                                        std::to_string(c.limit_bytes / 512) + " || exit 99; " +
                                        Tiles(dir + "/in.ply " + out + flags));
    if (run.exit_code == 99) GTEST_SKIP() << "the shell cannot limit file sizes";
    EXPECT_EQ(run.exit_code, 1) << run.output;
    EXPECT_NE(run.output.find("disk full?"), std::string::npos) << run.output;
    EXPECT_NE(run.output.find(c.fails), std::string::npos) << run.output;
    EXPECT_FALSE(fs::exists(out + "/tileset.json"));
    EXPECT_FALSE(fs::exists(out + "/tileset.json.tmp"));
    EXPECT_FALSE(fs::exists(out + "/.work"));
    EXPECT_FALSE(fs::exists(out + "/tiles"));
  }
}

TEST(TilesBadInput, ClearErrors) {
  const std::string dir = hftest::TempDir("tiles_bad");
  WritePly(dir + "/in.ply", hftest::SamplePlane(1.0, 0.05, 0.0).points);
  hf::PointList with_nan = hftest::SamplePlane(1.0, 0.05, 0.0).points;
  with_nan[7][1] = std::nan("");
  WritePly(dir + "/nan.ply", with_nan);
  WritePly(dir + "/empty.ply", {});
  hftest::WriteFileBytes(dir + "/junk.ply", "not a point cloud\n");
  struct Case {
    std::string args, message;
  };
  const std::vector<Case> cases = {
      {dir + "/missing.ply " + dir + "/o", "cannot open"},
      {dir + "/nan.ply " + dir + "/o", "vertex 7 has a non-finite coordinate"},
      {dir + "/empty.ply " + dir + "/o", "no vertices"},
      {dir + "/junk.ply " + dir + "/o", "neither PLY nor LAS"},
      {dir + "/in.ply", "missing output folder"},
      {"", "missing input file"},
      {dir + "/in.ply " + dir + "/o -bpp abc", "-bpp must be a positive number"},
      {dir + "/in.ply " + dir + "/o -bpp -1", "-bpp must be a positive number"},
      {dir + "/in.ply " + dir + "/o -threads 0", "-threads must be"},
      {dir + "/in.ply " + dir + "/o -tile_points 3", "-tile_points must be"},
      {dir + "/in.ply " + dir + "/o -margin x", "-margin must be"},
      {dir + "/in.ply " + dir + "/o -seams maybe", "-seams must be overlap or own"},
      {dir + "/in.ply " + dir + "/o -memory_mb 0", "-memory_mb must be a positive integer"},
      {dir + "/in.ply " + dir + "/o -frobnicate 1", "unknown flag -frobnicate"},
  };
  for (const Case &c : cases) {
    auto result = hftest::RunCommand(Tiles(c.args + " -quiet"));
    EXPECT_NE(result.exit_code, 0) << c.args;
    EXPECT_NE(result.output.find(c.message), std::string::npos)
        << c.args << " -> " << result.output;
    EXPECT_FALSE(fs::exists(dir + "/o/tileset.json")) << c.args;
  }
  auto help = hftest::RunCommand(Tiles("-help"));
  EXPECT_EQ(help.exit_code, 0);
  EXPECT_NE(help.output.find("-memory_mb"), std::string::npos);
  EXPECT_NE(help.output.find("bytes per point"), std::string::npos);
}

TEST(TilesReader, AsciiPlyWithColoursAndDoubles) {
  const std::string dir = hftest::TempDir("tiles_reader");
  const std::string path = dir + "/a.ply";
  hftest::WriteFileBytes(path,
                         "ply\nformat ascii 1.0\ncomment x\nelement vertex 3\n"
                         "property double x\nproperty double y\nproperty double z\n"
                         "property uchar red\nproperty uchar green\nproperty uchar blue\n"
                         "element face 0\nproperty list uchar int vertex_indices\nend_header\n"
                         "500000.25 4000000.5 12.75 255 0 7\n"
                         "500001.25 4000001.5 13.75 1 2 3\n\n"
                         "500002.5 4000000.5 14 9 8 7\n");
  auto opened = hfdraco::OpenPointStream(path);
  ASSERT_TRUE(opened.ok()) << opened.status().error_msg_string();
  hfdraco::PointStream &stream = *opened.value();
  EXPECT_TRUE(stream.has_color());
  EXPECT_EQ(stream.declared_points(), 3u);
  EXPECT_EQ(stream.origin()[0], 500000.0);
  EXPECT_EQ(stream.origin()[1], 4000000.0);
  EXPECT_EQ(stream.origin()[2], 12.0);
  std::vector<hfdraco::StreamPoint> points;
  ASSERT_TRUE(stream.Read(2, &points).ok());
  ASSERT_EQ(points.size(), 2u);
  EXPECT_EQ(points[0].position[0], 0.25);
  EXPECT_EQ(points[0].position[1], 0.5);
  EXPECT_EQ(points[0].position[2], 0.75);
  EXPECT_EQ(points[0].rgb[0], 255);
  EXPECT_EQ(points[0].rgb[2], 7);
  ASSERT_TRUE(stream.Read(2, &points).ok());
  ASSERT_EQ(points.size(), 1u);
  EXPECT_EQ(points[0].position[0], 2.5);
  EXPECT_EQ(points[0].rgb[1], 8);
  ASSERT_TRUE(stream.Read(2, &points).ok());
  EXPECT_TRUE(points.empty());
  ASSERT_TRUE(stream.Rewind().ok());
  ASSERT_TRUE(stream.Read(10, &points).ok());
  EXPECT_EQ(points.size(), 3u);
}

// The streamed LAS positions are las_reader's, point for point (same origin convention).
TEST(TilesReader, LasMatchesTheWholeFileReader) {
  const std::string path = hftest::ModelPath("autzen_trim.las");
  if (path.empty()) GTEST_SKIP() << "../shared/models/autzen_trim.las is not available";
  hfdraco::LasReadInfo info;
  auto whole = hfdraco::ReadLasFile(path, &info);
  ASSERT_TRUE(whole.ok()) << whole.status().error_msg_string();
  auto opened = hfdraco::OpenPointStream(path);
  ASSERT_TRUE(opened.ok()) << opened.status().error_msg_string();
  hfdraco::PointStream &stream = *opened.value();
  for (int c = 0; c < 3; ++c) EXPECT_EQ(stream.origin()[c], info.origin[c]);
  EXPECT_EQ(stream.has_color(), info.has_color);
  const draco::PointAttribute *position =
      whole.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  const draco::PointAttribute *colour =
      whole.value()->GetNamedAttribute(draco::GeometryAttribute::COLOR);
  std::vector<hfdraco::StreamPoint> chunk;
  uint32_t index = 0;
  size_t mismatches = 0;
  for (;;) {
    ASSERT_TRUE(stream.Read(4096, &chunk).ok());
    if (chunk.empty()) break;
    for (const hfdraco::StreamPoint &p : chunk) {
      float expected[3];
      position->GetMappedValue(draco::PointIndex(index), expected);
      for (int c = 0; c < 3; ++c) {
        mismatches += static_cast<float>(p.position[c]) != expected[c] ? 1 : 0;
      }
      if (colour != nullptr) {
        uint8_t rgb[3];
        colour->GetMappedValue(draco::PointIndex(index), rgb);
        for (int c = 0; c < 3; ++c) mismatches += p.rgb[c] != rgb[c] ? 1 : 0;
      }
      ++index;
    }
  }
  EXPECT_EQ(index, whole.value()->num_points());
  EXPECT_EQ(mismatches, 0u);
}

TEST(TilesOctree, LeavesHoldAtMostTilePoints) {
  const hf::PointList points = hftest::SamplePlane(1.0, 0.01, 0.0).points;
  double lo[3] = {1e9, 1e9, 1e9}, hi[3] = {-1e9, -1e9, -1e9};
  for (const hf::Vec3 &p : points) {
    for (int c = 0; c < 3; ++c) {
      lo[c] = std::min(lo[c], p[c]);
      hi[c] = std::max(hi[c], p[c]);
    }
  }
  const hfdraco::GridFrame frame = hfdraco::MakeGridFrame(lo, hi, 16);
  hfdraco::CellHistogram histogram(frame, 2000);  // forces coarsening
  for (const hf::Vec3 &p : points) {
    const double q[3] = {p[0], p[1], p[2]};
    histogram.Add(q);
  }
  EXPECT_LE(histogram.occupied_cells(), 2000u);
  hfdraco::OctreeSplitOptions options;
  options.tile_points = 700;
  auto tree = hfdraco::Octree::Build(frame, histogram, options);
  ASSERT_TRUE(tree.ok()) << tree.status().error_msg_string();
  uint64_t total = 0;
  std::vector<uint64_t> per_leaf(tree.value().nodes().size(), 0);
  std::vector<int> path, near;
  for (const hf::Vec3 &p : points) {
    const double q[3] = {p[0], p[1], p[2]};
    const int leaf = tree.value().FindLeaf(q, &path);
    ASSERT_GE(leaf, 0);
    ++per_leaf[leaf];
    tree.value().LeavesNear(q, 0.0, leaf, &near);
    EXPECT_TRUE(near.empty());
  }
  for (size_t i = 0; i < per_leaf.size(); ++i) {
    const hfdraco::OctreeNode &node = tree.value().nodes()[i];
    if (!node.leaf) continue;
    EXPECT_EQ(per_leaf[i], node.count);
    EXPECT_LE(node.count, 700u);
    total += node.count;
  }
  EXPECT_EQ(total, points.size());
  EXPECT_GE(tree.value().leaf_count(), 15u);
}

}  // namespace

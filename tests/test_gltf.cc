// glTF pipeline library: load/save, compress (height field, kd-tree, sequential), expand,
// pass-through of everything that is not a point cloud, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <set>

#include "draco/core/decoder_buffer.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/gltf_accessor.h"
#include "draco_ext/gltf_compress.h"
#include "draco_ext/gltf_document.h"
#include "draco_ext/gltf_expand.h"
#include "draco_ext/gltf_point_cloud.h"
#include "hfcore/geometry/neighbours.h"
#include "hfdraco/hfdraco.h"
#include "util/draco_fixtures.h"
#include "util/gltf_fixtures.h"
#include "util/surfaces.h"
#include "util/test_env.h"

namespace {

using hfdraco::GltfDocument;
using hfdraco::GltfJson;
using hftest::MixedAssetLayout;

const GltfJson &Primitive(const GltfDocument &d, int mesh, int primitive) {
  return d.json["meshes"][mesh]["primitives"][primitive];
}

bool Declared(const GltfDocument &d, const char *list, const std::string &name) {
  if (!d.json.contains(list)) return false;
  for (const GltfJson &n : d.json[list]) {
    if (n == name) return true;
  }
  return false;
}

hf::PointList ToPoints(const std::vector<float> &xyz) {
  hf::PointList points;
  for (size_t i = 0; i + 2 < xyz.size(); i += 3)
    points.emplace_back(xyz[i], xyz[i + 1], xyz[i + 2]);
  return points;
}

GltfDocument Reload(const GltfDocument &document) {
  auto glb = hfdraco::EncodeGlb(document);
  EXPECT_TRUE(glb.ok()) << glb.status().error_msg_string();
  auto parsed = hfdraco::ParseGltf(glb.value().data(), glb.value().size(), "");
  EXPECT_TRUE(parsed.ok()) << parsed.status().error_msg_string();
  return std::move(parsed).value();
}

// The objects that must pass through compress and expand untouched.
void ExpectPassThrough(const GltfDocument &before, const GltfDocument &after) {
  EXPECT_EQ(hftest::CompareNonPointPrimitives(before, after), "");
  for (const char *key : {"materials", "textures", "samplers", "cameras", "nodes", "scenes",
                          "scene", "animations", "extras", "asset"}) {
    EXPECT_EQ(before.json[key], after.json[key]) << key;
  }
  // Animation samplers read the same bytes (their accessors may be renumbered).
  const GltfJson &samplers = after.json["animations"][0]["samplers"][0];
  const GltfJson &original = before.json["animations"][0]["samplers"][0];
  for (const char *k : {"input", "output"}) {
    EXPECT_EQ(hftest::AccessorBytes(before, original[k].get<int>()),
              hftest::AccessorBytes(after, samplers[k].get<int>()));
  }
  // The image keeps its bytes and properties.
  GltfJson image_before = before.json["images"][0], image_after = after.json["images"][0];
  auto view_b = hfdraco::GetBufferViewBytes(before, image_before["bufferView"].get<int>());
  auto view_a = hfdraco::GetBufferViewBytes(after, image_after["bufferView"].get<int>());
  ASSERT_TRUE(view_b.ok() && view_a.ok());
  EXPECT_EQ(std::vector<uint8_t>(view_a.value().data, view_a.value().data + view_a.value().size),
            hftest::TinyPng());
  image_before.erase("bufferView");
  image_after.erase("bufferView");
  EXPECT_EQ(image_before, image_after);
  EXPECT_TRUE(Declared(after, "extensionsUsed", "KHR_materials_emissive_strength"));
}

// Every compressed POINTS primitive: extension with its stream, accessors without data that
// describe exactly what the stream decodes to.
void ExpectCompressedPrimitive(const GltfDocument &d, int mesh, int primitive,
                               const std::string &extension) {
  SCOPED_TRACE(hfdraco::PrimitivePointer(mesh, primitive));
  const GltfJson &p = Primitive(d, mesh, primitive);
  ASSERT_TRUE(p.contains("extensions") && p["extensions"].contains(extension)) << p.dump();
  const GltfJson &ext = p["extensions"][extension];
  auto stream = hfdraco::GetBufferViewBytes(d, ext["bufferView"].get<int>());
  ASSERT_TRUE(stream.ok());
  auto decoded = hfdraco::DecodeBuffer(reinterpret_cast<const char *>(stream.value().data),
                                       stream.value().size);
  ASSERT_TRUE(decoded.ok()) << decoded.status().error_msg_string();
  const draco::PointCloud &cloud = *decoded.value();
  ASSERT_EQ(ext["attributes"].size(), p["attributes"].size());
  for (auto it = p["attributes"].begin(); it != p["attributes"].end(); ++it) {
    const GltfJson &accessor = d.json["accessors"][it->get<int>()];
    EXPECT_FALSE(accessor.contains("bufferView")) << it.key();
    EXPECT_EQ(accessor["count"].get<size_t>(), cloud.num_points()) << it.key();
    const draco::PointAttribute *attribute =
        cloud.GetAttributeByUniqueId(ext["attributes"][it.key()].get<uint32_t>());
    ASSERT_NE(attribute, nullptr) << it.key();
    EXPECT_EQ(accessor["componentType"].get<int>(),
              hfdraco::GltfComponentTypeOf(attribute->data_type()));
    if (it.key() == "POSITION") {
      auto layout = hfdraco::GetAccessorLayout(d, it->get<int>());
      ASSERT_TRUE(layout.ok());
      auto values = hfdraco::PackAttributeValues(*attribute, cloud.num_points(), layout.value(),
                                                 layout.value().element_size);
      ASSERT_TRUE(values.ok());
      GltfJson min, max;
      hfdraco::ComputeMinMax(values.value().data(), cloud.num_points(), hfdraco::kGltfFloat, 3,
                             &min, &max);
      EXPECT_EQ(accessor["min"], min);
      EXPECT_EQ(accessor["max"], max);
    }
  }
}

// Positions of the expanded primitive lie on the sphere of the fixture, and every input point
// has an output point near it.
void ExpectSphere(const GltfDocument &d, int mesh, int primitive, double tolerance,
                  const hf::PointList &input) {
  const hf::PointList points = ToPoints(
      hftest::FloatElements(d, Primitive(d, mesh, primitive)["attributes"]["POSITION"].get<int>()));
  ASSERT_GT(points.size(), input.size() / 2);
  double worst = 0;
  for (const hf::Vec3 &p : points) worst = std::max(worst, std::abs(p.norm() - 1.0));
  EXPECT_LT(worst, tolerance);
  hf::KdTree3 tree(points);
  double farthest = 0;
  for (const hf::Vec3 &q : input) farthest = std::max(farthest, std::sqrt(tree.Nearest(q).sq_dist));
  EXPECT_LT(farthest, 0.1);  // spacing of the fixture is 0.06
}

TEST(GltfDocument, ParsesAndSavesBothContainers) {
  const GltfDocument asset = hftest::MakeMixedAsset();
  ASSERT_TRUE(hfdraco::ValidateGltfDocument(asset).ok());
  const GltfDocument reloaded = Reload(asset);
  EXPECT_EQ(reloaded.buffers.size(), 1u);  // two input buffers packed into the BIN chunk
  ExpectPassThrough(asset, reloaded);
  // Points too: without compression every accessor reads the same bytes.
  for (int p = 0; p < 2; ++p) {
    for (const char *semantic : {"POSITION", "COLOR_0"}) {
      EXPECT_EQ(hftest::AccessorBytes(asset, Primitive(asset, 1, p)["attributes"][semantic]),
                hftest::AccessorBytes(reloaded, Primitive(reloaded, 1, p)["attributes"][semantic]));
    }
  }
}

TEST(GltfDocument, PackingKeepsAlignmentModuloFour) {
  GltfDocument asset = hftest::MakeMixedAsset();
  // Shift a view to an odd offset of a new buffer; its accessor offset stays valid.
  asset.buffers.push_back(std::vector<uint8_t>(3, 0xAB));
  const auto view = hfdraco::GetBufferViewBytes(asset, 0);
  ASSERT_TRUE(view.ok());
  asset.buffers.back().insert(asset.buffers.back().end(), view.value().data,
                              view.value().data + view.value().size);
  asset.json["buffers"].push_back({{"byteLength", asset.buffers.back().size()}});
  asset.json["bufferViews"][0]["buffer"] = 2;
  asset.json["bufferViews"][0]["byteOffset"] = 3;
  ASSERT_TRUE(hfdraco::ValidateGltfDocument(asset).ok());
  GltfDocument packed = asset;
  hfdraco::PackBuffers(&packed);
  EXPECT_EQ(packed.json["bufferViews"][0]["byteOffset"].get<size_t>() % 4, 3u);
  EXPECT_EQ(hftest::AccessorBytes(asset, 0), hftest::AccessorBytes(packed, 0));
}

TEST(GltfCompress, HeightFieldRoundTripKeepsEverythingElse) {
  const GltfDocument asset = hftest::MakeMixedAsset();
  GltfDocument compressed = asset;
  hfdraco::GltfCompressOptions options;
  // Finest positions: this test is about the pipeline (the rate also pays for the normals
  // and colours carried along).
  options.heightfield.all_bitplanes = true;
  hfdraco::GltfPipelineReport report;
  const draco::Status status = hfdraco::CompressGltfPointClouds(options, &compressed, &report);
  ASSERT_TRUE(status.ok()) << status.error_msg_string();
  ASSERT_EQ(report.CompressedCount(), 3u);
  EXPECT_TRUE(Declared(compressed, "extensionsUsed", hfdraco::kHeightFieldGltfExtension));
  EXPECT_TRUE(Declared(compressed, "extensionsRequired", hfdraco::kHeightFieldGltfExtension));
  ExpectCompressedPrimitive(compressed, 1, 0, hfdraco::kHeightFieldGltfExtension);
  ExpectCompressedPrimitive(compressed, 1, 1, hfdraco::kHeightFieldGltfExtension);
  ExpectCompressedPrimitive(compressed, 2, 0, hfdraco::kHeightFieldGltfExtension);
  EXPECT_EQ(Primitive(compressed, 1, 1)["extras"], Primitive(asset, 1, 1)["extras"]);
  EXPECT_EQ(Primitive(compressed, 1, 0)["material"], 1);
  // The shared POSITION accessor of the grid still has its data; the points got their own.
  EXPECT_NE(Primitive(compressed, 2, 0)["attributes"]["POSITION"],
            Primitive(compressed, 0, 0)["attributes"]["POSITION"]);
  ExpectPassThrough(asset, compressed);
  // The points' original data is gone (only the image and the grid remain besides streams).
  EXPECT_LT(hfdraco::EncodeGlb(compressed).value().size(),
            hfdraco::EncodeGlb(asset).value().size() / 2);

  GltfDocument expanded = Reload(compressed);
  ASSERT_TRUE(hfdraco::ExpandGltf(&expanded, &report).ok());
  expanded = Reload(expanded);
  EXPECT_FALSE(Declared(expanded, "extensionsUsed", hfdraco::kHeightFieldGltfExtension));
  EXPECT_FALSE(expanded.json.contains("extensionsRequired"));
  ExpectPassThrough(asset, expanded);
  for (int m = 1; m <= 2; ++m) {
    for (size_t p = 0; p < expanded.json["meshes"][m]["primitives"].size(); ++p) {
      const GltfJson &primitive = Primitive(expanded, m, static_cast<int>(p));
      EXPECT_FALSE(primitive.contains("extensions"));
      for (auto it = primitive["attributes"].begin(); it != primitive["attributes"].end(); ++it) {
        EXPECT_FALSE(hftest::AccessorBytes(expanded, it->get<int>()).empty()) << it.key();
      }
    }
  }
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.06);
  ExpectSphere(expanded, 1, 0, 0.01, sphere.points);
  // Colours keep their glTF type (normalized bytes, padded stride) and are the input's, coded
  // on the grid (within a few levels of an input colour).
  const GltfJson &colour =
      expanded.json["accessors"][Primitive(expanded, 1, 0)["attributes"]["COLOR_0"].get<int>()];
  EXPECT_EQ(colour["componentType"], hfdraco::kGltfUnsignedByte);
  EXPECT_EQ(colour["normalized"], true);
  EXPECT_EQ(expanded.json["bufferViews"][colour["bufferView"].get<int>()]["byteStride"], 4);
  std::set<std::vector<uint8_t>> input_colours, output_colours;
  const std::vector<uint8_t> in_bytes =
      hftest::AccessorBytes(asset, Primitive(asset, 1, 0)["attributes"]["COLOR_0"].get<int>());
  const std::vector<uint8_t> out_bytes = hftest::AccessorBytes(
      expanded, Primitive(expanded, 1, 0)["attributes"]["COLOR_0"].get<int>());
  for (size_t i = 0; i + 2 < in_bytes.size(); i += 3)
    input_colours.insert({in_bytes.begin() + i, in_bytes.begin() + i + 3});
  for (size_t i = 0; i + 2 < out_bytes.size(); i += 3)
    output_colours.insert({out_bytes.begin() + i, out_bytes.begin() + i + 3});
  for (const auto &c : output_colours) {
    int nearest = 256;
    for (const auto &in : input_colours) {
      int d = 0;
      for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(int{c[k]} - int{in[k]}));
      nearest = std::min(nearest, d);
    }
    EXPECT_LE(nearest, 12);
  }
  // Float VEC4 colours and the unsigned short generic attribute keep their types.
  const GltfJson &terrain = Primitive(expanded, 1, 1)["attributes"];
  EXPECT_EQ(expanded.json["accessors"][terrain["COLOR_0"].get<int>()]["type"], "VEC4");
  EXPECT_EQ(expanded.json["accessors"][terrain["COLOR_0"].get<int>()]["componentType"],
            hfdraco::kGltfFloat);
  EXPECT_EQ(expanded.json["accessors"][terrain["_INTENSITY"].get<int>()]["componentType"],
            hfdraco::kGltfUnsignedShort);
  EXPECT_TRUE(hfdraco::ValidateGltfDocument(expanded).ok());
}

TEST(GltfCompress, KdTreeWritesKhrDracoAndExpandsWithinQuantization) {
  const GltfDocument asset = hftest::MakeMixedAsset();
  GltfDocument compressed = asset;
  hfdraco::GltfCompressOptions options;
  options.method = hfdraco::GltfPointCloudMethod::kKdTree;
  hfdraco::GltfPipelineReport report;
  // Float VEC4 colours cannot go through the kd-tree coder unquantized: a clear error.
  draco::Status status = hfdraco::CompressGltfPointClouds(options, &compressed, &report);
  if (!status.ok()) {
    EXPECT_NE(status.error_msg_string().find("/meshes/1/primitives/1"), std::string::npos)
        << status.error_msg_string();
    compressed = asset;
    compressed.json["meshes"][1]["primitives"][1]["attributes"].erase("COLOR_0");
    status = hfdraco::CompressGltfPointClouds(options, &compressed, &report);
  }
  ASSERT_TRUE(status.ok()) << status.error_msg_string();
  EXPECT_TRUE(Declared(compressed, "extensionsRequired", hfdraco::kDracoGltfExtension));
  EXPECT_FALSE(Declared(compressed, "extensionsUsed", hfdraco::kHeightFieldGltfExtension));
  ExpectCompressedPrimitive(compressed, 1, 0, hfdraco::kDracoGltfExtension);
  ExpectPassThrough(asset, compressed);
  GltfDocument expanded = Reload(compressed);
  ASSERT_TRUE(hfdraco::ExpandGltf(&expanded).ok());
  ExpectPassThrough(asset, expanded);
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.06);
  // 11 bits over the 2-unit box: half a step is 2 / 2047 / 2 per axis.
  ExpectSphere(expanded, 1, 0, 2.0 / 2047, sphere.points);
  const GltfJson &points = Primitive(expanded, 1, 0);
  EXPECT_EQ(expanded.json["accessors"][points["attributes"]["POSITION"].get<int>()]["count"],
            sphere.points.size());
  // Colours are integers: the kd-tree keeps every one of them (in its own point order).
  std::multiset<std::vector<uint8_t>> in, out;
  const std::vector<uint8_t> a =
      hftest::AccessorBytes(asset, Primitive(asset, 1, 0)["attributes"]["COLOR_0"].get<int>());
  const std::vector<uint8_t> b =
      hftest::AccessorBytes(expanded, points["attributes"]["COLOR_0"].get<int>());
  for (size_t i = 0; i + 2 < a.size(); i += 3) in.insert({a.begin() + i, a.begin() + i + 3});
  for (size_t i = 0; i + 2 < b.size(); i += 3) out.insert({b.begin() + i, b.begin() + i + 3});
  EXPECT_EQ(in, out);
}

TEST(GltfCompress, SequentialKeepsFloatColours) {
  const GltfDocument asset = hftest::MakeMixedAsset();
  GltfDocument compressed = asset;
  hfdraco::GltfCompressOptions options;
  options.method = hfdraco::GltfPointCloudMethod::kSequential;
  ASSERT_TRUE(hfdraco::CompressGltfPointClouds(options, &compressed).ok());
  ExpectCompressedPrimitive(compressed, 1, 1, hfdraco::kDracoGltfExtension);
  GltfDocument expanded = Reload(compressed);
  ASSERT_TRUE(hfdraco::ExpandGltf(&expanded).ok());
  ExpectPassThrough(asset, expanded);
  // Sequential keeps the point order; colours are not quantized.
  const GltfJson &terrain = Primitive(expanded, 1, 1)["attributes"];
  EXPECT_EQ(
      hftest::FloatElements(expanded, terrain["COLOR_0"].get<int>()),
      hftest::FloatElements(asset, Primitive(asset, 1, 1)["attributes"]["COLOR_0"].get<int>()));
}

TEST(GltfCompress, IndexedPointsAreCompressedAsTheirSelection) {
  GltfDocument asset = hftest::MakePointAsset(800, /*indexed=*/true);
  hfdraco::GltfCompressOptions options;
  options.method = hfdraco::GltfPointCloudMethod::kSequential;
  ASSERT_TRUE(hfdraco::CompressGltfPointClouds(options, &asset).ok());
  EXPECT_FALSE(Primitive(asset, 0, 0).contains("indices"));
  EXPECT_EQ(asset.json["accessors"].size(), 1u);  // the index accessor is gone
  ASSERT_TRUE(hfdraco::ExpandGltf(&asset).ok());
  const std::vector<float> xyz = hftest::FloatElements(asset, 0);
  const GltfDocument original = hftest::MakePointAsset(800, true);
  const std::vector<float> first = hftest::FloatElements(original, 0);
  ASSERT_EQ(xyz.size(), first.size());
  // Sequential keeps the order of the indices: the last point comes first.
  const size_t n = first.size() / 3;
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(xyz[c], first[(n - 1) * 3 + c], 2.0 / 2047);
}

TEST(GltfCompress, AssetWithoutPointCloudsIsUnchanged) {
  GltfDocument asset = hftest::MakeMixedAsset();
  asset.json["meshes"].erase(2);
  asset.json["meshes"].erase(1);
  asset.json["nodes"][1].erase("mesh");
  asset.json["nodes"].erase(3);
  asset.json["scenes"][0]["nodes"] = {0, 1};
  ASSERT_TRUE(hfdraco::ValidateGltfDocument(asset).ok());
  GltfDocument compressed = asset;
  hfdraco::GltfPipelineReport report;
  ASSERT_TRUE(
      hfdraco::CompressGltfPointClouds(hfdraco::GltfCompressOptions(), &compressed, &report).ok());
  EXPECT_EQ(report.CompressedCount(), 0u);
  ASSERT_FALSE(report.warnings.empty());
  EXPECT_EQ(compressed.json, asset.json);
  EXPECT_EQ(compressed.buffers, asset.buffers);
}

TEST(GltfFiles, ExternalAndEmbeddedBuffersBothWays) {
  const std::string dir = hftest::TempDir("gltf_buffers");
  const GltfDocument asset = hftest::MakeMixedAsset();
  hfdraco::GltfSaveOptions external, embedded;
  external.buffer_storage = hfdraco::GltfBufferStorage::kExternal;
  embedded.buffer_storage = hfdraco::GltfBufferStorage::kEmbedded;
  ASSERT_TRUE(hfdraco::SaveGltfFile(asset, dir + "/external.gltf", external).ok());
  ASSERT_TRUE(hfdraco::SaveGltfFile(asset, dir + "/embedded.gltf", embedded).ok());
  EXPECT_TRUE(hftest::FileExists(dir + "/external.bin"));
  for (const char *name : {"external", "embedded"}) {
    SCOPED_TRACE(name);
    auto loaded = hfdraco::LoadGltfFile(dir + "/" + name + ".gltf");
    ASSERT_TRUE(loaded.ok()) << loaded.status().error_msg_string();
    EXPECT_EQ(loaded.value().embedded_buffers, std::string(name) == "embedded");
    GltfDocument document = std::move(loaded).value();
    hfdraco::GltfCompressOptions options;
    options.method = hfdraco::GltfPointCloudMethod::kSequential;
    ASSERT_TRUE(hfdraco::CompressGltfPointClouds(options, &document).ok());
    // kAsInput keeps the storage of the input.
    const std::string out = dir + "/" + name + "_compressed.gltf";
    ASSERT_TRUE(hfdraco::SaveGltfFile(document, out).ok());
    EXPECT_EQ(hftest::FileExists(dir + "/" + name + "_compressed.bin"),
              std::string(name) == "external");
    auto compressed = hfdraco::LoadGltfFile(out);
    ASSERT_TRUE(compressed.ok()) << compressed.status().error_msg_string();
    GltfDocument expanded = std::move(compressed).value();
    ASSERT_TRUE(hfdraco::ExpandGltf(&expanded).ok());
    ASSERT_TRUE(hfdraco::SaveGltfFile(expanded, dir + "/" + name + "_expanded.glb").ok());
    auto final_asset = hfdraco::LoadGltfFile(dir + "/" + name + "_expanded.glb");
    ASSERT_TRUE(final_asset.ok());
    ExpectPassThrough(asset, final_asset.value());
  }
}

TEST(GltfFiles, RelativeImageUrisFollowTheOutput) {
  const std::string dir = hftest::TempDir("gltf_images");
  GltfDocument asset = hftest::MakeMixedAsset();
  asset.json["images"][0].erase("bufferView");
  asset.json["images"][0].erase("mimeType");
  asset.json["images"][0]["uri"] = "textures/checker%20map.png";
  std::filesystem::create_directories(dir + "/in/textures");
  hftest::WriteFileBytes(dir + "/in/textures/checker map.png",
                         std::string(hftest::TinyPng().begin(), hftest::TinyPng().end()));
  ASSERT_TRUE(hfdraco::SaveGltfFile(asset, dir + "/in/asset.gltf").ok());
  auto loaded = hfdraco::LoadGltfFile(dir + "/in/asset.gltf");
  ASSERT_TRUE(loaded.ok());
  EXPECT_EQ(loaded.value().json["images"][0]["uri"], "textures/checker%20map.png");
  ASSERT_TRUE(hfdraco::SaveGltfFile(loaded.value(), dir + "/out/deeper/asset.glb").ok());
  auto moved = hfdraco::LoadGltfFile(dir + "/out/deeper/asset.glb");
  ASSERT_TRUE(moved.ok());
  EXPECT_EQ(moved.value().json["images"][0]["uri"], "../../in/textures/checker%20map.png");
}

TEST(GltfWrap, PointCloudBecomesOneNodeAsset) {
  const hftest::SampledSurface sphere = hftest::SampleSphere(1.0, 0.1);
  std::unique_ptr<draco::PointCloud> cloud =
      hftest::MakeDracoPointCloud(sphere.points, sphere.normals);
  hftest::AddColours(
      cloud.get(),
      [](uint32_t i) { return std::array<uint8_t, 3>{static_cast<uint8_t>(i), 7, 200}; },
      /*normalized=*/false);
  auto wrapped = hfdraco::WrapPointCloudAsGltf(*cloud);
  ASSERT_TRUE(wrapped.ok()) << wrapped.status().error_msg_string();
  const GltfDocument &d = wrapped.value();
  const GltfJson &p = Primitive(d, 0, 0);
  EXPECT_EQ(p["mode"], 0);
  const GltfJson &c = d.json["accessors"][p["attributes"]["COLOR_0"].get<int>()];
  EXPECT_EQ(c["componentType"], hfdraco::kGltfUnsignedByte);
  EXPECT_EQ(c["normalized"], true);
  const std::vector<uint8_t> rgb = hftest::AccessorBytes(d, p["attributes"]["COLOR_0"].get<int>());
  ASSERT_EQ(rgb.size(), 3u * cloud->num_points());
  EXPECT_EQ(rgb[3 * 5], 5);  // plain integer colours keep their values
  EXPECT_EQ(rgb[3 * 5 + 2], 200);
  EXPECT_EQ(hftest::FloatElements(d, p["attributes"]["POSITION"].get<int>()).size(),
            3u * sphere.points.size());
  EXPECT_TRUE(d.json["accessors"][p["attributes"]["POSITION"].get<int>()].contains("min"));
}

// --- Bad input -------------------------------------------------------------------------

std::string ParseError(const std::string &text) {
  auto parsed = hfdraco::ParseGltf(reinterpret_cast<const uint8_t *>(text.data()), text.size(), "");
  return parsed.ok() ? "" : parsed.status().error_msg_string();
}

std::string GltfText(const GltfDocument &document) {
  GltfDocument d = document;
  hfdraco::PackBuffers(&d);
  d.json["buffers"][0]["uri"] = "data:application/octet-stream;base64," +
                                hfdraco::Base64Encode(d.buffers[0].data(), d.buffers[0].size());
  return d.json.dump();
}

TEST(GltfBadInput, BrokenJson) {
  EXPECT_NE(ParseError("{\"asset\": {\"version\": \"2.0\"},").find("broken glTF JSON"),
            std::string::npos);
  EXPECT_NE(ParseError("[1, 2]").find("must be an object"), std::string::npos);
  EXPECT_NE(ParseError("{\"meshes\": []}").find("/asset"), std::string::npos);
  EXPECT_NE(ParseError("{\"asset\": {\"version\": \"1.0\"}}").find("1.0"), std::string::npos);
}

TEST(GltfBadInput, IndicesAndRangesOutOfBounds) {
  GltfDocument asset = hftest::MakePointAsset(200, false);
  GltfDocument bad = asset;
  bad.json["accessors"][0]["bufferView"] = 9;
  EXPECT_NE(ParseError(GltfText(bad))
                .find("/accessors/0/bufferView: bufferViews index 9 is out of range"),
            std::string::npos)
      << ParseError(GltfText(bad));
  bad = asset;
  hfdraco::PackBuffers(&bad);
  bad.json["bufferViews"][0]["byteLength"] = bad.buffers[0].size() + 4;
  const std::string text = [&] {
    GltfJson j = bad.json;
    j["buffers"][0]["uri"] = "data:application/octet-stream;base64," +
                             hfdraco::Base64Encode(bad.buffers[0].data(), bad.buffers[0].size());
    return j.dump();
  }();
  EXPECT_NE(ParseError(text).find("/bufferViews/0: byteOffset 0 + byteLength"), std::string::npos)
      << ParseError(text);
  bad = asset;
  bad.json["accessors"][0]["count"] = 100000;
  EXPECT_NE(ParseError(GltfText(bad)).find("/accessors/0: 100000 elements"), std::string::npos);
  bad = asset;
  bad.json["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = "zero";
  EXPECT_NE(ParseError(GltfText(bad)).find("/meshes/0/primitives/0/attributes/POSITION"),
            std::string::npos);
}

TEST(GltfBadInput, TruncatedGlbAndBadBuffers) {
  const GltfDocument asset = hftest::MakePointAsset(200, false);
  const std::vector<uint8_t> glb = hfdraco::EncodeGlb(asset).value();
  auto truncated = hfdraco::ParseGltf(glb.data(), glb.size() - 100, "");
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.status().error_msg_string().find("truncated"), std::string::npos);
  GltfJson j = GltfJson::parse(GltfText(asset));
  j["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@";
  EXPECT_NE(ParseError(j.dump()).find("/buffers/0/uri: invalid base64"), std::string::npos);
  j["buffers"][0]["uri"] = "missing.bin";
  auto missing = hfdraco::ParseGltf(reinterpret_cast<const uint8_t *>(j.dump().data()),
                                    j.dump().size(), hftest::TempDir("gltf_missing"));
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().error_msg_string().find("missing.bin"), std::string::npos);
  j["buffers"][0]["uri"] = "https://example.com/data.bin";
  EXPECT_NE(ParseError(j.dump()).find("not a relative file reference"), std::string::npos);
  j["extensionsUsed"] = {"EXT_meshopt_compression"};
  j["buffers"][0]["uri"] = GltfJson::parse(GltfText(asset))["buffers"][0]["uri"];
  EXPECT_NE(ParseError(j.dump()).find("EXT_meshopt_compression"), std::string::npos);
}

TEST(GltfBadInput, TruncatedStreamInsideTheExtension) {
  GltfDocument asset = hftest::MakeMixedAsset();
  hfdraco::GltfCompressOptions options;
  options.heightfield.bits_per_point = 4;
  ASSERT_TRUE(hfdraco::CompressGltfPointClouds(options, &asset).ok());
  hfdraco::PackBuffers(&asset);
  const int view =
      Primitive(asset, 1, 0)["extensions"][hfdraco::kHeightFieldGltfExtension]["bufferView"];
  for (const size_t keep : {size_t{30}, size_t{5}}) {
    GltfDocument bad = asset;
    bad.json["bufferViews"][view]["byteLength"] = keep;
    const draco::Status status = hfdraco::ExpandGltf(&bad);
    ASSERT_FALSE(status.ok());
    EXPECT_NE(status.error_msg_string().find(
                  "/meshes/1/primitives/0/extensions/HFDRACO_point_cloud_compression: cannot "
                  "decode the Draco stream in bufferView"),
              std::string::npos)
        << status.error_msg_string();
  }
  GltfDocument bad = asset;
  bad.json["meshes"][1]["primitives"][0]["extensions"][hfdraco::kHeightFieldGltfExtension]
          ["attributes"]["NORMAL"] = 77;
  const draco::Status status = hfdraco::ExpandGltf(&bad);
  ASSERT_FALSE(status.ok());
  EXPECT_NE(status.error_msg_string().find("no attribute with unique id 77"), std::string::npos);
}

TEST(GltfModels, BunnyAtTwoBitsPerPoint) {
  const std::string path = hftest::ModelPath("bunny.ply");
  if (path.empty()) GTEST_SKIP() << "../shared/models/bunny.ply not found";
  hfdraco::GeometryReadOptions read;
  read.as_point_cloud = true;
  auto cloud = hfdraco::ReadGeometryFile(path, read);
  ASSERT_TRUE(cloud.ok());
  auto wrapped = hfdraco::WrapPointCloudAsGltf(*cloud.value());
  ASSERT_TRUE(wrapped.ok());
  GltfDocument asset = std::move(wrapped).value();
  hfdraco::GltfPipelineReport report;
  ASSERT_TRUE(
      hfdraco::CompressGltfPointClouds(hfdraco::GltfCompressOptions(), &asset, &report).ok());
  ASSERT_EQ(report.primitives.size(), 1u);
  EXPECT_LE(8.0 * report.primitives[0].stream_bytes / report.primitives[0].input_points, 2.05);
  GltfDocument expanded = Reload(asset);
  ASSERT_TRUE(hfdraco::ExpandGltf(&expanded).ok());
  EXPECT_EQ(expanded.json["accessors"][0]["count"].get<size_t>(),
            report.primitives[0].output_points);
  // The pipeline adds no error of its own: the points are exactly what the codec decodes.
  draco::EncoderBuffer direct;
  ASSERT_TRUE(
      hfdraco::EncodeHeightField(*cloud.value(), hfdraco::HeightFieldEncoderOptions(), &direct)
          .ok());
  EXPECT_EQ(direct.size(), report.primitives[0].stream_bytes);
  auto decoded = hfdraco::DecodeBuffer(direct.data(), direct.size());
  ASSERT_TRUE(decoded.ok());
  const draco::PointAttribute *position =
      decoded.value()->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  std::vector<float> expected(3 * decoded.value()->num_points());
  for (uint32_t i = 0; i < decoded.value()->num_points(); ++i) {
    position->GetMappedValue(draco::PointIndex(i), &expected[3 * i]);
  }
  EXPECT_EQ(hftest::FloatElements(expanded, 0), expected);
}

}  // namespace

#include "draco_ext/tiles/tiler.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>
#include <thread>

#include <unistd.h>

#include "draco/attributes/geometry_attribute.h"
#include "draco_ext/geometry_io.h"
#include "draco_ext/gltf_compress.h"
#include "draco_ext/gltf_document.h"
#include "draco_ext/gltf_point_cloud.h"
#include "draco_ext/tiles/octree_split.h"
#include "draco_ext/tiles/tile_reader.h"
#include "draco_ext/tiles/tile_store.h"
#include "draco_ext/tiles/tileset_writer.h"
#include "hfcore/geometry/neighbours.h"
#include "hfdraco/hfdraco.h"

namespace hfdraco {
namespace {

namespace fs = std::filesystem;

constexpr size_t kReadChunkPoints = 1 << 16;
constexpr int kFinestGridLevel = 16;
constexpr uint64_t kMiB = 1ull << 20;
// A tile's .glb beyond its height-field stream: GLB headers, glTF JSON (measured ~770 bytes
// for positions, more for a COLOR accessor).
constexpr double kGlbOverheadBytes = 770;
constexpr double kGlbColourOverheadBytes = 150;
// Tiles with fewer points are coded with Draco's kd-tree (16-bit positions).
constexpr uint64_t kMinHeightFieldPoints = 64;
// Margin points a leaf may receive, as a share of its own (for the budget).
constexpr double kMarginAllowance = 1.25;

draco::Status Invalid(const std::string &message) {
  return draco::Status(draco::Status::INVALID_PARAMETER, message);
}

double Seconds(std::chrono::steady_clock::time_point since) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count();
}

// A uniform number in [0, 1) from a point's index in the input (splitmix64): which coarser
// levels keep the point. Nested: a point kept at a fraction is kept at every larger one.
double IndexHash(uint64_t index) {
  uint64_t z = index + 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  z ^= z >> 31;
  return static_cast<double>(z >> 11) * (1.0 / 9007199254740992.0);
}

// glTF is y-up and 3D Tiles z-up: content is stored as (x, z, -y) and viewers rotate it back
// (3D Tiles 1.1, "glTF transforms").
void ZUpToYUp(const float in[3], float out[3]) {
  out[0] = in[0];
  out[1] = in[2];
  out[2] = -in[1];
}
void YUpToZUp(const float in[3], float out[3]) {
  out[0] = in[0];
  out[1] = -in[2];
  out[2] = in[1];
}

std::unique_ptr<draco::PointCloud> MakeTileCloud(const std::vector<SpillRecord> &records,
                                                 bool with_margin, bool colour) {
  size_t n = 0;
  for (const SpillRecord &r : records) n += (with_margin || r.flags == 0) ? 1 : 0;
  auto pc = std::make_unique<draco::PointCloud>();
  pc->set_num_points(static_cast<draco::PointIndex::ValueType>(n));
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  draco::PointAttribute *positions = pc->attribute(pc->AddAttribute(position, true, n));
  draco::PointAttribute *colours = nullptr;
  if (colour) {
    draco::GeometryAttribute rgb;
    rgb.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, true, 3, 0);
    colours = pc->attribute(pc->AddAttribute(rgb, true, n));
  }
  size_t i = 0;
  for (const SpillRecord &r : records) {
    if (!with_margin && r.flags != 0) continue;
    float p[3];
    ZUpToYUp(r.position, p);
    positions->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), p);
    if (colours != nullptr) {
      colours->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), r.rgb);
    }
    ++i;
  }
  return pc;
}

// The compressed stream (height field, or Draco for tiny tiles) of a one-primitive document.
draco::StatusOr<BufferViewBytes> StreamOf(const GltfDocument &document) {
  const GltfJson &primitive = document.json["meshes"][0]["primitives"][0];
  if (primitive.contains("extensions")) {
    for (const char *extension : {kHeightFieldGltfExtension, kDracoGltfExtension}) {
      if (primitive["extensions"].contains(extension)) {
        return GetBufferViewBytes(document,
                                  primitive["extensions"][extension]["bufferView"].get<int>());
      }
    }
  }
  return draco::Status(draco::Status::DRACO_ERROR, "the tile was not compressed");
}

// Positions (z-up local frame) of a decoded height-field stream.
// With `colours`, also the RGB of each point (appended; nothing if the stream has none).
draco::StatusOr<hf::PointList> DecodeStreamPositions(const uint8_t *data, size_t size,
                                                     std::vector<uint8_t> *colours = nullptr) {
  DRACO_ASSIGN_OR_RETURN(std::unique_ptr<draco::PointCloud> decoded,
                         DecodeBuffer(reinterpret_cast<const char *>(data), size, 1));
  const draco::PointAttribute *position =
      decoded->GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (position == nullptr) return draco::Status(draco::Status::DRACO_ERROR, "no positions");
  hf::PointList points(decoded->num_points());
  for (draco::PointIndex i(0); i < decoded->num_points(); ++i) {
    float y_up[3] = {0, 0, 0}, z_up[3];
    if (!position->ConvertValue<float, 3>(position->mapped_index(i), y_up)) {
      return draco::Status(draco::Status::DRACO_ERROR, "positions are not 3D");
    }
    YUpToZUp(y_up, z_up);
    points[i.value()] = hf::Vec3(z_up[0], z_up[1], z_up[2]);
  }
  const draco::PointAttribute *colour = decoded->GetNamedAttribute(draco::GeometryAttribute::COLOR);
  if (colours != nullptr && colour != nullptr) {
    for (draco::PointIndex i(0); i < decoded->num_points(); ++i) {
      uint8_t rgba[4] = {0, 0, 0, 255};
      colour->ConvertValue<uint8_t>(colour->mapped_index(i), rgba);
      colours->insert(colours->end(), rgba, rgba + 3);
    }
  }
  return points;
}

// Mean squared distance of `from` to its nearest point of `to` (summed, count returned).
double SumNearestSq(const hf::PointList &from, const hf::KdTree3 &to) {
  double sum = 0;
  for (const hf::Vec3 &p : from) sum += to.Nearest(p).sq_dist;
  return sum;
}

struct NodeResult {
  TileReport report;
  bool has_content = false;
  std::array<double, 3> min{}, max{};  // of the decoded content
};

// What the split leaves for the encodes and the write (OUT_DIR/.work/plan.json): the octree's
// shape, the spill files' record counts, and the options of the tile encodes.
struct PlanNode {
  int level = 0;
  bool leaf = true;
  std::array<int, 8> children{{-1, -1, -1, -1, -1, -1, -1, -1}};
  uint64_t records = 0;  // in the node's spill file
};

struct TilePlan {
  double bits_per_point = 2;
  double sampling_scale = 0;
  SeamMode seams = SeamMode::kOverlap;
  bool colour = false;
  std::vector<PlanNode> nodes;
  TilerReport report;  // the split's part: points, origin, tile_points, margin, octree figures
};

std::string WorkDir(const std::string &out_dir) { return out_dir + "/.work"; }
std::string TilesDir(const std::string &out_dir) { return out_dir + "/tiles"; }
std::string PlanPath(const std::string &out_dir) { return WorkDir(out_dir) + "/plan.json"; }
std::string ResultPath(const std::string &out_dir, int node) {
  return WorkDir(out_dir) + "/result_" + std::to_string(node) + ".json";
}

// Reads the spill files a TileStore wrote (and flushed), by the counts of the plan, from any
// process that sees OUT_DIR.
class SpillReader {
 public:
  SpillReader(const std::string &out_dir, const TilePlan &plan) : out_dir_(out_dir), plan_(plan) {}

  draco::Status ForEachChunk(size_t node, size_t max_records,
                             const std::function<void(const SpillRecord *, size_t)> &visit) const {
    return ReadSpillFile(SpillFilePath(WorkDir(out_dir_), node), plan_.nodes[node].records,
                         max_records, visit);
  }
  draco::StatusOr<std::vector<SpillRecord>> Load(size_t node) const {
    return LoadSpillFile(SpillFilePath(WorkDir(out_dir_), node), plan_.nodes[node].records);
  }

 private:
  std::string out_dir_;
  const TilePlan &plan_;
};

struct Job {
  const TilePlan *plan = nullptr;
  const SpillReader *store = nullptr;
  std::string tiles_dir;
};

// Leaves under `node` (itself if a leaf).
void SubtreeLeaves(const std::vector<PlanNode> &nodes, int node, std::vector<int> *out) {
  const PlanNode &n = nodes[node];
  if (n.leaf) {
    out->push_back(node);
    return;
  }
  for (int child : n.children) {
    if (child >= 0) SubtreeLeaves(nodes, child, out);
  }
}

draco::Status RunTileJob(const Job &job, int node, NodeResult *result) {
  const PlanNode &n = job.plan->nodes[node];
  TileReport &report = result->report;
  report.node = node;
  report.level = n.level;
  report.leaf = n.leaf;
  DRACO_ASSIGN_OR_RETURN(const std::vector<SpillRecord> records, job.store->Load(node));
  const bool with_margin = n.leaf && job.plan->seams == SeamMode::kOverlap;
  for (const SpillRecord &r : records) report.margin_points += r.flags != 0 ? 1 : 0;
  std::unique_ptr<draco::PointCloud> cloud = MakeTileCloud(records, with_margin, job.plan->colour);
  report.input_points = cloud->num_points();
  if (cloud->num_points() == 0) return draco::OkStatus();  // no content (children only)

  const std::string where = "tile " + std::to_string(node) + " (level " +
                            std::to_string(n.level) + ", " +
                            std::to_string(cloud->num_points()) + " points): ";
  GltfCompressOptions compress;
  // The height-field builder needs a surface to fit; a handful of points (an outlier's leaf, a
  // sparse subsample) goes to Draco's kd-tree coder (KHR_draco_mesh_compression) instead.
  const bool few_points = cloud->num_points() < kMinHeightFieldPoints;
  compress.method = few_points ? GltfPointCloudMethod::kKdTree : GltfPointCloudMethod::kHeightField;
  compress.stock.position_quantization_bits = 16;
  compress.heightfield.bits_per_point = job.plan->bits_per_point;
  compress.heightfield.sampling_scale = job.plan->sampling_scale;
  {
    const double tile_bytes = job.plan->bits_per_point * cloud->num_points() / 8.0;
    const double overhead = kGlbOverheadBytes + (job.plan->colour ? kGlbColourOverheadBytes : 0);
    compress.heightfield.target_bytes =
        static_cast<int64_t>(std::max(tile_bytes - overhead, tile_bytes / 2) + 0.5);
    if (compress.heightfield.target_bytes < 1) compress.heightfield.target_bytes = 1;
  }
  compress.heightfield.threads = 1;
  auto wrapped = WrapPointCloudAsGltf(*cloud);
  if (!wrapped.ok()) {
    return draco::Status(wrapped.status().code(), where + wrapped.status().error_msg_string());
  }
  GltfDocument document = std::move(wrapped).value();
  GltfPipelineReport pipeline;
  const draco::Status compressed = CompressGltfPointClouds(compress, &document, &pipeline);
  if (!compressed.ok()) {
    return draco::Status(compressed.code(), where + compressed.error_msg_string());
  }
  DRACO_ASSIGN_OR_RETURN(const std::vector<uint8_t> glb, EncodeGlb(document));
  const std::string path = job.tiles_dir + "/" + std::to_string(node) + ".glb";
  DRACO_RETURN_IF_ERROR(
      WriteBytesToFile(path, reinterpret_cast<const char *>(glb.data()), glb.size()));
  report.glb_bytes = glb.size();
  report.kd_tree = few_points;

  // Decode what was written: its points give the box and the measured error.
  DRACO_ASSIGN_OR_RETURN(const BufferViewBytes stream, StreamOf(document));
  report.stream_bytes = stream.size;
  DRACO_ASSIGN_OR_RETURN(const hf::PointList decoded,
                         DecodeStreamPositions(stream.data, stream.size));
  report.decoded_points = decoded.size();
  if (decoded.empty()) {
    return draco::Status(draco::Status::DRACO_ERROR, where + "decodes to no points");
  }
  result->has_content = true;
  for (int c = 0; c < 3; ++c) {
    result->min[c] = result->max[c] = decoded[0][c];
  }
  for (const hf::Vec3 &p : decoded) {
    for (int c = 0; c < 3; ++c) {
      result->min[c] = std::min(result->min[c], p[c]);
      result->max[c] = std::max(result->max[c], p[c]);
    }
  }
  hf::KdTree3 decoded_tree(decoded);
  if (n.leaf) {
    // Symmetric RMS point-to-point (D1) against what the tile coded.
    hf::PointList input;
    input.reserve(records.size());
    for (const SpillRecord &r : records) {
      if (!with_margin && r.flags != 0) continue;
      input.emplace_back(r.position[0], r.position[1], r.position[2]);
    }
    hf::KdTree3 input_tree(input);
    const double forward = SumNearestSq(input, decoded_tree) / static_cast<double>(input.size());
    const double backward =
        SumNearestSq(decoded, input_tree) / static_cast<double>(decoded.size());
    report.measured_error = std::sqrt(std::max(forward, backward));
  } else {
    // What a viewer loses by stopping here: the subtree's points against this content.
    std::vector<int> leaves;
    SubtreeLeaves(job.plan->nodes, node, &leaves);
    double sum = 0;
    uint64_t count = 0;
    for (int leaf : leaves) {
      DRACO_RETURN_IF_ERROR(job.store->ForEachChunk(
          leaf, kReadChunkPoints, [&](const SpillRecord *r, size_t k) {
            for (size_t i = 0; i < k; ++i) {
              if (r[i].flags != 0) continue;
              sum += decoded_tree
                         .Nearest(hf::Vec3(r[i].position[0], r[i].position[1], r[i].position[2]))
                         .sq_dist;
              ++count;
            }
          }));
    }
    report.measured_error = count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0;
  }
  return draco::OkStatus();
}

// Removes the work folder (unless it is kept for the next phase), and on failure everything
// this run wrote.
class OutputGuard {
 public:
  explicit OutputGuard(const std::string &out_dir) : out_dir_(out_dir) {}
  ~OutputGuard() {
    if (state_ == State::kKept) return;
    std::error_code ec;
    fs::remove_all(WorkDir(out_dir_), ec);
    if (state_ == State::kFailed) {
      fs::remove(out_dir_ + "/tileset.json.tmp", ec);
      fs::remove_all(TilesDir(out_dir_), ec);
    }
  }
  void Commit() { state_ = State::kCommitted; }
  void KeepForNextPhase() { state_ = State::kKept; }

 private:
  enum class State { kFailed, kKept, kCommitted };
  std::string out_dir_;
  State state_ = State::kFailed;
};

// Small JSON files of the phases, written to a temporary name (of this process: a retried job
// may run while the first is still alive) and renamed.
draco::Status WriteJsonAtomically(const nlohmann::json &json, const std::string &path) {
  const std::string tmp = path + ".tmp" + std::to_string(static_cast<long long>(getpid()));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    out << json.dump() << "\n";
    out.close();
    if (!out) {
      std::error_code ec;
      fs::remove(tmp, ec);
      return draco::Status(draco::Status::IO_ERROR, "cannot write '" + tmp + "' (disk full?)");
    }
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    return draco::Status(draco::Status::IO_ERROR, "cannot rename '" + tmp + "' to '" + path + "'");
  }
  return draco::OkStatus();
}

draco::StatusOr<nlohmann::json> ReadJson(const std::string &path, const std::string &what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return draco::Status(draco::Status::IO_ERROR, "cannot read " + what + " '" + path + "'");
  nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
  if (json.is_discarded() || !json.is_object()) {
    return draco::Status(draco::Status::IO_ERROR, what + " '" + path + "' is not valid JSON");
  }
  return json;
}

nlohmann::json PlanToJson(const TilePlan &plan) {
  const TilerReport &r = plan.report;
  nlohmann::json json;
  json["format"] = "hfdraco_tiles plan 1";
  json["bits_per_point"] = plan.bits_per_point;
  json["sampling_scale"] = plan.sampling_scale;
  json["seams"] = plan.seams == SeamMode::kOwn ? "own" : "overlap";
  json["colour"] = plan.colour;
  json["points"] = r.points;
  json["input"] = r.input_description;
  json["origin"] = {r.origin[0], r.origin[1], r.origin[2]};
  json["tile_points"] = r.tile_points;
  json["margin"] = r.margin;
  json["mean_spacing"] = r.mean_spacing;
  json["grid_level"] = r.grid_level;
  json["depth"] = r.depth;
  json["leaves"] = r.leaves;
  json["seconds_read"] = r.seconds_read;
  nlohmann::json nodes = nlohmann::json::array();
  for (const PlanNode &n : plan.nodes) {
    nodes.push_back({{"level", n.level}, {"leaf", n.leaf}, {"records", n.records},
                     {"children", n.children}});
  }
  json["nodes"] = std::move(nodes);
  return json;
}

draco::StatusOr<TilePlan> LoadPlan(const std::string &out_dir) {
  const std::string path = PlanPath(out_dir);
  DRACO_ASSIGN_OR_RETURN(const nlohmann::json json,
                         ReadJson(path, "the tiler's plan (is OUT_DIR split? hfdraco_tiles "
                                        "-phase split IN OUT_DIR)"));
  TilePlan plan;
  try {
    if (json.at("format").get<std::string>() != "hfdraco_tiles plan 1") {
      return draco::Status(draco::Status::IO_ERROR, "'" + path + "' is not a plan of this version");
    }
    plan.bits_per_point = json.at("bits_per_point").get<double>();
    plan.sampling_scale = json.at("sampling_scale").get<double>();
    plan.seams = json.at("seams").get<std::string>() == "own" ? SeamMode::kOwn : SeamMode::kOverlap;
    plan.colour = json.at("colour").get<bool>();
    TilerReport &r = plan.report;
    r.points = json.at("points").get<uint64_t>();
    r.input_description = json.at("input").get<std::string>();
    for (int c = 0; c < 3; ++c) r.origin[c] = json.at("origin").at(c).get<double>();
    r.tile_points = json.at("tile_points").get<uint64_t>();
    r.margin = json.at("margin").get<double>();
    r.mean_spacing = json.at("mean_spacing").get<double>();
    r.grid_level = json.at("grid_level").get<int>();
    r.depth = json.at("depth").get<int>();
    r.leaves = json.at("leaves").get<size_t>();
    r.seconds_read = json.at("seconds_read").get<double>();
    const nlohmann::json &nodes = json.at("nodes");
    for (const nlohmann::json &node : nodes) {
      PlanNode n;
      n.level = node.at("level").get<int>();
      n.leaf = node.at("leaf").get<bool>();
      n.records = node.at("records").get<uint64_t>();
      n.children = node.at("children").get<std::array<int, 8>>();
      plan.nodes.push_back(n);
    }
    // Children follow their parents (depth-first order), which the write relies on.
    for (size_t k = 0; k < plan.nodes.size(); ++k) {
      for (int child : plan.nodes[k].children) {
        if (child >= 0 && (child <= static_cast<int>(k) ||
                           child >= static_cast<int>(plan.nodes.size()))) {
          return draco::Status(draco::Status::IO_ERROR, "'" + path + "' has a bad octree");
        }
      }
    }
  } catch (const nlohmann::json::exception &error) {
    return draco::Status(draco::Status::IO_ERROR,
                         "'" + path + "' is not a plan: " + std::string(error.what()));
  }
  if (plan.nodes.empty()) return draco::Status(draco::Status::IO_ERROR, "'" + path + "' has no nodes");
  return plan;
}

nlohmann::json ResultToJson(const NodeResult &result) {
  const TileReport &t = result.report;
  nlohmann::json json;
  json["node"] = t.node;
  json["level"] = t.level;
  json["leaf"] = t.leaf;
  json["input_points"] = t.input_points;
  json["margin_points"] = t.margin_points;
  json["decoded_points"] = t.decoded_points;
  json["glb_bytes"] = t.glb_bytes;
  json["stream_bytes"] = t.stream_bytes;
  json["kd_tree"] = t.kd_tree;
  json["measured_error"] = t.measured_error;
  json["has_content"] = result.has_content;
  json["min"] = result.min;
  json["max"] = result.max;
  return json;
}

draco::StatusOr<NodeResult> LoadResult(const std::string &out_dir, int node) {
  const std::string path = ResultPath(out_dir, node);
  if (!fs::exists(path)) {
    return draco::Status(draco::Status::IO_ERROR, "tile " + std::to_string(node) +
                                                      " has no result (its encode did not "
                                                      "finish): '" + path + "' is missing");
  }
  DRACO_ASSIGN_OR_RETURN(const nlohmann::json json, ReadJson(path, "the tile result"));
  NodeResult result;
  try {
    TileReport &t = result.report;
    t.node = json.at("node").get<int>();
    t.level = json.at("level").get<int>();
    t.leaf = json.at("leaf").get<bool>();
    t.input_points = json.at("input_points").get<uint64_t>();
    t.margin_points = json.at("margin_points").get<uint64_t>();
    t.decoded_points = json.at("decoded_points").get<uint64_t>();
    t.glb_bytes = json.at("glb_bytes").get<uint64_t>();
    t.stream_bytes = json.at("stream_bytes").get<uint64_t>();
    t.kd_tree = json.at("kd_tree").get<bool>();
    t.measured_error = json.at("measured_error").get<double>();
    result.has_content = json.at("has_content").get<bool>();
    result.min = json.at("min").get<std::array<double, 3>>();
    result.max = json.at("max").get<std::array<double, 3>>();
  } catch (const nlohmann::json::exception &error) {
    return draco::Status(draco::Status::IO_ERROR,
                         "'" + path + "' is not a tile result: " + std::string(error.what()));
  }
  if (result.report.node != node) {
    return draco::Status(draco::Status::IO_ERROR, "'" + path + "' is another tile's result");
  }
  return result;
}

// Mean spacing of a surface sample from its grid counts: occupied area over points, at the
// finest level where an occupied cell holds 16 points or more on average.
double EstimateSpacing(const GridFrame &frame, const CellHistogram &histogram, uint64_t points) {
  const auto cells = histogram.Sorted();
  for (int drop = 0; drop <= histogram.level(); ++drop) {
    size_t occupied = 0;
    uint64_t last = ~0ull;
    for (const auto &cell : cells) {
      const uint64_t code = cell.first >> (3 * drop);
      if (code != last) ++occupied;
      last = code;
    }
    const double side = frame.side / std::ldexp(1.0, histogram.level() - drop);
    if (static_cast<double>(points) / static_cast<double>(occupied) >= 16 ||
        drop == histogram.level()) {
      return std::sqrt(static_cast<double>(occupied) * side * side / static_cast<double>(points));
    }
  }
  return frame.side;
}

}  // namespace

uint64_t TilerReservedBytes(int memory_mb) {
  // Code, libraries and the read chunk (32 MiB), the spill buffers and the histogram
  // (1/16 of the budget each).
  const uint64_t budget = static_cast<uint64_t>(std::max(memory_mb, 0)) * kMiB;
  return 32 * kMiB + budget / 8;
}

uint64_t MaxTilePoints(int memory_mb, int threads) {
  const uint64_t budget = static_cast<uint64_t>(std::max(memory_mb, 0)) * kMiB;
  const uint64_t reserved = TilerReservedBytes(memory_mb);
  if (budget <= reserved) return 0;
  const double per_job = static_cast<double>(budget - reserved) / std::max(threads, 1);
  return static_cast<uint64_t>(per_job / (kEncoderBytesPerPoint * kMarginAllowance));
}

namespace {

// Passes 1-3 (RunTilerSplit): the spill files in OUT_DIR/.work and the plan. `guard` is made
// once the output folder is claimed (an earlier tileset.json removed).
draco::StatusOr<TilePlan> SplitInput(const TilerOptions &options,
                                     std::chrono::steady_clock::time_point start,
                                     std::unique_ptr<OutputGuard> *guard) {
  auto log = [&options](const std::string &line) {
    if (options.log) options.log(line);
  };
  if (!(options.bits_per_point > 0) || !std::isfinite(options.bits_per_point)) {
    return Invalid("-bpp must be a positive number");
  }
  if (options.threads < 1) return Invalid("-threads must be at least 1");
  if (options.memory_mb < 1) return Invalid("-memory_mb must be at least 1");
  if (!std::isfinite(options.margin)) return Invalid("-margin must be a number");
  if (!(options.sampling_scale >= 0) || !std::isfinite(options.sampling_scale)) {
    return Invalid("-scale must be a positive number or auto");
  }
  const uint64_t max_tile_points = MaxTilePoints(options.memory_mb, options.threads);
  constexpr uint64_t kMinTilePoints = 1000;
  const std::string budget_text = "-memory_mb " + std::to_string(options.memory_mb) +
                                  " with -threads " + std::to_string(options.threads);
  if (max_tile_points < kMinTilePoints) {
    const uint64_t need_mb =
        (TilerReservedBytes(options.memory_mb) +
         static_cast<uint64_t>(options.threads * kMinTilePoints * kEncoderBytesPerPoint *
                               kMarginAllowance)) / kMiB + 40;
    return Invalid("memory budget too small: " + budget_text + " leaves room for tiles of " +
                   std::to_string(max_tile_points) + " points (at least " +
                   std::to_string(kMinTilePoints) + " needed; a tile encode needs about " +
                   std::to_string(kEncoderBytesPerPoint) + " bytes per point); use -memory_mb " +
                   std::to_string(need_mb) + " or more");
  }
  uint64_t tile_points = options.tile_points;
  if (tile_points == 0) {
    tile_points = std::min(kDefaultTilePoints, max_tile_points);
  } else if (tile_points > max_tile_points) {
    return Invalid("memory budget too small: -tile_points " + std::to_string(tile_points) +
                   " needs about " +
                   std::to_string((TilerReservedBytes(options.memory_mb) +
                                   static_cast<uint64_t>(options.threads * tile_points *
                                                         kEncoderBytesPerPoint *
                                                         kMarginAllowance)) / kMiB + 1) +
                   " MiB with -threads " + std::to_string(options.threads) +
                   " (about " + std::to_string(kEncoderBytesPerPoint) +
                   " bytes per point per concurrent tile); " + budget_text +
                   " allows at most -tile_points " + std::to_string(max_tile_points));
  } else if (tile_points < 16) {
    return Invalid("-tile_points must be at least 16");
  }

  // Output folder: no tileset.json from an earlier run may outlive a failure of this one.
  std::error_code ec;
  fs::create_directories(options.output_dir, ec);
  if (!fs::is_directory(options.output_dir)) {
    return draco::Status(draco::Status::IO_ERROR,
                         "cannot create the output folder '" + options.output_dir + "'");
  }
  const std::string tileset_path = options.output_dir + "/tileset.json";
  fs::remove(tileset_path, ec);
  *guard = std::make_unique<OutputGuard>(options.output_dir);
  const std::string tiles_dir = TilesDir(options.output_dir);
  fs::remove_all(tiles_dir, ec);
  fs::create_directories(tiles_dir, ec);
  if (!fs::is_directory(tiles_dir)) {
    return draco::Status(draco::Status::IO_ERROR, "cannot create '" + tiles_dir + "'");
  }

  TilerReport report;
  report.tile_points = tile_points;
  DRACO_ASSIGN_OR_RETURN(std::unique_ptr<PointStream> stream, OpenPointStream(options.input));
  report.input_description = stream->description();
  for (int c = 0; c < 3; ++c) report.origin[c] = stream->origin()[c];
  log("input: " + stream->description());

  // Pass 1: bounds.
  std::vector<StreamPoint> chunk;
  double lo[3] = {HUGE_VAL, HUGE_VAL, HUGE_VAL}, hi[3] = {-HUGE_VAL, -HUGE_VAL, -HUGE_VAL};
  uint64_t points = 0;
  for (;;) {
    DRACO_RETURN_IF_ERROR(stream->Read(kReadChunkPoints, &chunk));
    if (chunk.empty()) break;
    for (const StreamPoint &p : chunk) {
      for (int c = 0; c < 3; ++c) {
        lo[c] = std::min(lo[c], p.position[c]);
        hi[c] = std::max(hi[c], p.position[c]);
      }
    }
    points += chunk.size();
  }
  if (points == 0) return Invalid("the input '" + options.input + "' has no points");
  report.points = points;

  // Pass 2: counts on the grid, octree.
  const uint64_t budget = static_cast<uint64_t>(options.memory_mb) * kMiB;
  const GridFrame frame = MakeGridFrame(lo, hi, kFinestGridLevel);
  CellHistogram histogram(frame, static_cast<size_t>(budget / 16 / 64));
  DRACO_RETURN_IF_ERROR(stream->Rewind());
  for (;;) {
    DRACO_RETURN_IF_ERROR(stream->Read(kReadChunkPoints, &chunk));
    if (chunk.empty()) break;
    for (const StreamPoint &p : chunk) histogram.Add(p.position);
  }
  OctreeSplitOptions split;
  split.tile_points = tile_points;
  split.internal_points = std::max<uint64_t>(tile_points / 4, 1);
  DRACO_ASSIGN_OR_RETURN(Octree tree, Octree::Build(frame, histogram, split));
  report.grid_level = histogram.level();
  report.depth = tree.depth();
  report.leaves = tree.leaf_count();
  report.mean_spacing = EstimateSpacing(frame, histogram, points);
  report.margin = options.margin >= 0 ? options.margin : 3 * report.mean_spacing;
  {
    std::ostringstream line;
    line << points << " points, octree of " << tree.nodes().size() << " nodes (" << report.leaves
         << " leaves, " << report.depth << " levels) at most " << tile_points
         << " points per leaf; mean spacing " << report.mean_spacing << ", margin "
         << report.margin;
    log(line.str());
  }

  // Pass 3: spill files.
  DRACO_ASSIGN_OR_RETURN(TileStore store, TileStore::Create(WorkDir(options.output_dir),
                                                            tree.nodes().size(), budget / 16));
  DRACO_RETURN_IF_ERROR(stream->Rewind());
  {
    std::vector<int> path, near;
    uint64_t index = 0;
    for (;;) {
      DRACO_RETURN_IF_ERROR(stream->Read(kReadChunkPoints, &chunk));
      if (chunk.empty()) break;
      for (const StreamPoint &p : chunk) {
        SpillRecord record;
        for (int c = 0; c < 3; ++c) record.position[c] = static_cast<float>(p.position[c]);
        for (int c = 0; c < 3; ++c) record.rgb[c] = p.rgb[c];
        record.flags = 0;
        const int leaf = tree.FindLeaf(p.position, &path);
        if (leaf < 0) {
          return draco::Status(draco::Status::IO_ERROR,
                               "the input '" + options.input + "' changed while it was read");
        }
        const double u = IndexHash(index);
        for (int node : path) {
          if (u < tree.nodes()[node].sample_fraction) {
            DRACO_RETURN_IF_ERROR(store.Append(node, record));
          }
        }
        DRACO_RETURN_IF_ERROR(store.Append(leaf, record));
        tree.LeavesNear(p.position, report.margin, leaf, &near);
        record.flags = kSpillMargin;
        for (int other : near) DRACO_RETURN_IF_ERROR(store.Append(other, record));
        ++index;
      }
    }
    if (index != points) {
      return draco::Status(draco::Status::IO_ERROR,
                           "the input '" + options.input + "' changed while it was read");
    }
  }
  DRACO_RETURN_IF_ERROR(store.Flush());
  TilePlan plan;
  plan.bits_per_point = options.bits_per_point;
  plan.sampling_scale = options.sampling_scale;
  plan.seams = options.seams;
  plan.colour = stream->has_color();
  stream.reset();
  for (size_t k = 0; k < tree.nodes().size(); ++k) {
    const OctreeNode &n = tree.nodes()[k];
    PlanNode node;
    node.level = n.level;
    node.leaf = n.leaf;
    node.children = n.children;
    node.records = store.records(k);
    plan.nodes.push_back(node);
  }
  report.seconds_read = Seconds(start);
  plan.report = report;
  return plan;
}


// The write (RunTilerWrite): boxes and errors from the node results, tileset.json.
draco::StatusOr<TilerReport> WriteTileset(const TilePlan &plan, std::vector<NodeResult> *results,
                                          const std::string &out_dir) {
  TilerReport report = plan.report;
  const size_t nodes = plan.nodes.size();
  // Boxes and errors, children before parents (children have larger indices).
  TilesetDescription tileset;
  tileset.tiles.resize(nodes);
  std::vector<bool> has_box(nodes, false);
  for (size_t k = nodes; k-- > 0;) {
    const PlanNode &n = plan.nodes[k];
    const NodeResult &r = (*results)[k];
    TilesetTile &tile = tileset.tiles[k];
    double error = r.report.measured_error;
    if (r.has_content) {
      tile.min = r.min;
      tile.max = r.max;
      has_box[k] = true;
      tile.content_uri = "tiles/" + std::to_string(k) + ".glb";
    }
    for (int child : n.children) {
      if (child < 0 || !has_box[child]) continue;
      tile.children.push_back(child);
      const TilesetTile &c = tileset.tiles[child];
      for (int a = 0; a < 3; ++a) {
        tile.min[a] = has_box[k] ? std::min(tile.min[a], c.min[a]) : c.min[a];
        tile.max[a] = has_box[k] ? std::max(tile.max[a], c.max[a]) : c.max[a];
      }
      has_box[k] = true;
      error = std::max(error, c.geometric_error);
    }
    tile.geometric_error = error;
    (*results)[k].report.geometric_error = error;
  }
  for (int c = 0; c < 3; ++c) tileset.origin[c] = report.origin[c];
  for (const NodeResult &r : *results) {
    report.tiles.push_back(r.report);
    report.total_glb_bytes += r.report.glb_bytes;
    if (r.report.leaf) report.leaf_glb_bytes += r.report.glb_bytes;
  }
  if (!has_box[0]) return draco::Status(draco::Status::DRACO_ERROR, "no tile has points");
  DRACO_RETURN_IF_ERROR(WriteTilesetAtomically(tileset, out_dir + "/tileset.json"));
  return report;
}

std::string TileLogLine(size_t finished, size_t nodes, int node, const TileReport &t) {
  std::ostringstream line;
  line << "tile " << finished << "/" << nodes << ": node " << node << " level " << t.level
       << (t.leaf ? " leaf, " : " internal, ") << t.input_points << " points -> " << t.glb_bytes
       << " bytes, error " << t.measured_error;
  if (t.kd_tree) line << " (kd-tree: too few points for a height field)";
  return line.str();
}

}  // namespace

draco::StatusOr<TilerReport> RunTiler(const TilerOptions &options) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<OutputGuard> guard;
  DRACO_ASSIGN_OR_RETURN(const TilePlan plan, SplitInput(options, start, &guard));

  // Encode: one job per node with points.
  const auto encode_start = std::chrono::steady_clock::now();
  const size_t nodes = plan.nodes.size();
  std::vector<NodeResult> results(nodes);
  std::vector<draco::Status> statuses(nodes, draco::OkStatus());
  const SpillReader store(options.output_dir, plan);
  Job job;
  job.plan = &plan;
  job.store = &store;
  job.tiles_dir = TilesDir(options.output_dir);
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::atomic<size_t> done{0};
  std::mutex log_mutex;
  auto worker = [&]() {
    for (;;) {
      const size_t node = next.fetch_add(1);
      if (node >= nodes || failed.load()) return;
      statuses[node] = RunTileJob(job, static_cast<int>(node), &results[node]);
      if (!statuses[node].ok()) failed.store(true);
      const size_t finished = done.fetch_add(1) + 1;
      if (options.log) {
        std::lock_guard<std::mutex> lock(log_mutex);
        options.log(TileLogLine(finished, nodes, static_cast<int>(node), results[node].report));
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < std::min<int>(options.threads, static_cast<int>(nodes)); ++t) {
    pool.emplace_back(worker);
  }
  worker();
  for (std::thread &t : pool) t.join();
  for (const draco::Status &status : statuses) DRACO_RETURN_IF_ERROR(status);
  const double seconds_encode = Seconds(encode_start);
  std::error_code ec;
  fs::remove_all(WorkDir(options.output_dir), ec);  // the spill files, before the write

  DRACO_ASSIGN_OR_RETURN(TilerReport report, WriteTileset(plan, &results, options.output_dir));
  guard->Commit();
  report.seconds_encode = seconds_encode;
  report.seconds_total = Seconds(start);
  return report;
}

draco::StatusOr<TilerReport> RunTilerSplit(const TilerOptions &options) {
  const auto start = std::chrono::steady_clock::now();
  std::unique_ptr<OutputGuard> guard;
  DRACO_ASSIGN_OR_RETURN(const TilePlan plan, SplitInput(options, start, &guard));
  DRACO_RETURN_IF_ERROR(WriteJsonAtomically(PlanToJson(plan), PlanPath(options.output_dir)));
  guard->KeepForNextPhase();
  TilerReport report = plan.report;
  report.seconds_total = Seconds(start);
  return report;
}

draco::StatusOr<int> TilerPlanNodes(const std::string &output_dir) {
  DRACO_ASSIGN_OR_RETURN(const TilePlan plan, LoadPlan(output_dir));
  return static_cast<int>(plan.nodes.size());
}

draco::StatusOr<TileReport> RunTilerEncode(const std::string &output_dir, int node) {
  DRACO_ASSIGN_OR_RETURN(const TilePlan plan, LoadPlan(output_dir));
  if (node < 0 || node >= static_cast<int>(plan.nodes.size())) {
    return Invalid("-node must be from 0 to " + std::to_string(plan.nodes.size() - 1) + ", got " +
                   std::to_string(node));
  }
  const SpillReader store(output_dir, plan);
  Job job;
  job.plan = &plan;
  job.store = &store;
  job.tiles_dir = TilesDir(output_dir);
  NodeResult result;
  DRACO_RETURN_IF_ERROR(RunTileJob(job, node, &result));
  DRACO_RETURN_IF_ERROR(WriteJsonAtomically(ResultToJson(result), ResultPath(output_dir, node)));
  return result.report;
}

draco::StatusOr<TilerReport> RunTilerWrite(const std::string &output_dir) {
  const auto start = std::chrono::steady_clock::now();
  // A missing or damaged plan leaves the folder as it is (it may not be a tiler's output).
  DRACO_ASSIGN_OR_RETURN(const TilePlan plan, LoadPlan(output_dir));
  OutputGuard guard(output_dir);
  std::vector<NodeResult> results;
  for (size_t k = 0; k < plan.nodes.size(); ++k) {
    DRACO_ASSIGN_OR_RETURN(NodeResult result, LoadResult(output_dir, static_cast<int>(k)));
    results.push_back(std::move(result));
  }
  std::error_code ec;
  fs::remove_all(WorkDir(output_dir), ec);
  DRACO_ASSIGN_OR_RETURN(TilerReport report, WriteTileset(plan, &results, output_dir));
  guard.Commit();
  report.seconds_total = Seconds(start);
  return report;
}

void AbandonTilerRun(const std::string &output_dir) {
  std::error_code ec;
  fs::remove_all(WorkDir(output_dir), ec);
  fs::remove_all(TilesDir(output_dir), ec);
  fs::remove(output_dir + "/tileset.json.tmp", ec);
  fs::remove(output_dir + "/tileset.json", ec);
}

draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeTilesetLeaves(
    const std::string &tileset_path) {
  std::ifstream in(tileset_path);
  if (!in) return draco::Status(draco::Status::IO_ERROR, "cannot read '" + tileset_path + "'");
  nlohmann::json json = nlohmann::json::parse(in, nullptr, false);
  if (json.is_discarded() || !json.contains("root")) {
    return draco::Status(draco::Status::IO_ERROR, "'" + tileset_path + "' is not a tileset");
  }
  const std::string base = fs::path(tileset_path).parent_path().string();
  std::vector<std::string> uris;
  std::vector<const nlohmann::json *> stack = {&json["root"]};
  while (!stack.empty()) {
    const nlohmann::json *tile = stack.back();
    stack.pop_back();
    const bool leaf = !tile->contains("children") || (*tile)["children"].empty();
    if (leaf && tile->contains("content")) {
      uris.push_back((*tile)["content"]["uri"].get<std::string>());
    }
    if (!leaf) {
      const auto &children = (*tile)["children"];
      for (size_t i = children.size(); i-- > 0;) stack.push_back(&children[i]);
    }
  }
  std::vector<float> positions;
  std::vector<uint8_t> colours;
  for (const std::string &uri : uris) {
    const std::string path = base.empty() ? uri : base + "/" + uri;
    DRACO_ASSIGN_OR_RETURN(const GltfDocument document, LoadGltfFile(path));
    DRACO_ASSIGN_OR_RETURN(const BufferViewBytes stream, StreamOf(document));
    DRACO_ASSIGN_OR_RETURN(const hf::PointList points,
                           DecodeStreamPositions(stream.data, stream.size, &colours));
    for (const hf::Vec3 &p : points) {
      for (int c = 0; c < 3; ++c) positions.push_back(static_cast<float>(p[c]));
    }
  }
  auto pc = std::make_unique<draco::PointCloud>();
  const size_t n = positions.size() / 3;
  pc->set_num_points(static_cast<uint32_t>(n));
  draco::GeometryAttribute position;
  position.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
  draco::PointAttribute *attribute = pc->attribute(pc->AddAttribute(position, true, n));
  for (size_t i = 0; i < n; ++i) {
    attribute->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)),
                                 &positions[3 * i]);
  }
  if (!colours.empty() && colours.size() == positions.size()) {
    draco::GeometryAttribute rgb;
    rgb.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, true, 3, 0);
    draco::PointAttribute *c = pc->attribute(pc->AddAttribute(rgb, true, n));
    for (size_t i = 0; i < n; ++i) {
      c->SetAttributeValue(draco::AttributeValueIndex(static_cast<uint32_t>(i)), &colours[3 * i]);
    }
  }
  return pc;
}

}  // namespace hfdraco

// The tiler (hfdraco_tiles): a point cloud larger than memory into a 3D Tiles 1.1 tileset of
// height-field-coded glTF point clouds, within a memory budget (docs/tiles.md).
//
//   pass 1  stream the input: bounds, count, NaN check;
//   pass 2  stream it again: point counts on a fine grid -> octree of leaves of at most
//           tile_points points (octree_split.h);
//   pass 3  stream it again: each point to its leaf's spill file, to the spill files of the
//           leaves whose box grown by the margin holds it (flagged), and, by a hash of its
//           index, to the internal nodes that keep it as coarser content (tile_store.h);
//   encode  every node is an independent job on a pool of threads: spill file -> point cloud ->
//           height-field glTF (.glb) -> decoded back to measure its error and bounds;
//   write   tileset.json (tileset_writer.h), atomically, last.
#ifndef DRACO_EXT_TILES_TILER_H_
#define DRACO_EXT_TILES_TILER_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "draco/core/status.h"
#include "draco/core/status_or.h"
#include "draco/point_cloud/point_cloud.h"

namespace hfdraco {

// Peak memory of a tile encode per point (the height-field encoder's working set, ~460-500
// bytes per point on dragon), the figure the budget is divided by.
constexpr uint64_t kEncoderBytesPerPoint = 500;
constexpr uint64_t kDefaultTilePoints = 200000;

enum class SeamMode {
  // A leaf codes its own points and its margin points: each tile's surface runs past its
  // border, so the seams are as good as inside one file, and the tiles overlap by the margin.
  kOverlap,
  kOwn,  // a leaf codes its own points only (the union of the leaves partitions the input)
};

struct TilerOptions {
  std::string input;
  std::string output_dir;
  // Bits per coded point of each tile, counting its whole .glb (the glTF JSON, ~800 bytes a
  // tile, is taken off the height-field stream's budget while that leaves it half or more).
  double bits_per_point = 2.0;
  // Height-field grid density (HeightFieldEncoderOptions::sampling_scale; 0: chosen by rate).
  double sampling_scale = 0;
  int memory_mb = 2048;
  uint64_t tile_points = 0;  // 0: kDefaultTilePoints, lowered to what the budget allows
  double margin = -1;        // < 0: 3 x the mean point spacing (estimated from the grid counts)
  SeamMode seams = SeamMode::kOverlap;
  int threads = 1;           // concurrent tile jobs (each encode single-threaded)
  std::function<void(const std::string &)> log;  // progress lines; may be empty
};

// The memory the budget keeps for everything but the tile encodes (buffers, histogram, code).
uint64_t TilerReservedBytes(int memory_mb);
// The largest -tile_points the budget allows with `threads` concurrent jobs (0: none).
uint64_t MaxTilePoints(int memory_mb, int threads);

struct TileReport {
  int node = 0;
  int level = 0;
  bool leaf = true;
  uint64_t input_points = 0;   // coded (own, plus margin with kOverlap)
  uint64_t margin_points = 0;  // in the leaf's spill file
  uint64_t decoded_points = 0;
  uint64_t glb_bytes = 0;
  uint64_t stream_bytes = 0;
  bool kd_tree = false;  // too few points for the height field: Draco's kd-tree coder
  double geometric_error = 0;  // as written in tileset.json
  double measured_error = 0;   // leaves: symmetric RMS D1 of the tile; internal: RMS distance
                               // of the subtree's points to the decoded content
};

struct TilerReport {
  uint64_t points = 0;
  std::string input_description;
  double origin[3] = {0, 0, 0};
  uint64_t tile_points = 0;
  double margin = 0;
  double mean_spacing = 0;
  int grid_level = 0;
  int depth = 0;
  size_t leaves = 0;
  std::vector<TileReport> tiles;  // by node index (root first)
  uint64_t total_glb_bytes = 0;
  uint64_t leaf_glb_bytes = 0;
  double seconds_read = 0, seconds_encode = 0, seconds_total = 0;
};

// Runs the whole job. On any error: a message, no tileset.json (a previous one in the folder
// is removed first), no .work folder, no tiles folder.
// It is RunTilerSplit, RunTilerEncode for every node (on `threads` threads), RunTilerWrite,
// with the plan and the node results held in memory instead of files: the same bytes.
draco::StatusOr<TilerReport> RunTiler(const TilerOptions &options);

// The phases of RunTiler, callable separately (hfdraco_tiles -phase; the Dask runner
// python/hfdraco/tiles.py runs the encodes on other processes or machines that share OUT_DIR).
//
// Split: passes 1-3. Leaves OUT_DIR/.work with the spill files and plan.json (the octree, the
// origin, the options the encodes need), and an empty OUT_DIR/tiles; removes an earlier
// tileset.json. The report has no tiles yet. On failure nothing of the run is left.
draco::StatusOr<TilerReport> RunTilerSplit(const TilerOptions &options);
// The number of octree nodes (= encode jobs, 0 .. n-1) of a split OUT_DIR.
draco::StatusOr<int> TilerPlanNodes(const std::string &output_dir);
// Encode: one node's job, OUT_DIR/tiles/<node>.glb and OUT_DIR/.work/result_<node>.json (its
// report, box and error; written last, by a rename). Deterministic, so it may be run again
// (a retried job writes the same bytes). On failure the run is not cleaned up: the caller
// calls AbandonTilerRun.
draco::StatusOr<TileReport> RunTilerEncode(const std::string &output_dir, int node);
// Write: tileset.json from the plan and every node's result, atomically; removes .work.
// On failure (a node without a result, ...): no tileset.json, no tiles, no .work.
draco::StatusOr<TilerReport> RunTilerWrite(const std::string &output_dir);
// Removes what a failed split/encode/write sequence left: .work, tiles, tileset.json(.tmp).
void AbandonTilerRun(const std::string &output_dir);

// The points of the leaves of a tileset written by RunTiler, in the tiles' local z-up frame
// (the input's re-centred frame), leaves in tileset order: what a viewer shows at full detail;
// with their colours (COLOR, uint8 RGB) when every leaf has some.
// Holds them all in memory (for measuring and tests).
draco::StatusOr<std::unique_ptr<draco::PointCloud>> DecodeTilesetLeaves(
    const std::string &tileset_path);

}  // namespace hfdraco

#endif  // DRACO_EXT_TILES_TILER_H_

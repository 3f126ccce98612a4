// Spill files of the tiler: one binary file of fixed 16-byte records per octree node in
// OUT_DIR/.work, appended to through per-node buffers whose total size is bounded.
#ifndef DRACO_EXT_TILES_TILE_STORE_H_
#define DRACO_EXT_TILES_TILE_STORE_H_

#include <cstddef>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "draco/core/status.h"
#include "draco/core/status_or.h"

namespace hfdraco {

// A point in a spill file: position relative to the input's origin (float32, as the tiles are
// coded), RGB, flags.
struct SpillRecord {
  float position[3];
  uint8_t rgb[3];
  uint8_t flags;  // kSpillMargin: a neighbour's point, inside this leaf's margin
};
static_assert(sizeof(SpillRecord) == 16, "spill records are 16 bytes");
constexpr uint8_t kSpillMargin = 1;

// The spill file of `node` in `directory` ("node_<N>.bin").
std::string SpillFilePath(const std::string &directory, size_t node);
// The first `records` records of the spill file at `path`, in chunks of at most `max_records`
// (an error if the file is shorter); for any process that knows the counts (the plan's).
draco::Status ReadSpillFile(const std::string &path, uint64_t records, size_t max_records,
                            const std::function<void(const SpillRecord *, size_t)> &visit);
draco::StatusOr<std::vector<SpillRecord>> LoadSpillFile(const std::string &path,
                                                        uint64_t records);

class TileStore {
 public:
  // `directory` is created (it must not hold spill files already); `buffer_bytes` bounds the
  // memory of all buffers together.
  static draco::StatusOr<TileStore> Create(const std::string &directory, size_t nodes,
                                           size_t buffer_bytes);
  TileStore() = default;
  TileStore(TileStore &&) = default;
  TileStore &operator=(TileStore &&) = default;
  ~TileStore();

  draco::Status Append(size_t node, const SpillRecord &record);
  // Writes every buffer out; needed before Load.
  draco::Status Flush();
  // Every record of `node`.
  draco::StatusOr<std::vector<SpillRecord>> Load(size_t node) const;
  // Records of `node` in chunks of at most `max_records`, for streaming.
  draco::Status ForEachChunk(size_t node, size_t max_records,
                             const std::function<void(const SpillRecord *, size_t)> &visit) const;
  uint64_t records(size_t node) const { return counts_[node]; }
  // Deletes the spill files and the directory.
  void Remove();

 private:
  std::string PathOf(size_t node) const;
  draco::Status FlushNode(size_t node);
  std::string directory_;
  size_t per_node_ = 0;  // records buffered per node before a write
  std::vector<std::vector<SpillRecord>> buffers_;
  std::vector<uint64_t> counts_;
  std::vector<uint64_t> written_;
  bool removed_ = false;
};

}  // namespace hfdraco

#endif  // DRACO_EXT_TILES_TILE_STORE_H_

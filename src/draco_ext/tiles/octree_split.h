// Tiling by point count: a histogram of the points over a fine grid of the bounding cube
// (sparse, coarsened when it outgrows its memory share), and the octree built from it whose
// leaves hold at most `tile_points` points each (a cell of the finest grid is never split).
#ifndef DRACO_EXT_TILES_OCTREE_SPLIT_H_
#define DRACO_EXT_TILES_OCTREE_SPLIT_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "draco/core/status_or.h"

namespace hfdraco {

// The bounding cube and its grid of 2^level cells per axis.
struct GridFrame {
  double min[3] = {0, 0, 0};
  double side = 1;
  int level = 16;
  // Cell code (Morton order, x in the lowest bit) of `p` at `level` (<= this->level).
  uint64_t Code(const double p[3], int at_level) const;
};

// Cubic bounding frame of the box [lo, hi], slightly enlarged so that hi is inside.
GridFrame MakeGridFrame(const double lo[3], const double hi[3], int level);

// Point counts per cell, coarsened a level at a time while more than `max_cells` are occupied.
class CellHistogram {
 public:
  CellHistogram(const GridFrame &frame, size_t max_cells);
  void Add(const double p[3]);
  int level() const { return level_; }
  size_t occupied_cells() const { return counts_.size(); }
  // (code, count) sorted by code.
  std::vector<std::pair<uint64_t, uint64_t>> Sorted() const;

 private:
  void Coarsen();
  GridFrame frame_;
  size_t max_cells_;
  int level_;
  std::unordered_map<uint64_t, uint64_t> counts_;
};

struct OctreeNode {
  int level = 0;              // 0 = root (the whole cube)
  uint64_t code = 0;          // cell code at `level`
  std::array<double, 3> min{}, max{};  // the cell
  uint64_t count = 0;         // points in the subtree
  int parent = -1;
  std::array<int, 8> children{{-1, -1, -1, -1, -1, -1, -1, -1}};
  bool leaf = true;
  // Internal nodes: the share of the subtree's points kept as the node's own (coarser)
  // content; 1 for leaves.
  double sample_fraction = 1;
};

struct OctreeSplitOptions {
  uint64_t tile_points = 200000;
  // Internal nodes keep about this many points of their subtree.
  uint64_t internal_points = 50000;
};

class Octree {
 public:
  // Nodes in depth-first order (root first), children in Morton order. An error if a cell of
  // the histogram's finest level holds more than 2 x tile_points points (many coincident
  // points), since no split can bound that tile.
  static draco::StatusOr<Octree> Build(const GridFrame &frame, const CellHistogram &histogram,
                                       const OctreeSplitOptions &options);

  const std::vector<OctreeNode> &nodes() const { return nodes_; }
  const GridFrame &frame() const { return frame_; }
  int depth() const;
  size_t leaf_count() const;

  // The leaf whose cell holds `p`, and the path of internal nodes above it (root first).
  int FindLeaf(const double p[3], std::vector<int> *path) const;
  // Leaves other than `own` whose cell, grown by `margin`, contains `p`.
  void LeavesNear(const double p[3], double margin, int own, std::vector<int> *out) const;

 private:
  int BuildNode(const std::vector<std::pair<uint64_t, uint64_t>> &cells, size_t begin, size_t end,
                int level, uint64_t code, int parent, const OctreeSplitOptions &options,
                draco::Status *status);
  GridFrame frame_;
  int cell_level_ = 0;  // the histogram's level: cells are not split further
  std::vector<OctreeNode> nodes_;
};

}  // namespace hfdraco

#endif  // DRACO_EXT_TILES_OCTREE_SPLIT_H_

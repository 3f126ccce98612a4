#include "draco_ext/tiles/octree_split.h"

#include <algorithm>
#include <cmath>
#include <string>

namespace hfdraco {
namespace {

uint64_t Spread3(uint64_t v) {
  // Bit j of v goes to bit 3j (21 bits in).
  v &= 0x1fffff;
  v = (v | (v << 32)) & 0x1f00000000ffffull;
  v = (v | (v << 16)) & 0x1f0000ff0000ffull;
  v = (v | (v << 8)) & 0x100f00f00f00f00full;
  v = (v | (v << 4)) & 0x10c30c30c30c30c3ull;
  v = (v | (v << 2)) & 0x1249249249249249ull;
  return v;
}

uint64_t Compact3(uint64_t v) {
  v &= 0x1249249249249249ull;
  v = (v ^ (v >> 2)) & 0x10c30c30c30c30c3ull;
  v = (v ^ (v >> 4)) & 0x100f00f00f00f00full;
  v = (v ^ (v >> 8)) & 0x1f0000ff0000ffull;
  v = (v ^ (v >> 16)) & 0x1f00000000ffffull;
  v = (v ^ (v >> 32)) & 0x1fffff;
  return v;
}

}  // namespace

uint64_t GridFrame::Code(const double p[3], int at_level) const {
  const double cells = std::ldexp(1.0, at_level);
  uint64_t code = 0;
  for (int c = 0; c < 3; ++c) {
    double t = std::floor((p[c] - min[c]) / side * cells);
    if (!(t >= 0)) t = 0;
    if (t > cells - 1) t = cells - 1;
    code |= Spread3(static_cast<uint64_t>(t)) << c;
  }
  return code;
}

GridFrame MakeGridFrame(const double lo[3], const double hi[3], int level) {
  GridFrame frame;
  double side = 0;
  for (int c = 0; c < 3; ++c) side = std::max(side, hi[c] - lo[c]);
  if (!(side > 0)) side = 1;
  side *= 1.0 + 1e-9;
  side += 1e-9;
  for (int c = 0; c < 3; ++c) frame.min[c] = lo[c];
  frame.side = side;
  frame.level = level;
  return frame;
}

CellHistogram::CellHistogram(const GridFrame &frame, size_t max_cells)
    : frame_(frame), max_cells_(std::max<size_t>(max_cells, 64)), level_(frame.level) {}

void CellHistogram::Add(const double p[3]) {
  ++counts_[frame_.Code(p, level_)];
  if (counts_.size() > max_cells_) Coarsen();
}

void CellHistogram::Coarsen() {
  while (counts_.size() > max_cells_ / 2 && level_ > 1) {
    std::unordered_map<uint64_t, uint64_t> coarse;
    coarse.reserve(counts_.size() / 4 + 1);
    for (const auto &[code, count] : counts_) coarse[code >> 3] += count;
    counts_.swap(coarse);
    --level_;
  }
}

std::vector<std::pair<uint64_t, uint64_t>> CellHistogram::Sorted() const {
  std::vector<std::pair<uint64_t, uint64_t>> cells(counts_.begin(), counts_.end());
  std::sort(cells.begin(), cells.end());
  return cells;
}

draco::StatusOr<Octree> Octree::Build(const GridFrame &frame, const CellHistogram &histogram,
                                      const OctreeSplitOptions &options) {
  Octree tree;
  tree.frame_ = frame;
  tree.cell_level_ = histogram.level();
  const auto cells = histogram.Sorted();
  if (cells.empty()) {
    return draco::Status(draco::Status::INVALID_PARAMETER, "no points to tile");
  }
  draco::Status status = draco::OkStatus();
  tree.BuildNode(cells, 0, cells.size(), 0, 0, -1, options, &status);
  DRACO_RETURN_IF_ERROR(status);
  return tree;
}

int Octree::BuildNode(const std::vector<std::pair<uint64_t, uint64_t>> &cells, size_t begin,
                      size_t end, int level, uint64_t code, int parent,
                      const OctreeSplitOptions &options, draco::Status *status) {
  const int index = static_cast<int>(nodes_.size());
  nodes_.emplace_back();
  {
    OctreeNode &node = nodes_.back();
    node.level = level;
    node.code = code;
    node.parent = parent;
    const double size = frame_.side / std::ldexp(1.0, level);
    for (int c = 0; c < 3; ++c) {
      const uint64_t cell = Compact3(code >> c);
      node.min[c] = frame_.min[c] + static_cast<double>(cell) * size;
      node.max[c] = node.min[c] + size;
    }
    for (size_t i = begin; i < end; ++i) node.count += cells[i].second;
  }
  const uint64_t count = nodes_[index].count;
  if (count <= options.tile_points || level >= cell_level_) {
    if (count > 2 * options.tile_points && status->ok()) {
      *status = draco::Status(
          draco::Status::INVALID_PARAMETER,
          std::to_string(count) + " points fall into one cell of side " +
              std::to_string(frame_.side / std::ldexp(1.0, level)) +
              " (coincident or extremely dense points); the tiler cannot split them below "
              "-tile_points " + std::to_string(options.tile_points));
    }
    return index;
  }
  nodes_[index].leaf = false;
  nodes_[index].sample_fraction =
      std::min(1.0, static_cast<double>(options.internal_points) / static_cast<double>(count));
  const int shift = 3 * (cell_level_ - level - 1);
  size_t at = begin;
  while (at < end) {
    const uint64_t digit = (cells[at].first >> shift) & 7;
    size_t stop = at;
    while (stop < end && ((cells[stop].first >> shift) & 7) == digit) ++stop;
    const int child =
        BuildNode(cells, at, stop, level + 1, (code << 3) | digit, index, options, status);
    nodes_[index].children[digit] = child;
    at = stop;
  }
  return index;
}

int Octree::depth() const {
  int d = 0;
  for (const OctreeNode &n : nodes_) d = std::max(d, n.level);
  return d + 1;
}

size_t Octree::leaf_count() const {
  size_t n = 0;
  for (const OctreeNode &node : nodes_) n += node.leaf ? 1 : 0;
  return n;
}

int Octree::FindLeaf(const double p[3], std::vector<int> *path) const {
  path->clear();
  const uint64_t code = frame_.Code(p, cell_level_);
  int at = 0;
  while (!nodes_[at].leaf) {
    path->push_back(at);
    const int digit = static_cast<int>((code >> (3 * (cell_level_ - nodes_[at].level - 1))) & 7);
    const int child = nodes_[at].children[digit];
    if (child < 0) return -1;  // not counted in pass 1 (the input changed)
    at = child;
  }
  return at;
}

void Octree::LeavesNear(const double p[3], double margin, int own, std::vector<int> *out) const {
  out->clear();
  if (!(margin > 0)) return;
  int stack[256];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const OctreeNode &node = nodes_[stack[--top]];
    bool inside = true;
    for (int c = 0; c < 3 && inside; ++c) {
      inside = p[c] >= node.min[c] - margin && p[c] <= node.max[c] + margin;
    }
    if (!inside) continue;
    if (node.leaf) {
      const int index = static_cast<int>(&node - nodes_.data());
      if (index != own) out->push_back(index);
      continue;
    }
    for (int k = 7; k >= 0; --k) {
      if (node.children[k] >= 0 && top < 256) stack[top++] = node.children[k];
    }
  }
  std::sort(out->begin(), out->end());
}

}  // namespace hfdraco

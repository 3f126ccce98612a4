// 3D Tiles 1.1 tileset.json: the tile tree (bounding boxes, geometric errors, REPLACE
// refinement, content URIs) and the root transform that puts the tiles' local frame (the
// input's re-centring origin) back into the input's coordinates. Written atomically: to a
// temporary name, renamed into place only when complete.
#ifndef DRACO_EXT_TILES_TILESET_WRITER_H_
#define DRACO_EXT_TILES_TILESET_WRITER_H_

#include <array>
#include <string>
#include <vector>

#include "draco/core/status.h"

namespace hfdraco {

struct TilesetTile {
  std::array<double, 3> min{}, max{};  // bounding box in the local (z-up) frame
  double geometric_error = 0;
  std::string content_uri;  // relative to tileset.json; empty: no content
  std::vector<int> children;  // indices into TilesetDescription::tiles
};

struct TilesetDescription {
  std::vector<TilesetTile> tiles;  // tiles[0] is the root
  std::array<double, 3> origin{};  // translation of the root transform
  std::string generator = "hfdraco_tiles";
};

// The JSON text (deterministic: the same description gives the same bytes).
std::string TilesetJson(const TilesetDescription &tileset);

// Writes TilesetJson to `path` through `path`.tmp and a rename; on failure nothing is left at
// either name.
draco::Status WriteTilesetAtomically(const TilesetDescription &tileset, const std::string &path);

}  // namespace hfdraco

#endif  // DRACO_EXT_TILES_TILESET_WRITER_H_

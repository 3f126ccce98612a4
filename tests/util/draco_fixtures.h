// Small Draco geometries built in memory and written with Draco's own PLY/OBJ writers, for the
// tool tests. Deterministic.
#ifndef TESTS_UTIL_DRACO_FIXTURES_H_
#define TESTS_UTIL_DRACO_FIXTURES_H_

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "draco/mesh/mesh.h"
#include "draco/point_cloud/point_cloud.h"
#include "hfcore/types.h"

namespace hftest {

// A point cloud with float32 positions and, if `normals` is not empty, float32 normals.
std::unique_ptr<draco::PointCloud> MakeDracoPointCloud(const hf::PointList &points,
                                                       const hf::PointList &normals);

// Adds a uint8 RGB COLOR attribute, `rgb(i)` for point i (normalized as glTF and PLY colours
// are, unless `normalized` is false); returns its attribute id.
int AddColours(draco::PointCloud *pc, const std::function<std::array<uint8_t, 3>(uint32_t)> &rgb,
               bool normalized = true);

// A closed torus (major radius 1, minor 0.35) on a `major_segments` x `minor_segments` grid:
// shared vertices, two triangles per cell, optional unit normals and (u, v) texture coordinates.
std::unique_ptr<draco::Mesh> MakeTorusMesh(int major_segments, int minor_segments,
                                           bool with_normals, bool with_tex_coords);

// Draco's writers; the format follows the extension (.ply or .obj). A mesh is written with faces.
bool WriteWithDraco(const draco::PointCloud &geometry, const std::string &path);

}  // namespace hftest

#endif  // TESTS_UTIL_DRACO_FIXTURES_H_

// Conversions between Draco point clouds and hfcore's plain point lists.
#ifndef DRACO_EXT_POINT_CONVERSION_H_
#define DRACO_EXT_POINT_CONVERSION_H_

#include "draco/attributes/geometry_attribute.h"
#include "draco/core/status_or.h"
#include "draco/point_cloud/point_cloud.h"
#include "hfcore/mesh_distance.h"
#include "hfcore/types.h"

namespace hfdraco {

// Positions of every point (point order, not attribute-value order), as doubles.
// Fails if the cloud has no 3-component POSITION attribute.
draco::StatusOr<hf::PointList> ExtractPositions(const draco::PointCloud &pc);

// Values of the first attribute of `type` with 3 components, per point; an empty list if the
// cloud has none.
hf::PointList ExtractVec3Attribute(const draco::PointCloud &pc,
                                   draco::GeometryAttribute::Type type);

// The first COLOR attribute with 3 or 4 components as R'G'B' on 0..255 per point (8-bit values
// as they are, 16-bit ones / 257, floats x 255; alpha ignored); an empty list if the cloud has
// none of those types.
hf::PointList ExtractColours(const draco::PointCloud &pc);
// The attribute ExtractColours reads (-1 if none).
int ColourAttributeId(const draco::PointCloud &pc);

// The triangles of `geometry` if it is a draco::Mesh: vertices = the positions of its points
// (point order), faces = their point indices. A plain point cloud, or a mesh without faces,
// gives an empty face list. Fails as ExtractPositions does.
draco::StatusOr<hf::TriangleMesh> ExtractTriangleMesh(const draco::PointCloud &geometry);

}  // namespace hfdraco

#endif  // DRACO_EXT_POINT_CONVERSION_H_

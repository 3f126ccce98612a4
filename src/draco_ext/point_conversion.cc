#include "draco_ext/point_conversion.h"

#include <array>

#include "draco_ext/decode.h"
#include "draco/mesh/mesh.h"

namespace hfdraco {
namespace {

hf::PointList ReadVec3(const draco::PointAttribute &att, size_t num_points) {
  hf::PointList out(num_points);
  std::array<double, 3> value = {0.0, 0.0, 0.0};
  for (draco::PointIndex i(0); i < static_cast<uint32_t>(num_points); ++i) {
    att.ConvertValue<double>(att.mapped_index(i), 3, value.data());
    out[i.value()] = hf::Vec3(value[0], value[1], value[2]);
  }
  return out;
}

}  // namespace

draco::StatusOr<hf::PointList> ExtractPositions(const draco::PointCloud &pc) {
  const draco::PointAttribute *att = pc.GetNamedAttribute(draco::GeometryAttribute::POSITION);
  if (att == nullptr) return draco::Status(draco::Status::DRACO_ERROR, "no POSITION attribute");
  if (att->num_components() != 3)
    return draco::Status(draco::Status::DRACO_ERROR, "POSITION attribute is not 3-component");
  return ReadVec3(*att, pc.num_points());
}

hf::PointList ExtractVec3Attribute(const draco::PointCloud &pc,
                                   draco::GeometryAttribute::Type type) {
  for (int i = 0; i < pc.NumNamedAttributes(type); ++i) {
    const draco::PointAttribute *att = pc.GetNamedAttribute(type, i);
    if (att && att->num_components() == 3) return ReadVec3(*att, pc.num_points());
  }
  return {};
}

int ColourAttributeId(const draco::PointCloud &pc) {
  for (int i = 0; i < pc.NumNamedAttributes(draco::GeometryAttribute::COLOR); ++i) {
    const draco::PointAttribute *att = pc.GetNamedAttribute(draco::GeometryAttribute::COLOR, i);
    if (att == nullptr || (att->num_components() != 3 && att->num_components() != 4)) continue;
    const draco::DataType t = att->data_type();
    if (t == draco::DT_UINT8 || t == draco::DT_UINT16 || t == draco::DT_FLOAT32)
      return pc.GetNamedAttributeId(draco::GeometryAttribute::COLOR, i);
  }
  return -1;
}

hf::PointList ExtractColours(const draco::PointCloud &pc) {
  const int id = ColourAttributeId(pc);
  if (id >= 0) {
    const draco::PointAttribute *att = pc.attribute(id);
    double scale = 0;
    switch (att->data_type()) {
      case draco::DT_UINT8: scale = 1.0; break;
      case draco::DT_UINT16: scale = 1.0 / 257.0; break;
      default: scale = 255.0; break;
    }
    hf::PointList out(pc.num_points());
    for (draco::PointIndex p(0); p < pc.num_points(); ++p) {
      const draco::AttributeValueIndex v = att->mapped_index(p);
      double rgb[3] = {0, 0, 0};
      if (att->data_type() == draco::DT_UINT8) {
        uint8_t value[4] = {0, 0, 0, 0};
        att->GetValue(v, value);
        for (int c = 0; c < 3; ++c) rgb[c] = value[c];
      } else if (att->data_type() == draco::DT_UINT16) {
        uint16_t value[4] = {0, 0, 0, 0};
        att->GetValue(v, value);
        for (int c = 0; c < 3; ++c) rgb[c] = value[c];
      } else {
        float value[4] = {0, 0, 0, 0};
        att->GetValue(v, value);
        for (int c = 0; c < 3; ++c) rgb[c] = value[c];
      }
      out[p.value()] = hf::Vec3(rgb[0], rgb[1], rgb[2]) * scale;
    }
    return out;
  }
  return {};
}

draco::StatusOr<hf::TriangleMesh> ExtractTriangleMesh(const draco::PointCloud &geometry) {
  hf::TriangleMesh mesh;
  DRACO_ASSIGN_OR_RETURN(mesh.vertices, ExtractPositions(geometry));
  const draco::Mesh *draco_mesh = AsMesh(&geometry);
  if (draco_mesh == nullptr) return mesh;
  mesh.faces.resize(draco_mesh->num_faces());
  for (draco::FaceIndex f(0); f < draco_mesh->num_faces(); ++f) {
    const draco::Mesh::Face &face = draco_mesh->face(f);
    for (int c = 0; c < 3; ++c) mesh.faces[f.value()][c] = face[c].value();
  }
  return mesh;
}

}  // namespace hfdraco

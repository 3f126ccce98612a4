#include "util/draco_fixtures.h"

#include <cmath>
#include <cstdint>
#include <vector>

#include "draco/attributes/geometry_attribute.h"
#include "draco/io/obj_encoder.h"
#include "draco/io/ply_encoder.h"

namespace hftest {
namespace {

// Adds a float32 attribute with identity point mapping and fills it from `values`.
void AddFloatAttribute(draco::GeometryAttribute::Type type, int components,
                       const std::vector<float> &values, draco::PointCloud *pc) {
  draco::GeometryAttribute attribute;
  attribute.Init(type, nullptr, static_cast<uint8_t>(components), draco::DT_FLOAT32, false,
                 static_cast<int64_t>(sizeof(float)) * components, 0);
  const int id = pc->AddAttribute(attribute, true, pc->num_points());
  draco::PointAttribute *added = pc->attribute(id);
  for (uint32_t i = 0; i < pc->num_points(); ++i) {
    added->SetAttributeValue(draco::AttributeValueIndex(i), &values[size_t(i) * components]);
  }
}

std::vector<float> Flatten(const hf::PointList &points) {
  std::vector<float> values;
  values.reserve(points.size() * 3);
  for (const hf::Vec3 &p : points) {
    for (int c = 0; c < 3; ++c) values.push_back(static_cast<float>(p[c]));
  }
  return values;
}

}  // namespace

std::unique_ptr<draco::PointCloud> MakeDracoPointCloud(const hf::PointList &points,
                                                       const hf::PointList &normals) {
  auto pc = std::make_unique<draco::PointCloud>();
  pc->set_num_points(static_cast<uint32_t>(points.size()));
  AddFloatAttribute(draco::GeometryAttribute::POSITION, 3, Flatten(points), pc.get());
  if (!normals.empty()) {
    AddFloatAttribute(draco::GeometryAttribute::NORMAL, 3, Flatten(normals), pc.get());
  }
  return pc;
}

int AddColours(draco::PointCloud *pc, const std::function<std::array<uint8_t, 3>(uint32_t)> &rgb,
               bool normalized) {
  draco::GeometryAttribute colour;
  colour.Init(draco::GeometryAttribute::COLOR, nullptr, 3, draco::DT_UINT8, normalized, 3, 0);
  const int id = pc->AddAttribute(colour, true, pc->num_points());
  for (uint32_t i = 0; i < pc->num_points(); ++i)
    pc->attribute(id)->SetAttributeValue(draco::AttributeValueIndex(i), rgb(i).data());
  return id;
}

std::unique_ptr<draco::Mesh> MakeTorusMesh(int major_segments, int minor_segments,
                                           bool with_normals, bool with_tex_coords) {
  constexpr double kMajor = 1.0;
  constexpr double kMinor = 0.35;
  const double two_pi = 2.0 * M_PI;
  hf::PointList positions, normals;
  std::vector<float> tex_coords;
  for (int i = 0; i < major_segments; ++i) {
    const double u = two_pi * i / major_segments;
    for (int j = 0; j < minor_segments; ++j) {
      const double v = two_pi * j / minor_segments;
      const hf::Vec3 normal(std::cos(u) * std::cos(v), std::sin(u) * std::cos(v), std::sin(v));
      const hf::Vec3 centre(kMajor * std::cos(u), kMajor * std::sin(u), 0.0);
      positions.push_back(centre + kMinor * normal);
      normals.push_back(normal);
      tex_coords.push_back(static_cast<float>(i) / major_segments);
      tex_coords.push_back(static_cast<float>(j) / minor_segments);
    }
  }
  auto mesh = std::make_unique<draco::Mesh>();
  mesh->set_num_points(static_cast<uint32_t>(positions.size()));
  AddFloatAttribute(draco::GeometryAttribute::POSITION, 3, Flatten(positions), mesh.get());
  if (with_normals) {
    AddFloatAttribute(draco::GeometryAttribute::NORMAL, 3, Flatten(normals), mesh.get());
  }
  if (with_tex_coords) {
    AddFloatAttribute(draco::GeometryAttribute::TEX_COORD, 2, tex_coords, mesh.get());
  }
  auto index = [&](int i, int j) {
    return draco::PointIndex(
        static_cast<uint32_t>((i % major_segments) * minor_segments + (j % minor_segments)));
  };
  for (int i = 0; i < major_segments; ++i) {
    for (int j = 0; j < minor_segments; ++j) {
      mesh->AddFace({index(i, j), index(i + 1, j), index(i + 1, j + 1)});
      mesh->AddFace({index(i, j), index(i + 1, j + 1), index(i, j + 1)});
    }
  }
  return mesh;
}

bool WriteWithDraco(const draco::PointCloud &geometry, const std::string &path) {
  const auto *mesh = dynamic_cast<const draco::Mesh *>(&geometry);
  const std::string extension = path.size() >= 4 ? path.substr(path.size() - 4) : path;
  if (extension == ".ply") {
    draco::PlyEncoder encoder;
    return mesh ? encoder.EncodeToFile(*mesh, path) : encoder.EncodeToFile(geometry, path);
  }
  if (extension == ".obj") {
    draco::ObjEncoder encoder;
    return mesh ? encoder.EncodeToFile(*mesh, path) : encoder.EncodeToFile(geometry, path);
  }
  return false;
}

}  // namespace hftest

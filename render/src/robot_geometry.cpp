#include "throwmap/render/robot_geometry.hpp"

#include <map>

namespace throwmap::render {

namespace {

// One TriangleMesh per core mesh, however many shapes share it.
using MeshCache = std::map<const MeshData*, std::shared_ptr<const TriangleMesh>>;

std::shared_ptr<const TriangleMesh> convert(const MeshData& data, MeshCache& cache) {
  auto it = cache.find(&data);
  if (it != cache.end()) return it->second;
  auto m = std::make_shared<TriangleMesh>();
  m->vertices = data.vertices;
  m->indices.reserve(data.triangles.size() * 3);
  for (const auto& t : data.triangles)
    for (int k = 0; k < 3; ++k) m->indices.push_back(static_cast<std::uint32_t>(t[k]));
  m->update_bounds();
  return cache[&data] = m;
}

void add_shapes(const std::vector<Shape>& shapes, int link, std::vector<RobotPart>& out, MeshCache& cache) {
  for (const Shape& s : shapes) {
    RobotPart part;
    part.link = link;
    const Eigen::Affine3d X_LG(s.X_LG.matrix());
    switch (s.type) {
      case ShapeType::kBox:
        part.mesh = unit_box();
        part.X_LM = X_LG * Eigen::Scaling(s.half_extents);
        break;
      case ShapeType::kCylinder:
        part.mesh = unit_cylinder();
        part.X_LM = X_LG * Eigen::Scaling(Vec3(s.radius, s.radius, 0.5 * s.length));
        break;
      case ShapeType::kSphere:
        part.mesh = unit_sphere();
        part.X_LM = X_LG * Eigen::Scaling(Vec3::Constant(s.radius));
        break;
      case ShapeType::kMesh:
        if (!s.mesh) continue;  // not loaded (load options)
        part.mesh = convert(*s.mesh, cache);
        part.X_LM = X_LG;
        break;
    }
    out.push_back(std::move(part));
  }
}

}  // namespace

RobotGeometry::RobotGeometry(const Model& model) {
  MeshCache cache;
  for (std::size_t li = 0; li < model.links.size(); ++li) {
    add_shapes(model.links[li].visuals, static_cast<int>(li), shells_, cache);
    add_shapes(model.links[li].collisions, static_cast<int>(li), proxies_, cache);
  }
}

std::size_t RobotGeometry::triangle_count(RobotView view) const {
  std::size_t n = 0;
  for (const RobotPart& p : parts(view)) n += p.mesh->triangle_count();
  return n;
}

}  // namespace throwmap::render

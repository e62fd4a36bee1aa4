// Proxy coverage: shell vertices inside the inflated proxies, per link.
#include "throwmap/proxy_coverage.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "convex_hull.hpp"
#include "throwmap/error.hpp"

namespace throwmap {


double distance_outside(const Shape& shape, const Vec3& p_L) {
  if (shape.type == ShapeType::kMesh) return std::max(0.0, hull_excess(*shape.mesh, p_L));
  const Vec3 p_G = shape.X_LG.inverse() * p_L;
  switch (shape.type) {
    case ShapeType::kBox: return (p_G.cwiseAbs() - shape.half_extents).cwiseMax(0.0).norm();
    case ShapeType::kCylinder: {
      const double radial = std::max(0.0, std::hypot(p_G.x(), p_G.y()) - shape.radius);
      const double axial = std::max(0.0, std::abs(p_G.z()) - shape.length / 2);
      return std::hypot(radial, axial);
    }
    case ShapeType::kSphere: return std::max(0.0, p_G.norm() - shape.radius);
    case ShapeType::kMesh: break;
  }
  return 0.0;
}

bool point_in_shape(const Shape& shape, const Vec3& p_L, double tol) {
  if (shape.type == ShapeType::kMesh) return !shape.mesh->triangles.empty() && hull_excess(*shape.mesh, p_L) <= tol;
  const Vec3 p_G = shape.X_LG.inverse() * p_L;
  switch (shape.type) {
    case ShapeType::kBox: return ((p_G.cwiseAbs() - shape.half_extents).array() <= tol).all();
    case ShapeType::kCylinder:
      return std::hypot(p_G.x(), p_G.y()) <= shape.radius + tol && std::abs(p_G.z()) <= shape.length / 2 + tol;
    case ShapeType::kSphere: return p_G.norm() <= shape.radius + tol;
    case ShapeType::kMesh: break;
  }
  return false;
}

CoverageReport proxy_coverage(const CollisionWorld& proxy_world, double tol) {
  if (proxy_world.options().mode != CollisionMode::kProxy)
    throw InputError("mode", "coverage needs a proxy-mode collision world");
  const Model& model = proxy_world.model();
  CoverageReport report;
  report.inflation = proxy_world.options().inflation;
  for (int l = 0; l < static_cast<int>(model.links.size()); ++l) {
    const Link& link = model.links[static_cast<std::size_t>(l)];
    const auto& proxies = proxy_world.link_shapes(l);
    LinkCoverage c;
    c.link = l;
    c.name = link.name;
    c.proxies = proxies.size();
    // The parent's proxies in this link's frame at the zero pose (X_PL = the joint origin).
    const std::vector<Shape>* parent_proxies = link.parent_link >= 0 ? &proxy_world.link_shapes(link.parent_link) : nullptr;
    const Iso3 X_PL = link.parent_joint >= 0 ? model.joints[static_cast<std::size_t>(link.parent_joint)].X_PJ : Iso3::Identity();
    auto in_parent = [&](const Vec3& p_L) {
      if (!parent_proxies) return false;
      const Vec3 p_P = X_PL * p_L;
      for (const Shape& proxy : *parent_proxies)
        if (point_in_shape(proxy, p_P, tol)) return true;
      return false;
    };
    for (const Shape& visual : link.visuals) {
      if (visual.type != ShapeType::kMesh || !visual.mesh) continue;
      for (const Eigen::Vector3f& v : visual.mesh->vertices) {
        const Vec3 p_L = visual.X_LG * v.cast<double>();
        ++c.vertices;
        bool in = false;
        for (const Shape& proxy : proxies)
          if (point_in_shape(proxy, p_L, tol)) {
            in = true;
            break;
          }
        if (in) {
          ++c.inside;
          ++c.inside_with_parent;
          continue;
        }
        if (in_parent(p_L)) ++c.inside_with_parent;
        double nearest = std::numeric_limits<double>::infinity();
        for (const Shape& proxy : proxies) nearest = std::min(nearest, distance_outside(proxy, p_L));
        c.worst_outside = std::max(c.worst_outside, std::isfinite(nearest) ? nearest : 0.0);
      }
    }
    if (c.vertices == 0 && c.proxies == 0) continue;
    c.fraction = c.vertices == 0 ? 1.0 : static_cast<double>(c.inside) / static_cast<double>(c.vertices);
    report.vertices += c.vertices;
    report.inside += c.inside;
    report.inside_with_parent += c.inside_with_parent;
    report.links.push_back(std::move(c));
  }
  return report;
}

}  // namespace throwmap

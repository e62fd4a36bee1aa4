// An indexed triangle mesh as the renderer uploads it, and the unit primitives the
// collision proxies and markers are drawn with.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

namespace throwmap::render {

struct TriangleMesh {
  std::vector<Eigen::Vector3f> vertices;
  std::vector<std::uint32_t> indices;  // 3 per triangle
  Eigen::Vector3f min = Eigen::Vector3f::Zero(), max = Eigen::Vector3f::Zero();  // bounding box

  std::size_t triangle_count() const { return indices.size() / 3; }
  void update_bounds();
};

// Shared unit shapes, built once: the box spans [-1, 1]^3; the cylinder has radius 1
// and spans z in [-1, 1]; the sphere has radius 1. Scale them with the transform.
std::shared_ptr<const TriangleMesh> unit_box();
std::shared_ptr<const TriangleMesh> unit_cylinder();
std::shared_ptr<const TriangleMesh> unit_sphere();
// The square [-1, 1]^2 in z = 0 (ground, grids).
std::shared_ptr<const TriangleMesh> unit_quad();

}  // namespace throwmap::render

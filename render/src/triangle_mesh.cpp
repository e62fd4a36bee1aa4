#include "throwmap/render/triangle_mesh.hpp"

#include <cmath>
#include <numbers>

namespace throwmap::render {

void TriangleMesh::update_bounds() {
  min = max = Eigen::Vector3f::Zero();
  if (vertices.empty()) return;
  min = max = vertices.front();
  for (const auto& v : vertices) {
    min = min.cwiseMin(v);
    max = max.cwiseMax(v);
  }
}

namespace {

std::uint32_t u32(std::size_t i) { return static_cast<std::uint32_t>(i); }

std::shared_ptr<const TriangleMesh> make_box() {
  auto m = std::make_shared<TriangleMesh>();
  for (int i = 0; i < 8; ++i)
    m->vertices.emplace_back((i & 1) ? 1.f : -1.f, (i & 2) ? 1.f : -1.f, (i & 4) ? 1.f : -1.f);
  // Two triangles per face; winding does not matter (no culling, normals from derivatives).
  const std::uint32_t faces[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& f : faces) m->indices.insert(m->indices.end(), {f[0], f[1], f[2], f[0], f[2], f[3]});
  m->update_bounds();
  return m;
}

std::shared_ptr<const TriangleMesh> make_cylinder(int segments) {
  auto m = std::make_shared<TriangleMesh>();
  for (int i = 0; i < segments; ++i) {
    const double a = 2 * std::numbers::pi * i / segments;
    const auto x = static_cast<float>(std::cos(a)), y = static_cast<float>(std::sin(a));
    m->vertices.emplace_back(x, y, -1.f);
    m->vertices.emplace_back(x, y, 1.f);
  }
  const std::size_t bottom = m->vertices.size();
  m->vertices.emplace_back(0.f, 0.f, -1.f);
  m->vertices.emplace_back(0.f, 0.f, 1.f);
  for (int i = 0; i < segments; ++i) {
    const std::size_t a = 2 * static_cast<std::size_t>(i), b = 2 * static_cast<std::size_t>((i + 1) % segments);
    m->indices.insert(m->indices.end(), {u32(a), u32(b), u32(b + 1), u32(a), u32(b + 1), u32(a + 1)});
    m->indices.insert(m->indices.end(), {u32(bottom), u32(a), u32(b), u32(bottom + 1), u32(a + 1), u32(b + 1)});
  }
  m->update_bounds();
  return m;
}

std::shared_ptr<const TriangleMesh> make_sphere(int rings, int segments) {
  auto m = std::make_shared<TriangleMesh>();
  for (int r = 0; r <= rings; ++r) {
    const double th = std::numbers::pi * r / rings;
    for (int s = 0; s <= segments; ++s) {
      const double ph = 2 * std::numbers::pi * s / segments;
      m->vertices.emplace_back(static_cast<float>(std::sin(th) * std::cos(ph)),
                               static_cast<float>(std::sin(th) * std::sin(ph)), static_cast<float>(std::cos(th)));
    }
  }
  const std::size_t row = static_cast<std::size_t>(segments) + 1;
  for (std::size_t r = 0; r < static_cast<std::size_t>(rings); ++r)
    for (std::size_t s = 0; s < static_cast<std::size_t>(segments); ++s) {
      const std::size_t a = r * row + s, b = a + row;
      m->indices.insert(m->indices.end(), {u32(a), u32(b), u32(b + 1), u32(a), u32(b + 1), u32(a + 1)});
    }
  m->update_bounds();
  return m;
}

std::shared_ptr<const TriangleMesh> make_quad() {
  auto m = std::make_shared<TriangleMesh>();
  m->vertices = {{-1.f, -1.f, 0.f}, {1.f, -1.f, 0.f}, {1.f, 1.f, 0.f}, {-1.f, 1.f, 0.f}};
  m->indices = {0, 1, 2, 0, 2, 3};
  m->update_bounds();
  return m;
}

}  // namespace

std::shared_ptr<const TriangleMesh> unit_box() {
  static const auto m = make_box();
  return m;
}
std::shared_ptr<const TriangleMesh> unit_cylinder() {
  static const auto m = make_cylinder(32);
  return m;
}
std::shared_ptr<const TriangleMesh> unit_sphere() {
  static const auto m = make_sphere(16, 32);
  return m;
}
std::shared_ptr<const TriangleMesh> unit_quad() {
  static const auto m = make_quad();
  return m;
}

}  // namespace throwmap::render

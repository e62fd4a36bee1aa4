// Incremental 3D convex hull and the "grow until it contains the shell" scaling used for
// the convex collision proxies (convhull_*.stl).
#pragma once

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "mesh.hpp"

namespace genmodel {

namespace hull_detail {

struct Face {
  std::array<int, 3> v;
  Vec3 n;        // unit outward normal
  double d = 0;  // plane n . x = d
  bool alive = true;
};

inline Face make_face(const std::vector<Vec3>& p, int a, int b, int c) {
  Face f;
  f.v = {a, b, c};
  f.n = normalized(cross(p[static_cast<std::size_t>(b)] - p[static_cast<std::size_t>(a)],
                         p[static_cast<std::size_t>(c)] - p[static_cast<std::size_t>(a)]));
  f.d = dot(f.n, p[static_cast<std::size_t>(a)]);
  return f;
}

}  // namespace hull_detail

// Convex hull of `points` (O(n F), fine for a few thousand points). A point is added when it
// lies more than `eps` outside some face; the visible faces are removed and the horizon is
// re-capped with faces to the new point. Points are taken in input order and every
// container is ordered, so the result is deterministic. Returns the hull with only the used
// vertices, renumbered in order of first use.
inline Mesh convex_hull(const std::vector<Vec3>& p, double eps = 1e-12) {
  using hull_detail::Face;
  using hull_detail::make_face;
  const int n = to_int(p.size());
  if (n < 4) throw std::runtime_error("convex hull needs at least 4 points");
  auto pt = [&p](int i) -> const Vec3& { return p[static_cast<std::size_t>(i)]; };

  // Initial tetrahedron: the lowest-x point, the point farthest from it, the point farthest
  // from that line, and the point farthest from that plane.
  int i0 = 0;
  for (int i = 1; i < n; ++i)
    if (pt(i).x < pt(i0).x) i0 = i;
  int i1 = i0;
  for (int i = 0; i < n; ++i)
    if (norm(pt(i) - pt(i0)) > norm(pt(i1) - pt(i0))) i1 = i;
  const Vec3 dir = normalized(pt(i1) - pt(i0));
  auto line_dist = [&](int i) { return norm(cross(pt(i) - pt(i0), dir)); };
  int i2 = i0;
  for (int i = 0; i < n; ++i)
    if (line_dist(i) > line_dist(i2)) i2 = i;
  const Vec3 pn = normalized(cross(pt(i1) - pt(i0), pt(i2) - pt(i0)));
  auto plane_dist = [&](int i) { return std::abs(dot(pn, pt(i) - pt(i0))); };
  int i3 = i0;
  for (int i = 0; i < n; ++i)
    if (plane_dist(i) > plane_dist(i3)) i3 = i;
  if (!(plane_dist(i3) > eps)) throw std::runtime_error("convex hull: points are coplanar");
  if (dot(pn, pt(i3) - pt(i0)) > 0.0) std::swap(i1, i2);  // make (i0, i1, i2) face away from i3

  std::vector<Face> faces;
  std::map<std::pair<int, int>, int> edge_face;  // directed edge -> face that owns it
  auto add_face = [&](int a, int b, int c) {
    faces.push_back(make_face(p, a, b, c));
    const int id = to_int(faces.size()) - 1;
    edge_face[{a, b}] = id;
    edge_face[{b, c}] = id;
    edge_face[{c, a}] = id;
  };
  add_face(i0, i1, i2);
  add_face(i0, i3, i1);
  add_face(i1, i3, i2);
  add_face(i2, i3, i0);

  std::vector<char> visible;
  for (int i = 0; i < n; ++i) {
    if (i == i0 || i == i1 || i == i2 || i == i3) continue;
    visible.assign(faces.size(), 0);
    bool any = false;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (faces[f].alive && dot(faces[f].n, pt(i)) - faces[f].d > eps) {
        visible[f] = 1;
        any = true;
      }
    }
    if (!any) continue;
    std::vector<std::pair<int, int>> horizon;
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (!visible[f]) continue;
      for (int k = 0; k < 3; ++k) {
        const int a = faces[f].v[static_cast<std::size_t>(k)];
        const int b = faces[f].v[static_cast<std::size_t>((k + 1) % 3)];
        const int other = edge_face.at({b, a});
        if (!visible[static_cast<std::size_t>(other)]) horizon.emplace_back(a, b);
      }
    }
    for (std::size_t f = 0; f < faces.size(); ++f) {
      if (!visible[f]) continue;
      faces[f].alive = false;
      for (int k = 0; k < 3; ++k)
        edge_face.erase({faces[f].v[static_cast<std::size_t>(k)], faces[f].v[static_cast<std::size_t>((k + 1) % 3)]});
    }
    for (const auto& [a, b] : horizon) add_face(a, b, i);
  }

  Mesh out;
  std::vector<int> remap(static_cast<std::size_t>(n), -1);
  for (const auto& f : faces) {
    if (!f.alive) continue;
    std::array<int, 3> t{};
    for (std::size_t k = 0; k < 3; ++k) {
      int& r = remap[static_cast<std::size_t>(f.v[k])];
      if (r < 0) {
        r = to_int(out.vertices.size());
        out.vertices.push_back(pt(f.v[k]));
      }
      t[k] = r;
    }
    out.triangles.push_back(t);
  }
  return out;
}

// Largest amount by which any vertex of `m` lies outside any face plane of `m` (<= 0 for a
// convex polyhedron, up to rounding).
inline double convexity_violation(const Mesh& m) {
  double worst = -1.0;
  for (const auto& t : m.triangles) {
    const Vec3& a = m.vertices[static_cast<std::size_t>(t[0])];
    const Vec3 nrm = normalized(cross(m.vertices[static_cast<std::size_t>(t[1])] - a, m.vertices[static_cast<std::size_t>(t[2])] - a));
    for (const auto& v : m.vertices) worst = std::max(worst, dot(nrm, v - a));
  }
  return worst;
}

// Largest amount by which any of `points` lies outside any face plane of the convex `hull`.
inline double containment_violation(const Mesh& hull, const std::vector<Vec3>& points) {
  double worst = -1.0;
  for (const auto& t : hull.triangles) {
    const Vec3& a = hull.vertices[static_cast<std::size_t>(t[0])];
    const Vec3 nrm =
        normalized(cross(hull.vertices[static_cast<std::size_t>(t[1])] - a, hull.vertices[static_cast<std::size_t>(t[2])] - a));
    for (const auto& v : points) worst = std::max(worst, dot(nrm, v - a));
  }
  return worst;
}

// Smallest uniform scale f >= 1 about the interior point c after which the convex hull
// contains every point: facet (n, vertex v) scaled by f is n . (x - c) <= f n . (v - c),
// so f = max over facets and points of n . (p - c) / n . (v - c).
inline double containing_scale(const Mesh& hull, const std::vector<Vec3>& points, const Vec3& c) {
  double f = 1.0;
  for (const auto& t : hull.triangles) {
    const Vec3& a = hull.vertices[static_cast<std::size_t>(t[0])];
    const Vec3 nrm =
        normalized(cross(hull.vertices[static_cast<std::size_t>(t[1])] - a, hull.vertices[static_cast<std::size_t>(t[2])] - a));
    const double reach = dot(nrm, a - c);
    if (!(reach > 0.0)) throw std::runtime_error("containing_scale: centre is not inside the hull");
    for (const auto& v : points) f = std::max(f, dot(nrm, v - c) / reach);
  }
  return f;
}

}  // namespace genmodel

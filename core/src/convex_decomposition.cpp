#include "throwmap/convex_decomposition.hpp"

#include <HACD/hacdHACD.h>
#include <meshoptimizer.h>

#include <algorithm>
#include <array>
#include <limits>
#include <map>

#include "convex_hull.hpp"

namespace throwmap {

namespace {

// Welded copy (meshoptimizer needs shared vertices; an STL has none), float positions.
struct Indexed {
  std::vector<float> xyz;
  std::vector<unsigned> indices;
};
Indexed weld(const std::vector<Vec3>& vertices, const std::vector<Eigen::Vector3i>& triangles) {
  Indexed out;
  std::map<std::array<float, 3>, unsigned> index;
  std::vector<unsigned> remap(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const std::array<float, 3> key{static_cast<float>(vertices[i].x()), static_cast<float>(vertices[i].y()),
                                   static_cast<float>(vertices[i].z())};
    const auto [it, fresh] = index.emplace(key, static_cast<unsigned>(out.xyz.size() / 3));
    if (fresh) out.xyz.insert(out.xyz.end(), key.begin(), key.end());
    remap[i] = it->second;
  }
  for (const auto& t : triangles) {
    const unsigned a = remap[static_cast<std::size_t>(t[0])], b = remap[static_cast<std::size_t>(t[1])],
                   c = remap[static_cast<std::size_t>(t[2])];
    if (a == b || b == c || a == c) continue;
    out.indices.insert(out.indices.end(), {a, b, c});
  }
  return out;
}

// meshoptimizer's quadric simplification to about `target` triangles; its sloppy variant
// where topology stops the first (disconnected bolts and shells).
std::vector<unsigned> simplify(const Indexed& m, std::size_t target) {
  const std::size_t want = target * 3;
  if (m.indices.size() <= want) return m.indices;
  std::vector<unsigned> out(m.indices.size());
  const std::size_t nv = m.xyz.size() / 3;
  std::size_t n = meshopt_simplify(out.data(), m.indices.data(), m.indices.size(), m.xyz.data(), nv,
                                   3 * sizeof(float), want, 0.02f, 0, nullptr);
  if (n > 2 * want)
    n = meshopt_simplifySloppy(out.data(), m.indices.data(), m.indices.size(), m.xyz.data(), nv,
                               3 * sizeof(float), want, 0.05f, nullptr);
  out.resize(n);
  return out;
}

// HACD's parts as point sets (its hulls' vertices).
std::vector<std::vector<Vec3>> hacd_parts(const Indexed& m, const std::vector<unsigned>& tris, double concavity) {
  std::vector<HACD::Vec3<HACD::Real>> points;
  points.reserve(m.xyz.size() / 3);
  for (std::size_t i = 0; i < m.xyz.size(); i += 3) points.emplace_back(m.xyz[i], m.xyz[i + 1], m.xyz[i + 2]);
  std::vector<HACD::Vec3<long>> faces;
  for (std::size_t i = 0; i < tris.size(); i += 3) faces.emplace_back(tris[i], tris[i + 1], tris[i + 2]);
  HACD::HACD hacd;
  hacd.SetPoints(points.data());
  hacd.SetNPoints(points.size());
  hacd.SetTriangles(faces.data());
  hacd.SetNTriangles(faces.size());
  // Bullet's HACD demo settings, concavity apart.
  hacd.SetCompacityWeight(0.1);
  hacd.SetVolumeWeight(0.0);
  hacd.SetNClusters(1);
  hacd.SetNVerticesPerCH(100);
  hacd.SetConcavity(concavity);
  hacd.SetAddExtraDistPoints(true);
  hacd.SetAddNeighboursDistPoints(false);
  hacd.SetAddFacesPoints(true);
  std::vector<std::vector<Vec3>> parts;
  if (!hacd.Compute()) return parts;
  for (std::size_t c = 0; c < hacd.GetNClusters(); ++c) {
    std::vector<HACD::Vec3<HACD::Real>> p(hacd.GetNPointsCH(c));
    std::vector<HACD::Vec3<long>> t(hacd.GetNTrianglesCH(c));
    if (p.size() < 4 || !hacd.GetCH(c, p.data(), t.data())) continue;
    std::vector<Vec3> part;
    for (const auto& v : p) part.emplace_back(v.X(), v.Y(), v.Z());
    parts.push_back(std::move(part));
  }
  return parts;
}

}  // namespace

std::vector<MeshData> convex_decomposition(const std::vector<Vec3>& vertices,
                                           const std::vector<Eigen::Vector3i>& triangles,
                                           const ConvexDecompositionOptions& options) {
  std::vector<MeshData> out;
  const Indexed welded = weld(vertices, triangles);
  std::vector<std::vector<Vec3>> parts;
  if (welded.indices.size() / 3 >= options.min_triangles)
    parts = hacd_parts(welded, simplify(welded, options.target_triangles), options.concavity);
  std::vector<std::shared_ptr<MeshData>> hulls;
  for (const auto& p : parts)
    if (auto h = convex_hull(p, ""); !h->triangles.empty()) hulls.push_back(std::move(h));
  if (hulls.size() <= 1) {
    // One part (or HACD found none): the hull of the whole mesh.
    auto h = convex_hull(vertices, "");
    if (!h->triangles.empty()) out.push_back(std::move(*h));
    return out;
  }
  // Every vertex outside all parts joins the part it lies least outside of.
  std::vector<std::vector<Vec3>> extra(hulls.size());
  for (const Vec3& v : vertices) {
    double best = std::numeric_limits<double>::infinity();
    std::size_t at = 0;
    for (std::size_t k = 0; k < hulls.size() && best > 0; ++k) {
      const double e = hull_excess(*hulls[k], v);
      if (e < best) {
        best = e;
        at = k;
      }
    }
    if (best > 0) extra[at].push_back(v);
  }
  for (std::size_t k = 0; k < hulls.size(); ++k) {
    if (!extra[k].empty()) {
      std::vector<Vec3> points = extra[k];
      for (const auto& v : hulls[k]->vertices) points.push_back(v.cast<double>());
      hulls[k] = convex_hull(points, "");
    }
    if (!hulls[k]->triangles.empty()) out.push_back(std::move(*hulls[k]));
  }
  return out;
}

}  // namespace throwmap

#include "throwmap/proxy_source.hpp"

#include <algorithm>
#include <atomic>
#include <thread>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

const char* to_string(ProxySource source) {
  switch (source) {
    case ProxySource::kPublished: return "published";
    case ProxySource::kDecomposed: return "decomposed";
    case ProxySource::kAuto: return "auto";
  }
  return "?";
}

ProxySource proxy_source_from_string(const std::string& s, const std::string& field) {
  if (s == "published") return ProxySource::kPublished;
  if (s == "decomposed") return ProxySource::kDecomposed;
  if (s == "auto") return ProxySource::kAuto;
  throw InputError(field, "expected 'published', 'decomposed' or 'auto', got '" + s + "'");
}

namespace {

// The link's meshes in its frame: the visual meshes, else the collision meshes.
void link_mesh(const Link& link, std::vector<Vec3>& vertices, std::vector<Eigen::Vector3i>& triangles) {
  for (const auto* shapes : {&link.visuals, &link.collisions}) {
    for (const Shape& s : *shapes) {
      if (s.type != ShapeType::kMesh || !s.mesh || s.mesh->triangles.empty()) continue;
      const int base = static_cast<int>(vertices.size());
      for (const auto& v : s.mesh->vertices) vertices.push_back(s.X_LG * v.cast<double>());
      for (const auto& t : s.mesh->triangles) triangles.emplace_back(t.array() + base);
    }
    if (!triangles.empty()) return;
  }
}

std::vector<Shape> decomposed_shapes(const Link& link, const ConvexDecompositionOptions& options) {
  std::vector<Vec3> vertices;
  std::vector<Eigen::Vector3i> triangles;
  link_mesh(link, vertices, triangles);
  if (triangles.empty()) return link.collisions;
  std::vector<Shape> out;
  int k = 0;
  for (MeshData& part : convex_decomposition(vertices, triangles, options)) {
    Shape s;
    s.type = ShapeType::kMesh;
    part.path = link.name + "#part" + std::to_string(k++);
    s.mesh = std::make_shared<const MeshData>(std::move(part));
    out.push_back(std::move(s));
  }
  return out.empty() ? link.collisions : out;
}

}  // namespace

ProxySource apply_proxy_source(Model& model, ProxySource source, int threads,
                               const ConvexDecompositionOptions& options) {
  if (source == ProxySource::kAuto) {
    std::string why;
    source = try_load_default_acm(model, why, CollisionMode::kProxy) ? ProxySource::kPublished : ProxySource::kDecomposed;
  }
  if (source == ProxySource::kPublished) return source;
  const std::size_t n = model.links.size();
  std::vector<std::vector<Shape>> shapes(n);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    for (std::size_t l; (l = next++) < n;) shapes[l] = decomposed_shapes(model.links[l], options);
  };
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int t = std::clamp(threads <= 0 ? hw : threads, 1, static_cast<int>(std::max<std::size_t>(n, 1)));
  std::vector<std::thread> pool;
  for (int i = 1; i < t; ++i) pool.emplace_back(work);
  work();
  for (auto& th : pool) th.join();
  for (std::size_t l = 0; l < n; ++l) model.links[l].collisions = std::move(shapes[l]);
  model.proxies = to_string(source);
  return source;
}

}  // namespace throwmap

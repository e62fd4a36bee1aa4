#include "throwmap/proxy_source.hpp"

#include <algorithm>
#include <atomic>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

namespace fs = std::filesystem;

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

// What the cached parts depend on besides the model (its hash names the file).
std::string cache_key(std::uint64_t model_hash, const ConvexDecompositionOptions& o) {
  return "throwmap-proxies-v1 model " + hash_to_hex(model_hash) + " triangles " + std::to_string(o.target_triangles) +
         " concavity " + nlohmann::json(o.concavity).dump() + " min_triangles " + std::to_string(o.min_triangles);
}

std::optional<std::vector<std::vector<Shape>>> read_cache(const fs::path& path, const Model& model,
                                                          const std::string& key) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  try {
    if (j.is_discarded() || j.at("key") != key || j.at("links").size() != model.links.size()) return std::nullopt;
    std::vector<std::vector<Shape>> out(model.links.size());
    for (std::size_t l = 0; l < model.links.size(); ++l) {
      const nlohmann::json& e = j["links"][l];
      if (e.at("name") != model.links[l].name) return std::nullopt;
      if (e.at("published").get<bool>()) {
        out[l] = model.links[l].collisions;
        continue;
      }
      int k = 0;
      for (const nlohmann::json& part : e.at("parts")) {
        auto mesh = std::make_shared<MeshData>();
        mesh->path = model.links[l].name + "#part" + std::to_string(k++);
        const auto& v = part.at("vertices");
        const auto& t = part.at("triangles");
        if (v.size() % 3 != 0 || t.size() % 3 != 0) return std::nullopt;
        for (std::size_t i = 0; i < v.size(); i += 3)
          mesh->vertices.emplace_back(v[i].get<float>(), v[i + 1].get<float>(), v[i + 2].get<float>());
        for (std::size_t i = 0; i < t.size(); i += 3) {
          const Eigen::Vector3i tri(t[i].get<int>(), t[i + 1].get<int>(), t[i + 2].get<int>());
          if (tri.minCoeff() < 0 || tri.maxCoeff() >= static_cast<int>(mesh->vertices.size())) return std::nullopt;
          mesh->triangles.push_back(tri);
        }
        Shape s;
        s.type = ShapeType::kMesh;
        s.mesh = std::move(mesh);
        out[l].push_back(std::move(s));
      }
    }
    return out;
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

void write_cache(const fs::path& path, const Model& model, const std::vector<std::vector<Shape>>& shapes,
                 const std::string& key) {
  nlohmann::json links = nlohmann::json::array();
  for (std::size_t l = 0; l < shapes.size(); ++l) {
    // A link without meshes keeps its published shapes: stored as that, not copied.
    const bool published = shapes[l].size() == model.links[l].collisions.size() &&
                           std::equal(shapes[l].begin(), shapes[l].end(), model.links[l].collisions.begin(),
                                      [](const Shape& a, const Shape& b) { return a.mesh == b.mesh && a.type == b.type; });
    nlohmann::json parts = nlohmann::json::array();
    if (!published)
      for (const Shape& s : shapes[l]) {
        nlohmann::json v = nlohmann::json::array(), t = nlohmann::json::array();
        for (const auto& p : s.mesh->vertices)
          for (int i = 0; i < 3; ++i) v.push_back(p[i]);
        for (const auto& tri : s.mesh->triangles)
          for (int i = 0; i < 3; ++i) t.push_back(tri[i]);
        parts.push_back({{"vertices", std::move(v)}, {"triangles", std::move(t)}});
      }
    links.push_back({{"name", model.links[l].name}, {"published", published}, {"parts", std::move(parts)}});
  }
  try {
    fs::create_directories(path.parent_path());
    write_file_atomic(path, nlohmann::json{{"key", key}, {"links", std::move(links)}}.dump() + "\n", "proxy cache");
  } catch (const std::exception&) {
    // A read-only cache directory only costs the next load the decomposition again.
  }
}

}  // namespace

ProxySource apply_proxy_source(Model& model, ProxySource source, int threads,
                               const ConvexDecompositionOptions& options, const fs::path& cache_dir) {
  if (source == ProxySource::kAuto) {
    std::string why;
    source = try_load_default_acm(model, why, CollisionMode::kProxy) ? ProxySource::kPublished : ProxySource::kDecomposed;
  }
  if (source == ProxySource::kPublished) return source;
  const std::size_t n = model.links.size();
  const std::uint64_t published_hash = cache_dir.empty() ? 0 : model.hash();
  const std::string key = cache_key(published_hash, options);
  const fs::path cached =
      cache_dir.empty() ? fs::path() : cache_dir / "proxies" / (hash_to_hex(published_hash) + "-decomposed.json");
  if (!cached.empty())
    if (auto shapes = read_cache(cached, model, key)) {
      for (std::size_t l = 0; l < n; ++l) model.links[l].collisions = std::move((*shapes)[l]);
      model.proxies = to_string(source);
      return source;
    }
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
  if (!cached.empty()) write_cache(cached, model, shapes, key);
  for (std::size_t l = 0; l < n; ++l) model.links[l].collisions = std::move(shapes[l]);
  model.proxies = to_string(source);
  return source;
}

}  // namespace throwmap

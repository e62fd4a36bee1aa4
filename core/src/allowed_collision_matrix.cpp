// Allowed-collision matrix: storage, adjacency, JSON files.
#include "throwmap/allowed_collision_matrix.hpp"

#include <cstdio>
#include <fstream>
#include <numeric>
#include <nlohmann/json.hpp>

#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

namespace {
constexpr AllowReason kAllReasons[] = {AllowReason::kNone,  AllowReason::kAdjacent,   AllowReason::kNever,
                                       AllowReason::kAlways, AllowReason::kNoGeometry, AllowReason::kUser,
                                       AllowReason::kDefault};

AllowReason reason_from_string(const std::string& s) {
  for (AllowReason r : kAllReasons)
    if (s == to_string(r)) return r;
  throw InputError("acm reason", "unknown reason '" + s + "'");
}
}  // namespace

const char* to_string(AllowReason r) {
  switch (r) {
    case AllowReason::kNone: return "none";
    case AllowReason::kAdjacent: return "adjacent";
    case AllowReason::kNever: return "never";
    case AllowReason::kAlways: return "always";
    case AllowReason::kNoGeometry: return "no_geometry";
    case AllowReason::kUser: return "user";
    case AllowReason::kDefault: return "default";
  }
  return "?";
}

AllowedCollisionMatrix::AllowedCollisionMatrix(int num_links)
    : n_(num_links), cells_(static_cast<std::size_t>(num_links * num_links), AllowReason::kNone) {
  TM_ASSERT(num_links >= 0);
  // A link never collides with itself.
  for (int i = 0; i < n_; ++i) cells_[static_cast<std::size_t>(i * n_ + i)] = AllowReason::kAdjacent;
}

void AllowedCollisionMatrix::set(int a, int b, AllowReason r) {
  TM_ASSERT(a >= 0 && a < n_ && b >= 0 && b < n_);
  cells_[static_cast<std::size_t>(a * n_ + b)] = r;
  cells_[static_cast<std::size_t>(b * n_ + a)] = r;
}

std::vector<std::pair<AllowReason, int>> AllowedCollisionMatrix::stats() const {
  std::vector<std::pair<AllowReason, int>> out;
  for (AllowReason r : kAllReasons) {
    int count = 0;
    for (int a = 0; a < n_; ++a)
      for (int b = a + 1; b < n_; ++b) count += reason(a, b) == r ? 1 : 0;
    out.emplace_back(r, count);
  }
  return out;
}

AllowedCollisionMatrix adjacent_acm(const Model& model) {
  const int n = static_cast<int>(model.links.size());
  AllowedCollisionMatrix acm(n);
  // Rigid groups: links welded together by fixed joints (union-find).
  std::vector<int> group(static_cast<std::size_t>(n));
  std::iota(group.begin(), group.end(), 0);
  auto find = [&](int x) {
    while (group[static_cast<std::size_t>(x)] != x) x = group[static_cast<std::size_t>(x)] = group[static_cast<std::size_t>(group[static_cast<std::size_t>(x)])];
    return x;
  };
  for (const Joint& j : model.joints)
    if (!j.movable()) group[static_cast<std::size_t>(find(j.child_link))] = find(j.parent_link);
  // Groups joined by a movable joint are adjacent as wholes.
  std::vector<char> group_adjacent(static_cast<std::size_t>(n * n), 0);
  for (const Joint& j : model.joints) {
    const int a = find(j.parent_link), b = find(j.child_link);
    group_adjacent[static_cast<std::size_t>(a * n + b)] = 1;
    group_adjacent[static_cast<std::size_t>(b * n + a)] = 1;
  }
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b) {
      const int ga = find(a), gb = find(b);
      if (ga == gb || group_adjacent[static_cast<std::size_t>(ga * n + gb)]) acm.set(a, b, AllowReason::kAdjacent);
    }
  acm.model_hash = model.collision_hash();
  return acm;
}

std::string hash_to_hex(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

namespace {
std::uint64_t hash_from_json(const nlohmann::json& j) {
  if (j.is_number_unsigned()) return j.get<std::uint64_t>();
  if (j.is_string()) {
    const std::string s = j.get<std::string>();
    std::size_t used = 0;
    try {
      const unsigned long long v = std::stoull(s, &used, 16);
      if (used == s.size() && !s.empty()) return v;
    } catch (const std::exception&) {
    }
  }
  throw InputError("acm model_hash", "expected 16 hex digits");
}
}  // namespace

std::string acm_to_json(const AllowedCollisionMatrix& acm, const Model& model) {
  using nlohmann::json;
  TM_ASSERT(acm.size() == static_cast<int>(model.links.size()));
  json pairs = json::array();
  for (int a = 0; a < acm.size(); ++a)
    for (int b = a + 1; b < acm.size(); ++b)
      if (acm.allowed(a, b))
        pairs.push_back({{"a", model.links[static_cast<std::size_t>(a)].name},
                         {"b", model.links[static_cast<std::size_t>(b)].name},
                         {"reason", to_string(acm.reason(a, b))}});
  json stats = json::object();
  for (const auto& [r, count] : acm.stats()) stats[to_string(r)] = count;
  const json out{{"model", model.name},
                 {"model_hash", hash_to_hex(acm.model_hash != 0 ? acm.model_hash : model.collision_hash())},
                 {"seed", acm.seed},
                 {"samples", acm.samples},
                 {"mode", acm.mode},
                 {"inflation", acm.inflation},
                 {"stats", stats},
                 {"pairs", pairs}};
  return out.dump(1);
}

void save_acm(const AllowedCollisionMatrix& acm, const Model& model, const std::filesystem::path& path) {
  // Atomic: the server loads this file at start and a torn one would make it fall back.
  write_file_atomic(path, acm_to_json(acm, model) + '\n', "acm");
}

AllowedCollisionMatrix load_acm(const Model& model, const std::filesystem::path& path, std::uint64_t expect_hash) {
  using nlohmann::json;
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError("acm", "cannot open '" + path.string() + "'");
  json j;
  try {
    j = json::parse(file);
  } catch (const json::exception& e) {
    throw InputError("acm", "'" + path.string() + "' is not valid JSON: " + e.what());
  }
  try {
    AllowedCollisionMatrix acm(static_cast<int>(model.links.size()));
    acm.model_hash = hash_from_json(j.at("model_hash"));
    if (expect_hash != 0 && acm.model_hash != expect_hash)
      throw InputError("acm model_hash", "file '" + path.string() + "' is for model " + hash_to_hex(acm.model_hash) +
                                             ", not " + hash_to_hex(expect_hash));
    acm.seed = j.value("seed", std::uint64_t{0});
    acm.samples = j.value("samples", std::uint64_t{0});
    acm.mode = j.value("mode", std::string{});
    acm.inflation = j.value("inflation", 0.0);
    for (const json& p : j.at("pairs")) {
      const std::string na = p.at("a").get<std::string>(), nb = p.at("b").get<std::string>();
      const auto a = model.find_link(na), b = model.find_link(nb);
      if (!a) throw InputError("acm pair", "unknown link '" + na + "'");
      if (!b) throw InputError("acm pair", "unknown link '" + nb + "'");
      acm.set(*a, *b, reason_from_string(p.at("reason").get<std::string>()));
    }
    return acm;
  } catch (const json::exception& e) {
    throw InputError("acm", "'" + path.string() + "': " + e.what());
  }
}

std::filesystem::path default_acm_path(const Model& model, CollisionMode mode) {
  // Shells and proxies overlap in different places (the Torso and Head shells always
  // touch), so each mode has its own sampled matrix.
  return std::filesystem::path(model.source_path).parent_path() /
         (mode == CollisionMode::kMesh ? "acm_mesh.json" : "acm.json");
}

std::optional<AllowedCollisionMatrix> try_load_default_acm(const Model& model, std::string& why, CollisionMode mode) {
  const auto path = default_acm_path(model, mode);
  std::error_code ec;
  if (model.source_path.empty() || !std::filesystem::exists(path, ec)) {
    why = "no ACM file at '" + path.string() + "'";
    return std::nullopt;
  }
  try {
    return load_acm(model, path, model.collision_hash());
  } catch (const InputError& e) {
    why = e.what();
    return std::nullopt;
  }
}

AllowedCollisionMatrix load_default_acm(const Model& model, CollisionMode mode) {
  std::string why;
  auto acm = try_load_default_acm(model, why, mode);
  if (!acm) throw InputError("acm", why);
  return std::move(*acm);
}

}  // namespace throwmap

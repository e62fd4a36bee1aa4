#include "throwmap/srm_cache.hpp"

#include "throwmap/error.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap {

SrmCache::SrmCache(std::filesystem::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec || !std::filesystem::is_directory(dir_))
    throw InputError("cache_dir", std::string("cannot create directory '").append(dir_.string()).append("'").append(
                                      ec ? ": " + ec.message() : std::string()));
}

std::filesystem::path SrmCache::path_for(const SrmHeader& header) const {
  return dir_ / (hash_to_hex(header.request_key()) + ".srm");
}

std::optional<SparseReachableMap> SrmCache::find(const SrmHeader& header, std::string* why) const {
  const auto path = path_for(header);
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  try {
    SparseReachableMap map = load_srm(path);
    if (!map.header.same_request(header)) {
      if (why) *why = std::string("'").append(path.string()).append("' holds a different request (key collision)");
      return std::nullopt;
    }
    return map;
  } catch (const InputError& e) {
    // A damaged entry is a miss: the caller rebuilds and overwrites it.
    if (why) *why = e.what();
    return std::nullopt;
  }
}

std::filesystem::path SrmCache::store(const SparseReachableMap& map) const {
  const auto path = path_for(map.header);
  save_srm(map, path);
  return path;
}

SparseReachableMap build_srm_cached(const CollisionWorld& world, const SrmRequest& request, const SrmCache& cache,
                                    const SrmBuildOptions& options, SrmStats* stats, bool* hit) {
  const SrmHeader header = make_srm_header(world, request);
  if (auto cached = cache.find(header)) {
    if (hit) *hit = true;
    if (stats) {
      *stats = SrmStats{};
      stats->tried = cached->tried();
      stats->kept = cached->size();
      stats->rejected_collision = cached->rejected_collision;
    }
    return std::move(*cached);
  }
  if (hit) *hit = false;
  SparseReachableMap map = build_srm(world, request, options, stats);
  cache.store(map);
  return map;
}

}  // namespace throwmap

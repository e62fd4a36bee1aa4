// A directory of maps keyed by their canonical request (like OpenRAVE's reachability
// database): DIR/<request_key hex>.srm. The same request never samples twice.
#pragma once

#include <filesystem>
#include <optional>
#include <string>

#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap {

class SrmCache {
 public:
  // Creates the directory when missing (InputError when that fails).
  explicit SrmCache(std::filesystem::path dir);
  const std::filesystem::path& dir() const { return dir_; }
  std::filesystem::path path_for(const SrmHeader& header) const;

  // The cached map for this header; nullopt when absent, unreadable or for another
  // request (a hash collision). `why` (optional) says why an existing file was passed over.
  std::optional<SparseReachableMap> find(const SrmHeader& header, std::string* why = nullptr) const;
  // Atomic write; returns the path written.
  std::filesystem::path store(const SparseReachableMap& map) const;

 private:
  std::filesystem::path dir_;
};

// find(), else build_srm() and store(). `hit` tells which happened.
SparseReachableMap build_srm_cached(const CollisionWorld& world, const SrmRequest& request, const SrmCache& cache,
                                    const SrmBuildOptions& options = {}, SrmStats* stats = nullptr,
                                    bool* hit = nullptr);

}  // namespace throwmap

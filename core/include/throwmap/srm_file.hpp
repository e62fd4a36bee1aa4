// The .srm file: a versioned little-endian binary format (see docs/srm_format.md).
// Written atomically (temporary file in the same directory + rename); a truncated,
// corrupted or foreign file throws InputError naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>

#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap {

inline constexpr std::uint32_t kSrmFormatVersion = 1;

// The whole file as bytes, and back (InputError on any inconsistency; `what` names the
// source in messages).
std::string serialize_srm(const SparseReachableMap& map);
SparseReachableMap deserialize_srm(const std::string& bytes, const std::string& what = "srm data");

void save_srm(const SparseReachableMap& map, const std::filesystem::path& path);
SparseReachableMap load_srm(const std::filesystem::path& path);

// Header and counts only (the payload is not read, nor its checksum verified).
struct SrmFileInfo {
  SrmHeader header;
  std::uint64_t kept = 0;
  std::uint64_t rejected_collision = 0;
  std::uint64_t file_bytes = 0;
};
SrmFileInfo read_srm_info(const std::filesystem::path& path);

}  // namespace throwmap

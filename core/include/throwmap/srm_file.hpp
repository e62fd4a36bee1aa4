// The .srm file: a versioned little-endian binary format (see docs/srm_format.md).
// Written atomically (temporary file in the same directory + rename); a truncated,
// corrupted or foreign file throws InputError naming the file and what is wrong.
#pragma once

#include <cstdint>
#include <cstdio>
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

// A map on disk read a piece at a time, for exports of maps too big to hold decoded (a
// 5M-sample map is 200 MB): opening it checks what load_srm checks (prefix, header, size,
// and the payload checksum, in one streaming pass that holds 1 MiB), so every row read
// after is from a whole, uncorrupted file. One reader per thread.
class SrmFileReader {
 public:
  explicit SrmFileReader(const std::filesystem::path& path);  // InputError as load_srm
  ~SrmFileReader();
  SrmFileReader(const SrmFileReader&) = delete;
  SrmFileReader& operator=(const SrmFileReader&) = delete;

  const SrmFileInfo& info() const { return info_; }
  std::uint64_t size() const { return info_.kept; }
  // A map with the file's header and its rows [begin, begin + n) (clamped to the end):
  // what srm_csv and the other exports take, a piece of the whole.
  SparseReachableMap rows(std::uint64_t begin, std::uint64_t n);

 private:
  void read_at(std::uint64_t offset, void* out, std::size_t bytes);
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  SrmFileInfo info_;
  std::uint64_t payload_offset_ = 0;
};

}  // namespace throwmap

// Private helpers shared by the srm_*.cpp files.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>

namespace throwmap::srm_detail {

static_assert(std::endian::native == std::endian::little, "the .srm format and its hashes assume little endian");

// FNV-1a 64 over bytes (stable across platforms: fields are fed in a fixed order).
struct Fnv {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  void bytes(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= 0x100000001b3ULL;
    }
  }
  void u64(std::uint64_t v) { bytes(&v, sizeof v); }
  void f64(double v) {
    if (v == 0.0) v = 0.0;  // +0 and -0 alike
    bytes(&v, sizeof v);
  }
  void str(std::string_view s) {
    u64(s.size());
    bytes(s.data(), s.size());
  }
};

// Payload checksum: FNV-style multiply-xor over 8-byte words (about 8x faster than
// byte-wise FNV on 40 MB payloads), tail bytes folded in, length mixed last.
inline std::uint64_t payload_checksum(const char* data, std::size_t n) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  std::size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    std::uint64_t w;
    std::memcpy(&w, data + i, 8);
    h = (h ^ w) * 0x100000001b3ULL;
    h ^= h >> 29;
  }
  for (; i < n; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 0x100000001b3ULL;
  h ^= n;
  h *= 0x9E3779B97F4A7C15ULL;
  return h ^ (h >> 31);
}

}  // namespace throwmap::srm_detail

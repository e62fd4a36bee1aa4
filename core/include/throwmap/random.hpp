// Counter-based random numbers: stream (seed, index) -> the same values on every
// platform, thread count and chunking. Every random process in throwmap draws sample i
// from SampleRng(seed, i), so parallel runs reproduce serial ones bit for bit.
#pragma once

#include <cstdint>

namespace throwmap {

// SplitMix64 (Steele, Lea, Flood 2014): one 64-bit state, full period, passes BigCrush.
inline std::uint64_t splitmix64(std::uint64_t& state) {
  std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
  return z ^ (z >> 31);
}

class SampleRng {
 public:
  SampleRng(std::uint64_t seed, std::uint64_t index) : state_(seed) {
    // Decorrelate neighbouring (seed, index) streams by mixing both through SplitMix.
    std::uint64_t s = seed ^ 0xD1B54A32D192ED03ULL;
    state_ = splitmix64(s) ^ (index * 0x9E3779B97F4A7C15ULL);
    splitmix64(state_);
  }
  std::uint64_t next_u64() { return splitmix64(state_); }
  // Uniform in [0, 1): the top 53 bits as a double (exact, no libstdc++ distribution).
  double uniform01() { return static_cast<double>(next_u64() >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform01(); }
  // Standard normal by Box-Muller (deterministic; the second value is discarded).
  double normal();

 private:
  std::uint64_t state_;
};

}  // namespace throwmap

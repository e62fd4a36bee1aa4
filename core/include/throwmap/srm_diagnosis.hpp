// Why a map is empty or nearly so (issue 13): the link pairs that reject most samples,
// found by re-drawing configurations of the map's active joints (over its static ones)
// and counting every colliding pair, so an over-wide proxy or a missing ACM entry is named.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "throwmap/collision_world.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap {

struct PairRejections {
  std::string a, b;          // link names
  std::uint64_t samples = 0;  // probes in which this pair collided
};

// Below this share of kept samples a map is degenerate (a warning, not an error).
inline constexpr double kDegenerateKeptShare = 0.01;
bool srm_degenerate(const SparseReachableMap& map);

// `probes` uniform draws (SampleRng(seed, i)) of the map's active ranges; the pairs in
// collision, most frequent first (at most `top`).
std::vector<PairRejections> srm_rejecting_pairs(const CollisionWorld& world, const SparseReachableMap& map,
                                                int probes = 500, std::uint64_t seed = 1, std::size_t top = 5);

// The warning text: kept share and the pairs ("chest-r_upper_arm_link in 100% of probes").
// Empty when the map is not degenerate.
std::vector<std::string> srm_warnings(const CollisionWorld& world, const SparseReachableMap& map);

}  // namespace throwmap

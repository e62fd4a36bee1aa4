// Finding never- and always-colliding link pairs by sampling, like MoveIt's setup
// assistant. Samples are uniform in the joint limits (continuous joints: [-pi, pi]).
#pragma once

#include <cstdint>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

struct AcmSampleStats {
  std::uint64_t samples = 0;
  // Per checked pair (adjacent pairs excluded): how many samples collided, and how many
  // came within `near_margin` (colliding included).
  std::vector<std::pair<int, int>> pairs;
  std::vector<std::uint64_t> colliding;
  std::vector<std::uint64_t> near;
};

// Starts from adjacent_acm(model) (plus kNoGeometry for links without geometry in
// options.mode), then samples `samples` configurations. A pair is
//   kAlways when it collided in every sample;
//   kNever  when it never came closer than `near_margin` [m] in any sample. Being in
//           collision is not enough: a pair that only grazes rarely would be sampled as
//           "never" and then silently unchecked, so near misses keep it checked;
//   kDefault when it collides at the home pose and in at least half of the samples
//           (MoveIt's "default" reason, narrowed: overlapping proxies of neighbouring
//           links, e.g. a hip cylinder and the hip-roll cylinder; a wrist that merely rests
//           against the thigh at zero but is free in most samples stays checked).
// Deterministic for (samples, seed) whatever `threads` is: sample i draws from its own
// SampleRng(seed, i) stream (random.hpp), and the per-pair counts are integer sums.
// threads <= 0: all cores. Throws InputError when samples == 0.
AllowedCollisionMatrix sample_acm(const Model& model, const CollisionOptions& options, std::uint64_t samples,
                                  std::uint64_t seed, int threads, double near_margin = 0.01,
                                  AcmSampleStats* stats = nullptr);

// Uniform configuration for sample `index` of the stream `seed` (the one sample_acm uses).
VecX sample_configuration(const Model& model, std::uint64_t seed, std::uint64_t index);

}  // namespace throwmap

// Sampling never/always-colliding link pairs (MoveIt setup-assistant style).
#include "throwmap/acm_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <thread>

#include "collision_world_impl.hpp"
#include "throwmap/error.hpp"
#include "throwmap/random.hpp"

namespace throwmap {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

VecX sample_configuration(const Model& model, std::uint64_t seed, std::uint64_t index) {
  SampleRng rng(seed, index);
  VecX q(model.nq());
  for (int i = 0; i < model.nq(); ++i) {
    const Joint& j = model.q_joint(i);
    double lo = j.lower, hi = j.upper;
    if (j.type == JointType::kContinuous || !std::isfinite(lo) || !std::isfinite(hi)) {
      lo = -kPi;
      hi = kPi;
    }
    q[i] = rng.uniform(lo, hi);
  }
  return q;
}

AllowedCollisionMatrix sample_acm(const Model& model, const CollisionOptions& options, std::uint64_t samples,
                                  std::uint64_t seed, int threads, double near_margin, AcmSampleStats* stats) {
  if (samples == 0) throw InputError("samples", "must be positive");
  if (!(near_margin >= 0) || !std::isfinite(near_margin)) throw InputError("near_margin", "must be finite and >= 0");
  AllowedCollisionMatrix acm = adjacent_acm(model);
  const CollisionWorld world(model, options, acm);
  const int n = static_cast<int>(model.links.size());
  for (int a = 0; a < n; ++a)
    for (int b = a + 1; b < n; ++b)
      if (!acm.allowed(a, b) && (!world.link_has_geometry(a) || !world.link_has_geometry(b)))
        acm.set(a, b, AllowReason::kNoGeometry);

  const auto& pairs = world.checked_pairs();
  const std::size_t np = pairs.size();
  unsigned nt = threads > 0 ? static_cast<unsigned>(threads) : std::max(1u, std::thread::hardware_concurrency());
  nt = static_cast<unsigned>(std::min<std::uint64_t>(nt, samples));
  std::vector<std::vector<std::uint64_t>> colliding(nt, std::vector<std::uint64_t>(np, 0));
  std::vector<std::vector<std::uint64_t>> near(nt, std::vector<std::uint64_t>(np, 0));
  auto work = [&](unsigned t) {
    CollisionScratch scratch(world);
    CollisionScratch::Impl& s = scratch.impl();
    // Strided split: sample i always draws the same q, whichever thread takes it.
    for (std::uint64_t i = t; i < samples; i += nt) {
      collision_prepare(world.impl(), sample_configuration(model, seed, i), s);
      for (std::size_t p = 0; p < np; ++p) {
        const double d = collision_pair_distance(world.impl(), static_cast<int>(p), near_margin, s);
        if (d < near_margin) ++near[t][p];
        if (d < 0) ++colliding[t][p];
      }
    }
  };
  std::vector<char> at_home(np, 0);
  {
    CollisionScratch scratch(world);
    collision_prepare(world.impl(), model.home_configuration(), scratch.impl());
    for (std::size_t p = 0; p < np; ++p) {
      double depth = 0;
      at_home[p] = collision_pair(world.impl(), static_cast<int>(p), false, scratch.impl(), depth) ? 1 : 0;
    }
  }
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < nt; ++t) pool.emplace_back(work, t);
  work(0);
  for (auto& th : pool) th.join();

  AcmSampleStats local;
  local.samples = samples;
  local.pairs = pairs;
  local.colliding.assign(np, 0);
  local.near.assign(np, 0);
  for (unsigned t = 0; t < nt; ++t)
    for (std::size_t p = 0; p < np; ++p) {
      local.colliding[p] += colliding[t][p];
      local.near[p] += near[t][p];
    }
  for (std::size_t p = 0; p < np; ++p) {
    const auto [a, b] = pairs[p];
    if (local.colliding[p] == samples) acm.set(a, b, AllowReason::kAlways);
    else if (local.near[p] == 0) acm.set(a, b, AllowReason::kNever);
    else if (at_home[p] && 2 * local.colliding[p] >= samples) acm.set(a, b, AllowReason::kDefault);
  }
  acm.seed = seed;
  acm.samples = samples;
  acm.mode = to_string(options.mode);
  acm.inflation = options.inflation;
  acm.model_hash = model.collision_hash();
  if (stats) *stats = std::move(local);
  return acm;
}

}  // namespace throwmap

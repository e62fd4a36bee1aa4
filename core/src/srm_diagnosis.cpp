#include "throwmap/srm_diagnosis.hpp"

#include <algorithm>
#include <cstdio>
#include <map>

#include "throwmap/random.hpp"

namespace throwmap {

bool srm_degenerate(const SparseReachableMap& map) {
  return map.tried() > 0 &&
         static_cast<double>(map.size()) < kDegenerateKeptShare * static_cast<double>(map.tried());
}

std::vector<PairRejections> srm_rejecting_pairs(const CollisionWorld& world, const SparseReachableMap& map, int probes,
                                                std::uint64_t seed, std::size_t top) {
  const Model& model = world.model();
  const SrmBinding binding = bind_srm(model, map.header);
  CollisionScratch scratch(world);
  std::map<std::pair<int, int>, std::uint64_t> count;
  for (int i = 0; i < probes; ++i) {
    SampleRng rng(seed, static_cast<std::uint64_t>(i));
    VecX q = binding.q_template;
    for (std::size_t k = 0; k < map.header.active.size(); ++k)
      q[binding.active_q[k]] = rng.uniform(map.header.active[k].lower, map.header.active[k].upper);
    for (const LinkPairContact& c : world.check(q, scratch).contacts) ++count[{c.link_a, c.link_b}];
  }
  std::vector<PairRejections> out;
  for (const auto& [pair, n] : count)
    out.push_back({model.links[static_cast<std::size_t>(pair.first)].name,
                   model.links[static_cast<std::size_t>(pair.second)].name, n});
  std::stable_sort(out.begin(), out.end(), [](const auto& x, const auto& y) { return x.samples > y.samples; });
  if (out.size() > top) out.resize(top);
  return out;
}

std::vector<std::string> srm_warnings(const CollisionWorld& world, const SparseReachableMap& map) {
  if (!srm_degenerate(map)) return {};
  constexpr int kProbes = 500;
  char head[160];
  std::snprintf(head, sizeof head, "%zu of %llu samples kept (%.3g%%, below %.0f%%): the map is %s", map.size(),
                static_cast<unsigned long long>(map.tried()),
                100.0 * static_cast<double>(map.size()) / static_cast<double>(map.tried()), 100 * kDegenerateKeptShare,
                map.size() == 0 ? "empty" : "degenerate");
  std::vector<std::string> out{head};
  const auto pairs = srm_rejecting_pairs(world, map, kProbes);
  if (pairs.empty()) return out;
  std::string s = "the pairs that rejected most of " + std::to_string(kProbes) + " probes:";
  for (const PairRejections& p : pairs) {
    char part[64];
    std::snprintf(part, sizeof part, " (%.0f%%)", 100.0 * static_cast<double>(p.samples) / kProbes);
    s += " " + p.a + "-" + p.b + part;
  }
  out.push_back(s + "; allow them in the ACM (--acm, `throwmap model acm`) or check their proxies (`throwmap model check`)");
  return out;
}

}  // namespace throwmap

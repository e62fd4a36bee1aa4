// Why a map is empty: the degenerate rule at its 1 % boundary, and the rejecting pairs
// against an independent count (Bullet's own btCollisionWorld, check_reference) over the
// same probe poses.
#include "throwmap/srm_diagnosis.hpp"

#include <gtest/gtest.h>

#include <map>

#include "srm_test_arm.hpp"
#include "throwmap/random.hpp"

namespace throwmap {
namespace {

SparseReachableMap counted_map(std::uint64_t tried, std::uint64_t kept) {
  SparseReachableMap map = build_srm(test::srm_arm().world, test::srm_arm_request(200, 3));
  map.header.samples = tried;
  map.p_BE.assign(3 * kept, 0.0f);
  map.q_active.assign(map.header.dof() * kept, 0.0f);
  map.rejected_collision = tried - kept;
  return map;
}

TEST(SrmDiagnosis, DegenerateBelowOnePercentKept) {
  EXPECT_TRUE(srm_degenerate(counted_map(1000, 0)));
  EXPECT_TRUE(srm_degenerate(counted_map(1000, 9)));
  EXPECT_FALSE(srm_degenerate(counted_map(1000, 10)));  // exactly 1 %: kept
  EXPECT_FALSE(srm_degenerate(counted_map(1000, 1000)));
  EXPECT_TRUE(srm_warnings(test::srm_arm().world, counted_map(1000, 10)).empty());
}

TEST(SrmDiagnosis, RejectingPairsMatchBulletsOwnWorldOnTheSameProbes) {
  const auto& arm = test::srm_arm();
  const SparseReachableMap map = build_srm(arm.world, test::srm_arm_request(200, 3));
  constexpr int kProbes = 300;
  const auto pairs = srm_rejecting_pairs(arm.world, map, kProbes, 11, 100);
  // The oracle: the same draws (SampleRng(11, i) over the active ranges, in header order),
  // judged by a real btCollisionWorld.
  const SrmBinding binding = bind_srm(arm.model, map.header);
  CollisionScratch scratch(arm.world);
  std::map<std::pair<std::string, std::string>, std::uint64_t> oracle;
  for (int i = 0; i < kProbes; ++i) {
    SampleRng rng(11, static_cast<std::uint64_t>(i));
    VecX q = binding.q_template;
    for (std::size_t k = 0; k < map.header.active.size(); ++k)
      q[binding.active_q[k]] = rng.uniform(map.header.active[k].lower, map.header.active[k].upper);
    for (const auto& c : arm.world.check_reference(q, scratch).contacts)
      ++oracle[{arm.model.links[static_cast<std::size_t>(c.link_a)].name,
                arm.model.links[static_cast<std::size_t>(c.link_b)].name}];
  }
  ASSERT_FALSE(oracle.empty());  // the test arm swings into its torso
  ASSERT_EQ(pairs.size(), oracle.size());
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const auto it = oracle.find({pairs[k].a, pairs[k].b});
    ASSERT_NE(it, oracle.end()) << pairs[k].a << "-" << pairs[k].b;
    // A pose within the 1 mm margin's effect may be judged apart by one of them.
    EXPECT_NEAR(static_cast<double>(pairs[k].samples), static_cast<double>(it->second), 0.02 * kProbes)
        << pairs[k].a << "-" << pairs[k].b;
    if (k > 0) {
      EXPECT_GE(pairs[k - 1].samples, pairs[k].samples);  // most frequent first
    }
  }
  EXPECT_EQ(srm_rejecting_pairs(arm.world, map, kProbes, 11, 1).size(), 1u);  // `top`
}

TEST(SrmDiagnosis, AnEmptyMapIsNamedEmptyWithItsPairs) {
  const auto w = srm_warnings(test::srm_arm().world, counted_map(1000, 0));
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("0 of 1000 samples kept"), std::string::npos) << w[0];
  EXPECT_NE(w[0].find("empty"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("torso"), std::string::npos) << w[1];
}

}  // namespace
}  // namespace throwmap

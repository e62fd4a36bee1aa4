#include "throwmap/acm_sampler.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

const Model& arm() {
  static const Model model = load_model(test::data_dir() / "three_link_arm.urdf");
  return model;
}

void expect_same(const AllowedCollisionMatrix& a, const AllowedCollisionMatrix& b) {
  ASSERT_EQ(a.size(), b.size());
  for (int i = 0; i < a.size(); ++i)
    for (int j = 0; j < a.size(); ++j) EXPECT_EQ(a.reason(i, j), b.reason(i, j)) << i << " " << j;
}

TEST(AcmSampler, ConfigurationsAreDeterministicAndWithinLimits) {
  const Model& m = arm();
  for (std::uint64_t i = 0; i < 200; ++i) {
    const VecX q = sample_configuration(m, 3, i);
    EXPECT_TRUE(m.within_limits(q));
    EXPECT_EQ(q, sample_configuration(m, 3, i));
  }
  EXPECT_NE(sample_configuration(m, 3, 0), sample_configuration(m, 4, 0));
}

TEST(AcmSampler, DeterministicAcrossThreadCounts) {
  const Model& m = arm();
  AcmSampleStats s1, s2;
  const AllowedCollisionMatrix a = sample_acm(m, {}, 3000, 17, 1, 0.01, &s1);
  const AllowedCollisionMatrix b = sample_acm(m, {}, 3000, 17, 2, 0.01, &s2);
  expect_same(a, b);
  EXPECT_EQ(s1.colliding, s2.colliding);
  EXPECT_EQ(s1.near, s2.near);
  EXPECT_EQ(a.seed, 17u);
  EXPECT_EQ(a.samples, 3000u);
  EXPECT_EQ(a.mode, "proxy");
  EXPECT_EQ(a.model_hash, m.hash());
}

TEST(AcmSampler, HuboDeterministicAcrossThreadCounts) {
  const Model m = load_model(test::hubo_urdf());
  AcmSampleStats s1, s2;
  const AllowedCollisionMatrix a = sample_acm(m, {}, 400, 1, 1, 0.01, &s1);
  const AllowedCollisionMatrix b = sample_acm(m, {}, 400, 1, 2, 0.01, &s2);
  expect_same(a, b);
  EXPECT_EQ(s1.colliding, s2.colliding);
}

TEST(AcmSampler, ClassifiesArmPairs) {
  const Model& m = arm();
  AcmSampleStats stats;
  const AllowedCollisionMatrix acm = sample_acm(m, {}, 5000, 1, 2, 0.01, &stats);
  const int base = *m.find_link("base"), link2 = *m.find_link("link2"), tool = *m.find_link("tool");
  // link2 sweeps down into the box for j2 near +-pi/2: sometimes, not always.
  EXPECT_EQ(acm.reason(base, link2), AllowReason::kNone);
  EXPECT_EQ(acm.reason(base, tool), AllowReason::kNoGeometry);
  for (std::size_t p = 0; p < stats.pairs.size(); ++p) {
    EXPECT_LE(stats.colliding[p], stats.near[p]);
    const auto [a, b] = stats.pairs[p];
    if (stats.near[p] == 0) {
      EXPECT_EQ(acm.reason(a, b), AllowReason::kNever);
    }
  }
}

TEST(AcmSampler, AlwaysCollidingPair) {
  // Two boxes that overlap whatever the joints do: b rotates about its own centre inside a.
  const Model m = load_model_from_string(R"(<?xml version="1.0"?>
<robot name="always">
  <link name="a"><collision><geometry><box size="0.4 0.4 0.4"/></geometry></collision></link>
  <link name="mid"/>
  <link name="b"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
  <link name="far"><collision><origin xyz="0 0 5"/><geometry><sphere radius="0.1"/></geometry></collision></link>
  <joint name="j1" type="revolute"><parent link="a"/><child link="mid"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j2" type="revolute"><parent link="mid"/><child link="b"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="j3" type="revolute"><parent link="b"/><child link="far"/><axis xyz="1 0 0"/>
    <limit lower="-0.1" upper="0.1" effort="1" velocity="1"/></joint>
</robot>)",
                                         test::data_dir());
  const AllowedCollisionMatrix acm = sample_acm(m, {}, 500, 2, 2);
  EXPECT_EQ(acm.reason(*m.find_link("a"), *m.find_link("b")), AllowReason::kAlways);
  EXPECT_EQ(acm.reason(*m.find_link("a"), *m.find_link("far")), AllowReason::kNever);
}

TEST(AcmSampler, ZeroSamplesIsAnInputError) { EXPECT_THROW(sample_acm(arm(), {}, 0, 1, 1), InputError); }

}  // namespace
}  // namespace throwmap

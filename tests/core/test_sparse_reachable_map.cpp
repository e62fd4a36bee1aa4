#include "throwmap/sparse_reachable_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "srm_test_arm.hpp"
#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap {
namespace {

using test::srm_arm;
using test::srm_arm_request;

SparseReachableMap build(const SrmRequest& r, int threads, SrmStats* stats = nullptr) {
  SrmBuildOptions o;
  o.threads = threads;
  return build_srm(srm_arm().world, r, o, stats);
}

TEST(SparseReachableMap, HeaderIsCanonical) {
  const SrmHeader h = make_srm_header(srm_arm().world, srm_arm_request());
  ASSERT_EQ(h.dof(), 3u);  // default: the chain's movable joints, base to tip
  EXPECT_EQ(h.active[0].name, "r1");
  EXPECT_EQ(h.active[1].name, "r2");
  EXPECT_EQ(h.active[2].name, "r3");
  EXPECT_DOUBLE_EQ(h.active[2].lower, -2.5);
  ASSERT_EQ(h.static_joints.size(), 1u);
  EXPECT_EQ(h.static_joints[0].name, "l1");
  EXPECT_EQ(h.static_joints[0].value, 0.0);
  EXPECT_EQ(h.model_hash, srm_arm().model.hash());
  EXPECT_EQ(h.mode, CollisionMode::kProxy);
  EXPECT_DOUBLE_EQ(h.inflation, 0.05);

  SrmRequest r = srm_arm_request();
  EXPECT_EQ(make_srm_header(srm_arm().world, r).request_key(), h.request_key());
  r.seed = 8;
  EXPECT_NE(make_srm_header(srm_arm().world, r).request_key(), h.request_key());
  r = srm_arm_request();
  r.static_values["l1"] = 0.5;
  EXPECT_NE(make_srm_header(srm_arm().world, r).request_key(), h.request_key());
}

TEST(SparseReachableMap, SameBytesWhateverTheThreadCount) {
  const SrmRequest r = srm_arm_request(30000, 11);
  const std::string one = serialize_srm(build(r, 1));
  EXPECT_EQ(serialize_srm(build(r, 2)), one);
  EXPECT_EQ(serialize_srm(build(r, 3)), one);
}

TEST(SparseReachableMap, StatsAddUp) {
  SrmStats stats;
  const SparseReachableMap map = build(srm_arm_request(20000), 2, &stats);
  EXPECT_EQ(stats.tried, 20000u);
  EXPECT_EQ(stats.kept, map.size());
  EXPECT_EQ(stats.kept + stats.rejected_collision, stats.tried);
  EXPECT_EQ(map.rejected_collision, stats.rejected_collision);
  // The arm can swing into the torso: some samples collide, most do not.
  EXPECT_GT(stats.rejected_collision, 100u);
  EXPECT_GT(stats.kept, 10000u);
  EXPECT_GT(stats.seconds, 0.0);
  EXPECT_EQ(map.q_active.size(), map.size() * 3);
}

// Paper II-B: the SRM is exactly the collision-free samples, each stored with the joint
// values that reach it. Re-check every stored pose, and re-draw every sample.
TEST(SparseReachableMap, IsExactlyTheCollisionFreeSamples) {
  const auto& arm = srm_arm();
  const SparseReachableMap map = build(srm_arm_request(5000, 3), 2);
  const SrmBinding binding = bind_srm(arm.model, map.header);
  CollisionScratch scratch(arm.world);
  KinematicsData data(arm.model);
  std::size_t k = 0;
  VecX q = binding.q_template;
  std::vector<float> qa(map.header.dof());
  for (std::uint64_t i = 0; i < map.tried(); ++i) {
    srm_draw_sample(map.header, binding, i, q, qa.data());
    if (!arm.world.is_free(q, scratch)) continue;
    ASSERT_LT(k, map.size());
    for (std::size_t j = 0; j < qa.size(); ++j) ASSERT_EQ(map.joints(k)[j], qa[j]) << "sample " << i;
    ++k;
  }
  EXPECT_EQ(k, map.size());

  for (std::size_t s = 0; s < map.size(); ++s) {
    const VecX qs = srm_configuration(binding, map.joints(s));
    ASSERT_TRUE(arm.model.within_limits(qs, 1e-6)) << s;
    ASSERT_TRUE(arm.world.is_free(qs, scratch)) << "stored sample " << s << " collides";
    forward_kinematics(arm.model, qs, data);
    const Vec3 p = srm_point_in_base(binding, data);
    ASSERT_LT((p - map.point(s).cast<double>()).norm(), 1e-6) << s;
    const Iso3 X_BE = srm_end_effector_pose(arm.model, binding, map.joints(s), data);
    ASSERT_LT((X_BE.translation() - p).norm(), 1e-9);
  }
}

// The Bullet oracle counts the convex margin as contact (grows shapes by it), so a
// stored pose may touch there by at most about twice the margin.
TEST(SparseReachableMap, ReferenceCheckerAgreesOnStoredPoses) {
  const auto& arm = srm_arm();
  const SparseReachableMap map = build(srm_arm_request(400, 5), 1);
  const SrmBinding binding = bind_srm(arm.model, map.header);
  CollisionScratch scratch(arm.world);
  const double tol = 2 * arm.world.options().margin + 1e-6;
  for (std::size_t s = 0; s < map.size(); ++s) {
    const CollisionResult r = arm.world.check_reference(srm_configuration(binding, map.joints(s)), scratch);
    for (const auto& c : r.contacts) EXPECT_LE(c.depth, tol) << "sample " << s;
  }
}

TEST(SparseReachableMap, StaticJointsHoldTheirValues) {
  const auto& arm = srm_arm();
  SrmRequest r = srm_arm_request(2000);
  r.active_joints = {"r3", "r1"};
  r.static_values = {{"r2", 0.3}, {"l1", -0.5}};
  const SparseReachableMap map = build(r, 2);
  ASSERT_EQ(map.header.dof(), 2u);
  EXPECT_EQ(map.header.active[0].name, "r3");  // request order is storage order
  const SrmBinding b = bind_srm(arm.model, map.header);
  const VecX q = srm_configuration(b, map.joints(0));
  EXPECT_DOUBLE_EQ(q[*arm.model.find_q("r2")], 0.3);
  EXPECT_DOUBLE_EQ(q[*arm.model.find_q("l1")], -0.5);
}

TEST(SparseReachableMap, BadRequestsNameTheField) {
  const auto& world = srm_arm().world;
  auto field_of = [&](const SrmRequest& r) {
    try {
      make_srm_header(world, r);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  SrmRequest r = srm_arm_request();
  r.chain_base = "nope";
  EXPECT_EQ(field_of(r), "chain_base");
  r = srm_arm_request();
  r.chain_tip = "nope";
  EXPECT_EQ(field_of(r), "chain_tip");
  r = srm_arm_request();
  r.chain_base = "r_lower";
  r.chain_tip = "torso";  // not an ancestor
  EXPECT_EQ(field_of(r), "chain_base");
  r = srm_arm_request(0);
  EXPECT_EQ(field_of(r), "samples");
  r = srm_arm_request(kMaxSrmSamples + 1);
  EXPECT_EQ(field_of(r), "samples");
  r = srm_arm_request();
  r.active_joints = {"r1", "zz"};
  EXPECT_EQ(field_of(r), "active_joints");
  r.active_joints = {"r_grasp_joint"};
  EXPECT_EQ(field_of(r), "active_joints");
  r.active_joints = {"r1", "r1"};
  EXPECT_EQ(field_of(r), "active_joints");
  r = srm_arm_request();
  r.static_values = {{"r1", 0.0}};  // also active by default
  EXPECT_EQ(field_of(r), "static_values");
  r.static_values = {{"l1", 2.0}};  // outside [-1, 1]
  EXPECT_EQ(field_of(r), "static_values");
  r.static_values = {{"l1", NAN}};
  EXPECT_EQ(field_of(r), "static_values");
  r = srm_arm_request();
  r.p_TE = Vec3(0, NAN, 0);
  EXPECT_EQ(field_of(r), "p_TE");
}

TEST(SparseReachableMap, ForeignModelIsRejected) {
  const SparseReachableMap map = build(srm_arm_request(100), 1);
  SrmHeader h = map.header;
  h.model_hash ^= 1;
  EXPECT_THROW(bind_srm(srm_arm().model, h), InputError);
}

TEST(SparseReachableMap, SliceMatchesBruteForce) {
  const SparseReachableMap map = build(srm_arm_request(20000), 2);
  const auto idx = srm_slice(map, 1, -0.2, -0.15);
  std::size_t brute = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const double y = map.point(i).y();
    brute += (y >= -0.2 && y <= -0.15) ? 1 : 0;
  }
  EXPECT_EQ(idx.size(), brute);
  EXPECT_GT(brute, 0u);
  for (auto i : idx) EXPECT_TRUE(map.point(i).y() >= -0.2f && map.point(i).y() <= -0.15f);
  EXPECT_TRUE(std::is_sorted(idx.begin(), idx.end()));
  EXPECT_THROW(srm_slice(map, 3, 0, 1), InputError);
  EXPECT_THROW(srm_slice(map, 0, 1, 0), InputError);
}

TEST(SparseReachableMap, ProgressReachesTheEnd) {
  std::uint64_t last = 0;
  SrmBuildOptions o;
  o.threads = 2;
  o.progress = [&](std::uint64_t done, std::uint64_t total) {
    EXPECT_LE(done, total);
    EXPECT_GE(done, last);
    last = done;
  };
  build_srm(srm_arm().world, srm_arm_request(50000), o);
  EXPECT_EQ(last, 50000u);
}

// The shipped Hubo right arm: the paper's Fig. 2 region lies within about +-0.4 m of
// the shoulder (0, -0.2145, 0) in x and z.
TEST(SparseReachableMap, HuboRightArmIsSane) {
  ASSERT_TRUE(std::filesystem::exists(test::hubo_urdf())) << "the committed Hubo URDF is missing";
  const Model model = load_model(test::hubo_urdf());
  CollisionWorld world(model, CollisionOptions{}, load_default_acm(model));
  SrmRequest r;
  r.chain_base = "Torso";
  r.chain_tip = "rightHandGrasp";
  r.active_joints = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
  r.samples = 40000;
  r.seed = 1;
  SrmBuildOptions o;
  o.threads = 2;
  SrmStats stats;
  const SparseReachableMap map = build_srm(world, r, o, &stats);
  EXPECT_GT(map.size(), r.samples / 4);  // most of the arm's joint space is free
  EXPECT_GT(stats.rejected_collision, 0u);
  const Eigen::Vector3f shoulder(0.0f, -0.2145f, 0.0f);
  Eigen::Vector3f lo = Eigen::Vector3f::Constant(1e9f);
  Eigen::Vector3f hi = -lo;
  float reach = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3f d = map.point(i) - shoulder;
    lo = lo.cwiseMin(d);
    hi = hi.cwiseMax(d);
    reach = std::max(reach, d.norm());
  }
  EXPECT_LT(reach, 0.7f);
  EXPECT_GT(reach, 0.3f);
  for (int k : {0, 2}) {
    EXPECT_LT(lo[k], -0.25f) << k;
    EXPECT_GT(hi[k], 0.25f) << k;
  }
  // The Fig. 2 slab has samples, all inside +-0.45 m of the shoulder in x and z.
  const auto slab = srm_slice(map, 1, -0.22, -0.21);
  EXPECT_GT(slab.size(), 50u);
  for (auto i : slab) {
    const Eigen::Vector3f d = map.point(i) - shoulder;
    EXPECT_LT(std::abs(d.x()), 0.45f);
    EXPECT_LT(std::abs(d.z()), 0.45f);
  }
}

}  // namespace
}  // namespace throwmap

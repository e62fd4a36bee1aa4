// The throw planner on the Hubo right arm: the paper's preset, every command re-checked
// (limits, self-collision), the line's end-effector velocity, violation prediction, the
// moving entry, determinism and input errors.
#include <gtest/gtest.h>

#include <filesystem>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/throw_planner.hpp"

namespace throwmap {
namespace {

struct HuboPlanning {
  Model model = load_model(test::hubo_urdf());
  CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
  SparseReachableMap map;
  std::unique_ptr<SrmIndex> index;
  HuboPlanning() {
    map = test::hubo_right_arm_srm(world, 60000);
    index = std::make_unique<SrmIndex>(map, SrmIndexKind::kVoxelHash);
  }
};

const HuboPlanning* hubo() {
  if (!std::filesystem::exists(test::hubo_urdf())) return nullptr;
  static const HuboPlanning h;
  return &h;
}

#define NEED_HUBO()                                      \
  const HuboPlanning* H = hubo();                        \
  if (!H) GTEST_SKIP() << "no Hubo URDF";                \
  ThrowPlanner planner(H->world, H->map, *H->index, default_actuator_limits(H->model))

void expect_valid_commands(const HuboPlanning& H, const ThrowPlanner& planner, const ThrowPlan& p) {
  ASSERT_EQ(p.status, PlanStatus::kOk);
  ASSERT_EQ(p.q.size(), p.t.size());
  ASSERT_EQ(p.q.size(), p.phase.size());
  CollisionScratch scratch(H.world);
  for (std::size_t k = 0; k < p.q.size(); ++k) {
    EXPECT_TRUE(H.model.within_limits(p.q[k], 1e-9)) << "step " << k;
    EXPECT_TRUE(H.world.is_free(p.q[k], scratch)) << "step " << k;
    EXPECT_NEAR(p.t[k], static_cast<double>(k) * p.request.T_r, 1e-12);
    if (k > 0) {
      EXPECT_LE(static_cast<int>(p.phase[k - 1]), static_cast<int>(p.phase[k]));
    }
  }
  EXPECT_TRUE(p.q.front().isApprox(p.request.q_initial, 1e-12));
  // The velocity phase is the line, L_d(0) at line_start_step, release on the line.
  const int N = static_cast<int>(std::lround(p.request.t_e / p.request.T_r));
  ASSERT_EQ(static_cast<int>(p.line_q.size()), N + 1);
  for (int n = 0; n <= N; ++n) EXPECT_EQ(p.q[static_cast<std::size_t>(p.line_start_step + n)], p.line_q[static_cast<std::size_t>(n)]);
  EXPECT_EQ(p.release_step, p.line_start_step + p.request.release_index);
  // End-effector velocity over the line equals V_e: each point within the IK tolerance,
  // so each step's velocity within 2 tol / T_r (0.02 m/s at the defaults).
  KinematicsData d(H.model);
  const double tol = 2 * p.request.ik.tolerance / p.request.T_r + 1e-9;
  for (int n = 0; n < N; ++n) {
    forward_kinematics(H.model, p.line_q[static_cast<std::size_t>(n)], d);
    const Vec3 a = chain_point(planner.chain(), d);
    forward_kinematics(H.model, p.line_q[static_cast<std::size_t>(n) + 1], d);
    const Vec3 b = chain_point(planner.chain(), d);
    EXPECT_LE(((b - a) / p.request.T_r - p.release.V_W).norm(), tol) << "segment " << n;
  }
  // Ends at rest.
  const std::size_t M = p.q.size();
  EXPECT_TRUE(p.q[M - 1].isApprox(p.q[M - 2], 1e-12));
}

TEST(ThrowPlanner, PaperPresetMatchesThePaperAndChecksEveryCommand) {
  NEED_HUBO();
  const ThrowRequest r = paper_preset_request();
  const ThrowPlan p = planner.plan(r);
  // Paper III: 4.9 m/s at yaw 3.8 deg (tolerance 5 %, 1 deg); V_e from the preset release.
  EXPECT_NEAR(p.release.speed, 4.9, 0.05 * 4.9);
  EXPECT_NEAR(p.release.yaw * 180 / M_PI, 3.8, 1.0);
  EXPECT_NEAR(p.release.pitch * 180 / M_PI, 45.0, 1e-9);
  expect_valid_commands(*H, planner, p);
  EXPECT_EQ(p.model_hash, H->model.hash());
  EXPECT_EQ(p.request.seed, r.seed);
  // The paper's step entry needs a joint acceleration far beyond the actuators: the
  // report must say so (the robot shut RSP down for over-torque in ~10 % of trials).
  EXPECT_FALSE(p.feasible);
  bool accel_violation = false;
  for (const JointFeasibility& f : p.feasibility) accel_violation = accel_violation || !f.acceleration_ok;
  EXPECT_TRUE(accel_violation);
}

TEST(ThrowPlanner, RetargetingLandsOnTheTarget) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  const ThrowPlan paper = planner.plan(r);
  r.retarget = true;
  const ThrowPlan p = planner.plan(r);
  expect_valid_commands(*H, planner, p);
  EXPECT_LT(p.landing_miss, 0.01);
  EXPECT_GE(paper.landing_miss, p.landing_miss);
  const Vec3 hit = ballistic_position(p.p_WR_actual, p.release.V_W, p.release.flight_time, r.gravity);
  EXPECT_LT((hit - r.p_WT).norm(), 0.01);
}

TEST(ThrowPlanner, MovingEntryHasNoVelocityStep) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  r.retarget = true;
  r.entry = EntryMode::kMoving;
  r.acceleration_scale = 10;
  const ThrowPlan p = planner.plan(r);
  expect_valid_commands(*H, planner, p);
  // Up to and including the first line step the commanded accelerations stay within the
  // (scaled) TMP limits: no step in joint velocity at L_d(0).
  const ActuatorLimits& L = planner.limits();
  for (int k = 1; k <= p.line_start_step + 0; ++k) {
    for (int qi : p.chain_q) {
      const double acc = (p.q[static_cast<std::size_t>(k) + 1][qi] - 2 * p.q[static_cast<std::size_t>(k)][qi] +
                          p.q[static_cast<std::size_t>(k) - 1][qi]) / (r.T_r * r.T_r);
      EXPECT_LE(std::abs(acc), L.caps.max_acceleration[qi] * r.acceleration_scale * (1 + 1e-6) + 1e-6) << "step " << k;
    }
  }
}

TEST(ThrowPlanner, DeterministicForASeed) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  r.seed = 42;
  const ThrowPlan a = planner.plan(r), b = planner.plan(r);
  EXPECT_EQ(a.candidate, b.candidate);
  EXPECT_EQ(a.srm_sample, b.srm_sample);
  ASSERT_EQ(a.q.size(), b.q.size());
  for (std::size_t k = 0; k < a.q.size(); ++k) EXPECT_EQ(a.q[k], b.q[k]);
  int total = 0;
  for (int n : a.rejected) total += n;
  EXPECT_EQ(total + a.solutions_found, a.candidates_tried);
}

TEST(ThrowPlanner, ImpossibleRequestsAndInputErrors) {
  NEED_HUBO();
  ThrowRequest r = paper_preset_request();
  r.pitch = -40 * M_PI / 180;  // below the line to a target 0.8 m down and 3 m away
  EXPECT_EQ(planner.plan(r).status, PlanStatus::kReleaseImpossible);
  r = paper_preset_request();
  r.t_e = 0.105;
  EXPECT_THROW(planner.plan(r), InputError);
  r = paper_preset_request();
  r.d = 0;
  EXPECT_THROW(planner.plan(r), InputError);
  r = paper_preset_request();
  r.q_initial = VecX::Zero(3);
  EXPECT_THROW(planner.plan(r), InputError);
  r = paper_preset_request();
  r.release_index = 11;
  EXPECT_THROW(planner.plan(r), InputError);
  EXPECT_THROW(throw_style_from_string("lob"), InputError);
  EXPECT_THROW(entry_mode_from_string("jump"), InputError);
}

}  // namespace
}  // namespace throwmap

// Jacobian-transpose and damped-least-squares IK on a test arm and on the Hubo right arm.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_kinematics.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

// A 4-DOF arm (shoulder pitch/roll, elbow, wrist) plus an unrelated joint.
const char* kArm = R"(<robot name="arm">
  <link name="base"/><link name="s1"/><link name="s2"/><link name="fore"/><link name="hand"/><link name="other"/>
  <joint name="sp" type="revolute"><parent link="base"/><child link="s1"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="5" effort="50"/></joint>
  <joint name="sr" type="revolute"><parent link="s1"/><child link="s2"/><axis xyz="1 0 0"/>
    <limit lower="-1.5" upper="0.2" velocity="5" effort="50"/></joint>
  <joint name="el" type="revolute"><parent link="s2"/><child link="fore"/><origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/>
    <limit lower="-2.5" upper="0" velocity="5" effort="50"/></joint>
  <joint name="wr" type="revolute"><parent link="fore"/><child link="hand"/><origin xyz="0 0 -0.2"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="5" effort="50"/></joint>
  <joint name="x" type="revolute"><parent link="base"/><child link="other"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" velocity="5" effort="50"/></joint></robot>)";

VecX random_q(const Model& m, const Chain& c, std::mt19937_64& rng) {
  VecX q = m.zero_configuration();
  for (int qi : c.q_indices) {
    std::uniform_real_distribution<double> U(std::max(-2.5, m.q_joint(qi).lower), std::min(2.5, m.q_joint(qi).upper));
    q[qi] = U(rng);
  }
  return q;
}

void expect_tracks_nearby_goals(const Model& m, const Chain& c, IkMethod method, std::uint64_t seed) {
  KinematicsData d(m);
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> N(0, 0.05);
  IkOptions o;
  o.method = method;
  int converged = 0, trials = 0;
  for (int trial = 0; trial < 50; ++trial) {
    VecX q_goal = random_q(m, c, rng);
    VecX q_start = q_goal;
    for (int qi : c.q_indices) q_start[qi] = std::clamp(q_goal[qi] + N(rng), m.q_joint(qi).lower, m.q_joint(qi).upper);
    forward_kinematics(m, q_goal, d);
    const Vec3 goal = chain_point(c, d);
    const IkResult r = solve_ik(m, c, goal, q_start, o, d);
    ++trials;
    if (r.converged()) {
      ++converged;
      EXPECT_LE(r.residual, o.tolerance);
      forward_kinematics(m, r.q, d);
      EXPECT_NEAR((chain_point(c, d) - goal).norm(), r.residual, 1e-12);
    }
    EXPECT_TRUE(m.within_limits(r.q));
    for (int i = 0; i < m.nq(); ++i) {
      if (std::find(c.q_indices.begin(), c.q_indices.end(), i) == c.q_indices.end()) {
        EXPECT_EQ(r.q[i], q_start[i]);
      }
    }
  }
  // Goals 5 cm-ish (joint space) from the start, the size of one line step: all reached.
  EXPECT_GE(converged, trials * 95 / 100) << to_string(method);
}

TEST(InverseKinematics, TestArmReachesNearbyGoals) {
  const Model m = load_model_from_string(kArm, ".");
  const Chain c = make_chain(m, "base", "hand", Vec3(0.02, 0, -0.05));
  expect_tracks_nearby_goals(m, c, IkMethod::kJacobianTranspose, 1);
  expect_tracks_nearby_goals(m, c, IkMethod::kDampedLeastSquares, 2);
}

TEST(InverseKinematics, FixedGainIsThePapersUpdate) {
  const Model m = load_model_from_string(kArm, ".");
  const Chain c = make_chain(m, "base", "hand");
  KinematicsData d(m);
  VecX q0 = m.zero_configuration();
  q0[*m.find_q("sp")] = 0.3;
  q0[*m.find_q("sr")] = -0.2;
  q0[*m.find_q("el")] = -0.8;
  forward_kinematics(m, q0, d);
  const Vec3 goal = chain_point(c, d) + Vec3(0.01, 0.0, 0.005);
  const auto J = point_jacobian(m, c, d);
  const Vec3 e = goal - chain_point(c, d);
  IkOptions o;
  o.gain = 2.0;
  o.max_iterations = 1;
  const IkResult r = solve_ik(m, c, goal, q0, o, d);
  const VecX dq = 2.0 * J.transpose() * e;  // eq (17): q_1 = q_0 + k J^T e
  for (int k = 0; k < c.dof(); ++k) EXPECT_NEAR(r.q[c.q_indices[static_cast<std::size_t>(k)]] - q0[c.q_indices[static_cast<std::size_t>(k)]], dq[k], 1e-15);
  EXPECT_EQ(r.iterations, 1);
  EXPECT_EQ(r.status, IkStatus::kMaxIterations);
  o.max_iterations = 1000;
  EXPECT_TRUE(solve_ik(m, c, goal, q0, o, d).converged());
}

TEST(InverseKinematics, UnreachableGoalsFailAndRespectLimits) {
  const Model m = load_model_from_string(kArm, ".");
  const Chain c = make_chain(m, "base", "hand");
  KinematicsData d(m);
  for (IkMethod method : {IkMethod::kJacobianTranspose, IkMethod::kDampedLeastSquares}) {
    IkOptions o;
    o.method = method;
    const IkResult far = solve_ik(m, c, Vec3(2, 0, 0), m.zero_configuration(), o, d);
    EXPECT_FALSE(far.converged());
    EXPECT_GT(far.residual, 1.5);
    EXPECT_TRUE(m.within_limits(far.q));
    // Reachable only with the elbow bent the wrong way (el > 0): clamped at the limit.
    VecX q = m.zero_configuration();
    q[*m.find_q("el")] = 0.8;
    KinematicsData d2(m);
    forward_kinematics(m, q, d2);
    const IkResult wrong = solve_ik(m, c, chain_point(c, d2), m.zero_configuration(), o, d);
    EXPECT_TRUE(m.within_limits(wrong.q));
  }
}

TEST(InverseKinematics, HuboRightArmTracksAThrowingLine) {
  ASSERT_TRUE(std::filesystem::exists(test::hubo_urdf())) << "the committed Hubo URDF is missing";
  const Model m = load_model(test::hubo_urdf());
  const Chain c = make_chain(m, "Torso", "rightPalmDummy", Vec3(0, 0, -0.075));
  expect_tracks_nearby_goals(m, c, IkMethod::kJacobianTranspose, 3);
  expect_tracks_nearby_goals(m, c, IkMethod::kDampedLeastSquares, 4);
}

TEST(InverseKinematics, InputErrors) {
  const Model m = load_model_from_string(kArm, ".");
  const Chain c = make_chain(m, "base", "hand");
  KinematicsData d(m);
  IkOptions o;
  EXPECT_THROW(solve_ik(m, c, Vec3(NAN, 0, 0), m.zero_configuration(), o, d), InputError);
  EXPECT_THROW(solve_ik(m, c, Vec3::Zero(), VecX::Zero(2), o, d), InputError);
  o.tolerance = 0;
  EXPECT_THROW(solve_ik(m, c, Vec3::Zero(), m.zero_configuration(), o, d), InputError);
  EXPECT_THROW(ik_method_from_string("newton"), InputError);
}

}  // namespace
}  // namespace throwmap

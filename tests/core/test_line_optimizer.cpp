// The whole-line optimiser on the Hubo right arm, judged independently of its own
// bookkeeping: poses re-checked on the line by forward kinematics, the speed and torque
// ratios recomputed from finite differences and inverse dynamics, the result held against
// the velocity-capability LP's bound (no line can beat the best speed its poses allow).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "test_support.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/line_optimizer.hpp"
#include "throwmap/line_tracking.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/velocity_capability.hpp"

namespace throwmap {
namespace {

std::size_t uz(int i) { return static_cast<std::size_t>(i); }

struct Arm {
  Model model = load_model(test::hubo_urdf());
  Chain chain = make_chain(model, "Torso", "rightHandGrasp");
  ActuatorLimits limits = default_actuator_limits(model);
  LineDynamics dyn;
  Arm() {
    const VecX armature = limits.armature();
    const int n = chain.dof();
    dyn.v_max.resize(n);
    dyn.tau_max.resize(n);
    dyn.armature.resize(n);
    for (int k = 0; k < n; ++k) {
      const int qi = chain.q_indices[uz(k)];
      dyn.v_max[k] = limits.max_velocity[qi];
      dyn.tau_max[k] = limits.max_torque[qi];
      dyn.armature[k] = armature[qi];
    }
    dyn.with_ball.gravity = 9.81;
    dyn.with_ball.payload = {chain.tip_link, chain.p_TP, 0.06};
  }
  VecX chain_part(const VecX& q) const {
    VecX c(chain.dof());
    for (int k = 0; k < chain.dof(); ++k) c[k] = q[chain.q_indices[uz(k)]];
    return c;
  }
};

// A forward-down-hanging arm pose with the elbow bent: well inside the limits.
VecX test_pose(const Model& m) {
  VecX q = m.home_configuration();
  q[*m.find_q("RSP")] = -0.6;
  q[*m.find_q("RSR")] = -0.15;
  q[*m.find_q("REP")] = -0.8;
  return q;
}

// Independent ratios of a line: speed by backward differences, torque at interior
// points by inverse dynamics at central differences plus the rotor inertia.
struct Ratios {
  double velocity = 0, torque = 0;
};
Ratios recompute(const Arm& A, const std::vector<VecX>& q, double T_r, int release_point) {
  KinematicsData kin(A.model);
  Ratios r;
  for (std::size_t n = 1; n < q.size(); ++n)
    r.velocity = std::max(r.velocity, ((A.chain_part(q[n]) - A.chain_part(q[n - 1])) / T_r).cwiseQuotient(A.dyn.v_max).cwiseAbs().maxCoeff());
  DynamicsOptions without = A.dyn.with_ball;
  without.payload = PointMass{};
  // The torque along the servo's reference: the Catmull-Rom segment through the poses
  // (held beyond the first and the last), whose second derivative is, on segment
  // [p0, p1] with tangents m0, m1, ((12s - 6) p0 + (6s - 4) m0 + (6 - 12s) p1 + (6s - 2) m1) / T_r^2,
  // taken at both ends of the segments that meet at pose n.
  const int P = static_cast<int>(q.size());
  auto Q = [&](int i) -> const VecX& { return q[static_cast<std::size_t>(std::clamp(i, 0, P - 1))]; };
  auto hermite_acc = [&](int k, double s) {
    const VecX m0 = 0.5 * (Q(k + 1) - Q(k - 1)), m1 = 0.5 * (Q(k + 2) - Q(k));
    return VecX(((12 * s - 6) * Q(k) + (6 * s - 4) * m0 + (6 - 12 * s) * Q(k + 1) + (6 * s - 2) * m1) / (T_r * T_r));
  };
  for (int n = 1; n + 1 < P; ++n) {
    const VecX qd = (Q(n + 1) - Q(n - 1)) / (2 * T_r);
    // Only the sides whose segment lies on the line (nothing is known beyond its ends).
    std::vector<VecX> sides;
    if (n >= 2) sides.push_back(hermite_acc(n - 1, 1.0));
    if (n + 2 <= P - 1) sides.push_back(hermite_acc(n, 0.0));
    for (const VecX& qdd : sides) {
      const VecX tau = inverse_dynamics(A.model, Q(n), qd, qdd, n <= release_point ? A.dyn.with_ball : without, kin);
      const VecX tc = A.chain_part(tau) + A.dyn.armature.cwiseProduct(A.chain_part(qdd));
      r.torque = std::max(r.torque, tc.cwiseQuotient(A.dyn.tau_max).cwiseAbs().maxCoeff());
    }
  }
  return r;
}

struct Line {
  Vec3 p_0;
  Vec3 V;
  std::vector<VecX> q;  // track_line's poses
};

// A 0.1 s line at `fraction` of the anchor pose's capability along 45 deg up and forward.
Line greedy_line(const Arm& A, double fraction, int N = 10) {
  const VecX q0 = test_pose(A.model);
  KinematicsData kin(A.model);
  forward_kinematics(A.model, q0, kin);
  const Vec3 p_a = chain_point(A.chain, kin);
  const Vec3 d = Vec3(std::cos(M_PI / 4), 0.0, std::sin(M_PI / 4));
  VelocityCapability cap(A.chain.dof());
  const CapabilityResult c = cap.solve(point_jacobian(A.model, A.chain, kin), A.dyn.v_max, d);
  EXPECT_TRUE(c.ok());
  const double T_r = 0.01;
  Line L;
  L.V = fraction * c.speed * d;
  const int anchor = N / 2;
  L.p_0 = p_a - anchor * T_r * L.V;
  std::vector<Vec3> pts;
  for (int n = 0; n <= N; ++n) pts.push_back(L.p_0 + n * T_r * L.V);
  const LineTrackingResult r = track_line(A.model, A.chain, pts, anchor, q0, A.dyn.v_max, T_r, {}, kin);
  EXPECT_TRUE(r.ok()) << to_string(r.status);
  L.q = r.q;
  return L;
}

TEST(LineOptimizer, LowersTheTrueRatioAndStaysOnTheLine) {
  const Arm A;
  const Line L = greedy_line(A, 0.55);
  const double T_r = 0.01;
  KinematicsData kin(A.model);
  LineOptimizerOptions o;
  o.max_shift = 0.0;  // the line stays where it is
  const LineVelocity fixed = [&](const Vec3&) { return std::optional<Vec3>(L.V); };
  const LineOptimizerResult R = optimize_line(A.model, A.chain, L.q, L.p_0, fixed, T_r, A.dyn, o, kin);
  ASSERT_TRUE(R.ok()) << to_string(R.status);
  ASSERT_EQ(R.q.size(), L.q.size());
  for (std::size_t n = 0; n < R.q.size(); ++n) {
    forward_kinematics(A.model, R.q[n], kin);
    EXPECT_LT((chain_point(A.chain, kin) - (L.p_0 + static_cast<double>(n) * T_r * L.V)).norm(), 1e-5) << n;
    EXPECT_TRUE(A.model.within_limits(R.q[n]));
  }
  // Its own figures agree with an independent recomputation, and improve on the start.
  const Ratios before = recompute(A, L.q, T_r, 0), after = recompute(A, R.q, T_r, 0);
  EXPECT_NEAR(R.velocity_ratio, after.velocity, 1e-9);
  EXPECT_NEAR(R.torque_ratio, after.torque, 1e-9);
  EXPECT_NEAR(R.ratio, std::max(after.velocity / o.speed_share, after.torque / o.torque_share), 1e-9);
  EXPECT_NEAR(R.initial_ratio, std::max(before.velocity / o.speed_share, before.torque / o.torque_share), 1e-9);
  EXPECT_LT(R.ratio, 0.9 * R.initial_ratio);
  EXPECT_EQ(R.delta.norm(), 0.0);
}

TEST(LineOptimizer, CannotBeatTheVelocityCapabilityBound) {
  // Every step moves the hand T_r |V| along V: its joint rates are one feasible point of
  // the capability LP at that pose (up to the line's curvature within a step), so the
  // speed ratio is at least |V| / capability at the best pose of the line.
  const Arm A;
  const Line L = greedy_line(A, 0.55);
  const double T_r = 0.01;
  KinematicsData kin(A.model);
  LineOptimizerOptions o;
  o.torque_share = 1e3;  // speed alone decides
  const LineVelocity fixed = [&](const Vec3&) { return std::optional<Vec3>(L.V); };
  const LineOptimizerResult R = optimize_line(A.model, A.chain, L.q, L.p_0, fixed, T_r, A.dyn, o, kin);
  ASSERT_TRUE(R.ok());
  VelocityCapability cap(A.chain.dof());
  double best = 0;
  for (const VecX& q : R.q) {
    update_kinematics(A.model, q, kin);
    best = std::max(best, cap.solve(point_jacobian(A.model, A.chain, kin), A.dyn.v_max, L.V).speed);
  }
  EXPECT_GE(R.velocity_ratio, 0.97 * L.V.norm() / best);
}

TEST(LineOptimizer, FollowsAVelocityThatDependsOnTheShift) {
  const Arm A;
  const Line L = greedy_line(A, 0.5);
  const double T_r = 0.01;
  KinematicsData kin(A.model);
  // V(delta) = V_0 + G delta, any smooth field: the result must lie on its own line.
  Eigen::Matrix3d G;
  G << 0.5, 0.0, 0.2, 0.0, 0.3, 0.0, -0.4, 0.0, 0.6;
  const LineVelocity field = [&](const Vec3& delta) { return std::optional<Vec3>(L.V + G * delta); };
  const LineOptimizerResult R = optimize_line(A.model, A.chain, L.q, L.p_0, field, T_r, A.dyn, {}, kin);
  ASSERT_TRUE(R.ok());
  EXPECT_LT((R.V - (L.V + G * R.delta)).norm(), 1e-12);
  EXPECT_LE(R.delta.cwiseAbs().maxCoeff(), LineOptimizerOptions{}.max_shift + 1e-12);
  for (std::size_t n = 0; n < R.q.size(); ++n) {
    forward_kinematics(A.model, R.q[n], kin);
    EXPECT_LT((chain_point(A.chain, kin) - (L.p_0 + R.delta + static_cast<double>(n) * T_r * R.V)).norm(), 1e-5) << n;
  }
  EXPECT_LE(R.ratio, R.initial_ratio);
}

TEST(LineOptimizer, KeepsEveryPoseThePoseTestAccepts) {
  const Arm A;
  const Line L = greedy_line(A, 0.55);
  const double T_r = 0.01;
  KinematicsData kin(A.model);
  const LineVelocity fixed = [&](const Vec3&) { return std::optional<Vec3>(L.V); };
  // The elbow may not bend further than the start's most bent pose: every iterate obeys.
  const int rep = *A.model.find_q("REP");
  double most_bent = 0;
  for (const VecX& q : L.q) most_bent = std::min(most_bent, q[rep]);
  const LinePoseTest elbow = [&](const VecX& q) { return q[rep] >= most_bent - 1e-9; };
  const LineOptimizerResult R = optimize_line(A.model, A.chain, L.q, L.p_0, fixed, T_r, A.dyn, {}, kin, elbow);
  ASSERT_TRUE(R.ok());
  for (const VecX& q : R.q) EXPECT_TRUE(elbow(q));
  // A start pose that fails the test is reported, not optimised.
  const LinePoseTest none = [](const VecX&) { return false; };
  EXPECT_EQ(optimize_line(A.model, A.chain, L.q, L.p_0, fixed, T_r, A.dyn, {}, kin, none).status,
            LineOptimizerStatus::kRejectedStart);
}

// The largest |third difference| / T_r^3 over the line's joints [rad/s^3].
double peak_jerk(const Arm& A, const std::vector<VecX>& q, double T_r) {
  double j = 0;
  for (std::size_t n = 1; n + 2 < q.size(); ++n)
    j = std::max(j, A.chain_part(q[n + 2] - 3 * q[n + 1] + 3 * q[n] - q[n - 1]).cwiseAbs().maxCoeff());
  return j / (T_r * T_r * T_r);
}

TEST(LineOptimizer, JerkTermSmoothsTheLine) {
  const Arm A;
  const Line L = greedy_line(A, 0.55);
  const double T_r = 0.01;
  KinematicsData kin(A.model);
  const LineVelocity fixed = [&](const Vec3&) { return std::optional<Vec3>(L.V); };
  LineOptimizerOptions plain;
  plain.max_iterations = 60;
  LineOptimizerOptions smooth = plain;
  smooth.jerk_weight = 0.1;
  const LineOptimizerResult R0 = optimize_line(A.model, A.chain, L.q, L.p_0, fixed, T_r, A.dyn, plain, kin);
  const LineOptimizerResult R1 = optimize_line(A.model, A.chain, L.q, L.p_0, fixed, T_r, A.dyn, smooth, kin);
  ASSERT_TRUE(R0.ok() && R1.ok());
  EXPECT_EQ(R0.jerk, 0.0);
  EXPECT_GT(R1.jerk, 0.0);
  EXPECT_LT(peak_jerk(A, R1.q, T_r), peak_jerk(A, R0.q, T_r));
  // The smoothing costs little of the ratio: within 10 % of the unsmoothed optimum.
  EXPECT_LT(R1.ratio, std::max(R1.initial_ratio, 1.1 * R0.ratio));
  EXPECT_LE(R1.ratio, 1.1 * R0.ratio);
  EXPECT_NEAR(R1.velocity_ratio, recompute(A, R1.q, T_r, 0).velocity, 1e-9);
}

TEST(LineOptimizer, BadInput) {
  const Arm A;
  const Line L = greedy_line(A, 0.3, 4);
  KinematicsData kin(A.model);
  const LineVelocity fixed = [&](const Vec3&) { return std::optional<Vec3>(L.V); };
  EXPECT_THROW(optimize_line(A.model, A.chain, {L.q.front()}, L.p_0, fixed, 0.01, A.dyn, {}, kin), InputError);
  EXPECT_THROW(optimize_line(A.model, A.chain, L.q, L.p_0, fixed, 0.0, A.dyn, {}, kin), InputError);
  LineDynamics bad = A.dyn;
  bad.tau_max[0] = 0.0;
  EXPECT_THROW(optimize_line(A.model, A.chain, L.q, L.p_0, fixed, 0.01, bad, {}, kin), InputError);
  EXPECT_THROW(optimize_line(A.model, A.chain, L.q, L.p_0, LineVelocity{}, 0.01, A.dyn, {}, kin), InputError);
}

}  // namespace
}  // namespace throwmap

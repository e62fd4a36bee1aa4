// The redundancy-resolved line solve on the Hubo right arm: every point on the line to
// tolerance, the joint speeds it needs against an independent bound (the velocity
// capability LP's optimum at the anchor pose), continuity (no pose jumps), limits.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/line_tracking.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/velocity_capability.hpp"

namespace throwmap {
namespace {

struct Arm {
  Model model = load_model(test::hubo_urdf());
  Chain chain = make_chain(model, "Torso", "rightHandGrasp");
  VecX v_max;
  Arm() {
    const ActuatorLimits limits = default_actuator_limits(model);
    v_max.resize(chain.dof());
    for (int k = 0; k < chain.dof(); ++k) v_max[k] = limits.max_velocity[chain.q_indices[static_cast<std::size_t>(k)]];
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

TEST(LineTracking, StaysOnTheLineWithinTheCapabilityBound) {
  const Arm A;
  const VecX q0 = test_pose(A.model);
  KinematicsData kin(A.model);
  forward_kinematics(A.model, q0, kin);
  const Vec3 p0 = chain_point(A.chain, kin);
  const Vec3 d = Vec3(std::cos(M_PI / 4), 0.0, std::sin(M_PI / 4));
  VelocityCapability cap(A.chain.dof());
  const CapabilityResult c = cap.solve(point_jacobian(A.model, A.chain, kin), A.v_max, d);
  ASSERT_TRUE(c.ok());
  ASSERT_GT(c.speed, 1.0);
  // A short line at 60 % of the capability: the minimum-norm-speed solution must need at
  // most 0.6 / (1 - curvature) of the limits; 0.8 leaves room for the pose change.
  const double T_r = 0.01, speed = 0.6 * c.speed;
  const int N = 4, anchor = 2;
  std::vector<Vec3> line;
  for (int n = 0; n <= N; ++n) line.push_back(p0 + (n - anchor) * T_r * speed * d);
  const LineTrackingResult r = track_line(A.model, A.chain, line, anchor, q0, A.v_max, T_r, {}, kin);
  ASSERT_TRUE(r.ok()) << to_string(r.status) << " at " << r.failed_point;
  for (int n = 0; n <= N; ++n) {
    forward_kinematics(A.model, r.q[static_cast<std::size_t>(n)], kin);
    EXPECT_LT((chain_point(A.chain, kin) - line[static_cast<std::size_t>(n)]).norm(), 1e-6) << n;
    EXPECT_TRUE(A.model.within_limits(r.q[static_cast<std::size_t>(n)]));
  }
  EXPECT_LT(r.max_velocity_ratio, 0.8);
}

TEST(LineTracking, BadInput) {
  const Arm A;
  KinematicsData kin(A.model);
  const VecX q0 = test_pose(A.model);
  const std::vector<Vec3> line(3, Vec3::Zero());
  EXPECT_THROW(track_line(A.model, A.chain, line, 3, q0, A.v_max, 0.01, {}, kin), InputError);
  EXPECT_THROW(track_line(A.model, A.chain, line, 0, q0, VecX::Zero(A.chain.dof()), 0.01, {}, kin), InputError);
  EXPECT_THROW(track_line(A.model, A.chain, line, 0, q0, A.v_max, 0.0, {}, kin), InputError);
}

}  // namespace
}  // namespace throwmap

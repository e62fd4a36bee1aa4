#include "throwmap/velocity_capability.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>

#include "srm_test_arm.hpp"
#include "test_support.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/random.hpp"

namespace throwmap {
namespace {

// Independent oracle on the unreduced LP: maximise s over x = (qd, s) with
// [J, -d] x = 0, |qd_i| <= v_i, s >= 0. The optimum of a bounded LP is a vertex: a set
// B of at most 3 variables with independent columns, every other variable at a bound
// (qd_i = +-v_i, s = 0). Enumerates all of them.
double brute_force_capability(const Jacobian3X& J, const VecX& v, const Vec3& d) {
  const int n = static_cast<int>(J.cols());
  const int m = n + 1;  // variables; index n is s
  Eigen::Matrix<double, 3, Eigen::Dynamic> A(3, m);
  A.leftCols(n) = J;
  A.col(n) = -d.normalized();
  double best = -1.0;
  for (int mask = 0; mask < (1 << m); ++mask) {
    std::vector<int> basic, nonbasic;
    for (int k = 0; k < m; ++k) (mask & (1 << k) ? basic : nonbasic).push_back(k);
    if (basic.size() > 3) continue;
    Eigen::Matrix<double, 3, Eigen::Dynamic> AB(3, static_cast<Eigen::Index>(basic.size()));
    for (std::size_t k = 0; k < basic.size(); ++k) AB.col(static_cast<Eigen::Index>(k)) = A.col(basic[k]);
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr;
    if (!basic.empty()) {
      qr.compute(AB);
      if (qr.rank() < static_cast<Eigen::Index>(basic.size())) continue;
    }
    std::vector<int> free_q;  // non-basic joint rates, each at -v or +v
    for (int k : nonbasic)
      if (k < n) free_q.push_back(k);
    for (int signs = 0; signs < (1 << free_q.size()); ++signs) {
      VecX x = VecX::Zero(m);
      for (std::size_t k = 0; k < free_q.size(); ++k) x[free_q[k]] = (signs & (1 << k)) ? v[free_q[k]] : -v[free_q[k]];
      const Vec3 rhs = -(A * x);
      if (!basic.empty()) {
        const VecX xb = qr.solve(rhs);
        for (std::size_t k = 0; k < basic.size(); ++k) x[basic[k]] = xb[static_cast<Eigen::Index>(k)];
      }
      if ((A * x).norm() > 1e-9) continue;
      bool feasible = x[n] >= -1e-12;
      for (int i = 0; i < n; ++i) feasible = feasible && std::abs(x[i]) <= v[i] * (1 + 1e-12);
      if (feasible) best = std::max(best, x[n]);
    }
  }
  return best;
}

Jacobian3X random_jacobian(SampleRng& rng, int n) {
  Jacobian3X J(3, n);
  for (int c = 0; c < n; ++c)
    for (int r = 0; r < 3; ++r) J(r, c) = rng.uniform(-0.6, 0.6);
  return J;
}

VecX random_limits(SampleRng& rng, int n) {
  VecX v(n);
  for (int i = 0; i < n; ++i) v[i] = rng.uniform(0.5, 10.0);
  return v;
}

Vec3 random_direction(SampleRng& rng) { return Vec3(rng.normal(), rng.normal(), rng.normal()).normalized(); }

// The result's joint rates reach the speed within the limits (GLPK's tolerances).
void expect_consistent(const CapabilityResult& r, const Jacobian3X& J, const VecX& v, const Vec3& d) {
  ASSERT_TRUE(r.ok()) << to_string(r.status);
  ASSERT_EQ(r.qd.size(), J.cols());
  for (Eigen::Index i = 0; i < v.size(); ++i) EXPECT_LE(std::abs(r.qd[i]), v[i] * (1 + 1e-7)) << i;
  EXPECT_LT((J * r.qd - r.speed * d.normalized()).norm(), 1e-7 * (1 + r.speed));
}

TEST(VelocityCapability, MatchesVertexEnumerationOnSmallCases) {
  for (int n = 2; n <= 4; ++n) {
    VelocityCapability lp(n);
    for (std::uint64_t t = 0; t < 150; ++t) {
      SampleRng rng(40 + static_cast<std::uint64_t>(n), t);
      const Jacobian3X J = random_jacobian(rng, n);
      const VecX v = random_limits(rng, n);
      // With n = 2 a random direction is generically out of the column space (speed 0):
      // half the cases draw d inside it instead.
      Vec3 d = random_direction(rng);
      if (n == 2 && t % 2 == 0) d = (J * Eigen::Vector2d(rng.normal(), rng.normal())).normalized();
      const CapabilityResult r = lp.solve(J, v, d);
      expect_consistent(r, J, v, d);
      const double oracle = brute_force_capability(J, v, d);
      ASSERT_GE(oracle, 0.0);
      EXPECT_NEAR(r.speed, oracle, 1e-7 * (1 + oracle)) << "n " << n << " case " << t;
    }
  }
}

TEST(VelocityCapability, MatchesTheClosedFormForAnInvertibleThreeJointJacobian) {
  // n = 3, J invertible: qd = s J^-1 d, so s = min_i v_i / |(J^-1 d)_i|.
  VelocityCapability lp(3);
  int checked = 0;
  for (std::uint64_t t = 0; t < 300; ++t) {
    SampleRng rng(5, t);
    const Jacobian3X J = random_jacobian(rng, 3);
    const Mat3 J3 = J;
    if (std::abs(J3.determinant()) < 1e-3) continue;
    const VecX v = random_limits(rng, 3);
    const Vec3 d = random_direction(rng);
    const Vec3 w = J3.inverse() * d;
    double s = std::numeric_limits<double>::infinity();
    for (int i = 0; i < 3; ++i) s = std::min(s, v[i] / std::abs(w[i]));
    const CapabilityResult r = lp.solve(J, v, d);
    expect_consistent(r, J, v, d);
    EXPECT_NEAR(r.speed, s, 1e-9 * (1 + s)) << t;
    EXPECT_LT((r.qd - s * w).norm(), 1e-6 * (1 + s)) << t;  // the unique maximiser
    ++checked;
  }
  EXPECT_GT(checked, 250);
}

TEST(VelocityCapability, UpperBoundIsNeverBelowTheLpAndTightWhenColumnsAreParallel) {
  VelocityCapability lp(7);
  for (std::uint64_t t = 0; t < 200; ++t) {
    SampleRng rng(6, t);
    const Jacobian3X J = random_jacobian(rng, 7);
    const VecX v = random_limits(rng, 7);
    const Vec3 d = random_direction(rng);
    const double bound = capability_upper_bound(J, v, d);
    const CapabilityResult r = lp.solve(J, v, d);
    expect_consistent(r, J, v, d);
    EXPECT_GE(bound, r.speed * (1 - 1e-9)) << t;
  }
  // Every column along d: no perpendicular constraint is active, so the bound is reached.
  const Vec3 d = Vec3(1, 2, -2) / 3.0;
  Jacobian3X J(3, 3);
  J << 0.5 * d, -0.2 * d, 0.1 * d;
  const VecX v = Vec3(2, 3, 4);
  const double bound = 0.5 * 2 + 0.2 * 3 + 0.1 * 4;
  EXPECT_NEAR(capability_upper_bound(J, v, d), bound, 1e-12);
  VelocityCapability lp3(3);
  EXPECT_NEAR(lp3.solve(J, v, d).speed, bound, 1e-9);
  // Every column perpendicular to d: nothing moves the hand along d.
  Jacobian3X Jp(3, 2);
  Jp << Vec3(2, -1, 0) / std::sqrt(5.0), d.cross(Vec3(2, -1, 0)).normalized();
  VelocityCapability lp2(2);
  EXPECT_NEAR(lp2.solve(Jp, Eigen::Vector2d(1, 1), d).speed, 0.0, 1e-12);
  EXPECT_NEAR(capability_upper_bound(Jp, Eigen::Vector2d(1, 1), d), 0.0, 1e-12);
}

TEST(VelocityCapability, InvariantUnderRotationSignPermutationAndScaling) {
  VelocityCapability lp(5);
  for (std::uint64_t t = 0; t < 50; ++t) {
    SampleRng rng(8, t);
    const Jacobian3X J = random_jacobian(rng, 5);
    const VecX v = random_limits(rng, 5);
    const Vec3 d = random_direction(rng);
    const double s = lp.solve(J, v, d).speed;
    ASSERT_GT(s, 0.0);
    const Mat3 R = Eigen::AngleAxisd(rng.uniform(-3, 3), random_direction(rng)).toRotationMatrix();
    const Jacobian3X RJ = R * J;
    EXPECT_NEAR(lp.solve(RJ, v, R * d).speed, s, 1e-9 * s) << "rotated frame";
    EXPECT_NEAR(lp.solve(J, v, -d).speed, s, 1e-9 * s) << "symmetric limits: -d as fast as d";
    EXPECT_NEAR(lp.solve(J, v, 3.7 * d).speed, s, 1e-9 * s) << "d is normalised";
    EXPECT_NEAR(lp.solve(J, 2.5 * v, d).speed, 2.5 * s, 1e-9 * s) << "linear in the limits";
    Jacobian3X Jp = J;
    VecX vp = v;
    Jp.col(0).swap(Jp.col(4));
    std::swap(vp[0], vp[4]);
    Jp.col(1) *= -1.0;  // a joint axis flipped
    EXPECT_NEAR(lp.solve(Jp, vp, d).speed, s, 1e-9 * s) << "joint order and axis sign";
  }
}

TEST(VelocityCapability, WarmStartGivesTheSameOptimaAsAColdStart) {
  VelocityCapability warm(7);
  VelocityCapability cold(7);
  for (std::uint64_t t = 0; t < 200; ++t) {
    SampleRng rng(9, t);
    const Jacobian3X J = random_jacobian(rng, 7);
    const VecX v = random_limits(rng, 7);
    const Vec3 d = random_direction(rng);
    cold.reset();
    const CapabilityResult a = warm.solve(J, v, d);
    const CapabilityResult b = cold.solve(J, v, d);
    ASSERT_TRUE(a.ok() && b.ok());
    EXPECT_NEAR(a.speed, b.speed, 1e-9 * (1 + b.speed)) << t;
  }
}

TEST(VelocityCapability, BadInputIsAnInputErrorNamingTheField) {
  EXPECT_THROW(VelocityCapability(0), InputError);
  VelocityCapability lp(3);
  const Jacobian3X J = Mat3::Identity();
  const VecX v = Vec3(1, 1, 1);
  const Vec3 d = Vec3::UnitX();
  auto field_of = [&](const Jacobian3X& j, const VecX& vm, const Vec3& dd) {
    try {
      lp.solve(j, vm, dd);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(field_of(J, v, Vec3::Zero()), "direction");
  EXPECT_EQ(field_of(J, v, Vec3(nan, 0, 1)), "direction");
  EXPECT_EQ(field_of(J, v, Vec3(inf, 0, 0)), "direction");
  Jacobian3X Jn = J;
  Jn(1, 2) = nan;
  EXPECT_EQ(field_of(Jn, v, d), "jacobian");
  EXPECT_EQ(field_of(Jacobian3X(3, 2), Eigen::Vector2d(1, 1), d), "jacobian");
  EXPECT_EQ(field_of(J, Eigen::Vector2d(1, 1), d), "v_max");
  EXPECT_EQ(field_of(J, Vec3(1, 0, 1), d), "v_max");
  EXPECT_EQ(field_of(J, Vec3(1, -1, 1), d), "v_max");
  EXPECT_EQ(field_of(J, Vec3(1, inf, 1), d), "v_max");
  EXPECT_EQ(field_of(J, Vec3(1, nan, 1), d), "v_max");
  EXPECT_THROW(capability_upper_bound(Jacobian3X(3, 0), VecX(0), d), InputError);
  EXPECT_THROW(capability_upper_bound(J, v, Vec3::Zero()), InputError);
  // The problem is still usable after rejected input.
  EXPECT_NEAR(lp.solve(J, v, Vec3(1, 1, 1)).speed, std::sqrt(3.0), 1e-9);
}

// ---- over a map ----------------------------------------------------------------------

const SparseReachableMap& arm_map() {
  static const SparseReachableMap m = [] {
    SrmBuildOptions o;
    o.threads = 2;
    return build_srm(test::srm_arm().world, test::srm_arm_request(12000, 3), o);
  }();
  return m;
}

const Vec3 kDir = Vec3(std::cos(0.7), 0.1, std::sin(0.7)).normalized();

TEST(SrmVelocityCapability, MatchesADirectSolvePerSampleAndIgnoresTheThreadCount) {
  const auto& arm = test::srm_arm();
  const ActuatorLimits limits = urdf_actuator_limits(arm.model);
  const auto values = srm_velocity_capability(arm.model, arm_map(), kDir, limits, 2);
  ASSERT_EQ(values.size(), arm_map().size());
  ASSERT_GT(arm_map().size(), 4096u);  // more than one chunk
  EXPECT_EQ(srm_velocity_capability(arm.model, arm_map(), kDir, limits, 1), values);
  EXPECT_EQ(srm_velocity_capability(arm.model, arm_map(), kDir, limits, 3), values);

  // Each value is the LP of the chain's 3 x 3 Jacobian at the sample, limits 5 rad/s.
  const SrmBinding b = bind_srm(arm.model, arm_map().header);
  KinematicsData data(arm.model);
  VelocityCapability lp(3);
  int positive = 0;
  for (std::size_t i = 0; i < arm_map().size(); i += 97) {
    forward_kinematics(arm.model, srm_configuration(b, arm_map().joints(i)), data);
    const Jacobian3X J = point_jacobian(arm.model, b.chain, data);
    const double s = brute_force_capability(J, VecX::Constant(3, 5.0), kDir);
    ASSERT_NEAR(values[i], s, 1e-5 * (1 + s)) << i;
    positive += values[i] > 0 ? 1 : 0;
  }
  EXPECT_GT(positive, 50);
}

TEST(SrmVelocityCapability, ASupportJointColumnIsTheHandMotionSeenFromItsChildLink) {
  // l1's child (the left arm) stands still, the torso and right arm turn about it.
  const auto& arm = test::srm_arm();
  const ActuatorLimits limits = urdf_actuator_limits(arm.model);
  const CapabilityColumns cols = capability_columns(arm.model, arm_map(), limits, {"l1"});
  ASSERT_EQ(cols.size(), 4);
  ASSERT_EQ(cols.extra_sign, std::vector<double>{-1.0});
  const int l_upper = *arm.model.find_link("l_upper");
  const int l1_q = *arm.model.find_q("l1");
  KinematicsData data(arm.model);
  for (std::size_t i = 0; i < arm_map().size(); i += 1009) {
    VecX q = srm_configuration(cols.binding, arm_map().joints(i));
    q[l1_q] = 0.3;
    const Jacobian3X J = capability_jacobian(arm.model, cols, q, data);
    auto hand_in_l_upper = [&](const VecX& qq) {
      KinematicsData dd(arm.model);
      forward_kinematics(arm.model, qq, dd);
      return Vec3(dd.X_WL[static_cast<std::size_t>(l_upper)].inverse(Eigen::Isometry) *
                  chain_point(cols.binding.chain, dd));
    };
    const double h = 1e-6;
    VecX qp = q, qm = q;
    qp[l1_q] += h;
    qm[l1_q] -= h;
    const Mat3 R_WL = data.X_WL[static_cast<std::size_t>(l_upper)].linear();
    const Vec3 fd = R_WL * (hand_in_l_upper(qp) - hand_in_l_upper(qm)) / (2 * h);
    EXPECT_LT((J.col(3) - fd).norm(), 1e-7) << i;
  }
}

TEST(SrmVelocityCapability, AnExtraJointAboveTheChainBaseActsLikeAChainJoint) {
  // A map on r_upper -> r_grasp (r2, r3 active, r1 static at 0) plus r1 as an extra
  // joint equals the 3-joint chain torso -> r_grasp at the same configuration.
  const auto& arm = test::srm_arm();
  SrmRequest req = test::srm_arm_request(3000, 4);
  req.chain_base = "r_upper";
  SrmBuildOptions o;
  o.threads = 2;
  const SparseReachableMap sub = build_srm(arm.world, req, o);
  ASSERT_GT(sub.size(), 100u);
  const ActuatorLimits limits = urdf_actuator_limits(arm.model);
  const CapabilityColumns cols = capability_columns(arm.model, sub, limits, {"r1"});
  EXPECT_EQ(cols.extra_sign, std::vector<double>{1.0});
  const auto with_r1 = srm_velocity_capability(arm.model, sub, kDir, limits, 2, {"r1"});
  const auto without = srm_velocity_capability(arm.model, sub, kDir, limits, 2);
  const Chain full = make_chain(arm.model, "torso", "r_grasp");
  const SrmBinding b = bind_srm(arm.model, sub.header);
  KinematicsData data(arm.model);
  VelocityCapability lp(3);
  for (std::size_t i = 0; i < sub.size(); i += 7) {
    forward_kinematics(arm.model, srm_configuration(b, sub.joints(i)), data);
    const CapabilityResult r = lp.solve(point_jacobian(arm.model, full, data), VecX::Constant(3, 5.0), kDir);
    ASSERT_NEAR(with_r1[i], r.speed, 1e-5 * (1 + r.speed)) << i;
    ASSERT_GE(with_r1[i], without[i] * (1 - 1e-6)) << "a joint more can only help";
  }
}

TEST(SrmVelocityCapability, BadInputIsAnInputError) {
  const auto& arm = test::srm_arm();
  const ActuatorLimits limits = urdf_actuator_limits(arm.model);
  auto field_of = [&](const Vec3& d, const ActuatorLimits& l, const std::vector<std::string>& extra) {
    try {
      srm_velocity_capability(arm.model, arm_map(), d, l, 1, extra);
    } catch (const InputError& e) {
      return e.field();
    }
    return std::string("no error");
  };
  EXPECT_EQ(field_of(Vec3::Zero(), limits, {}), "direction");
  EXPECT_EQ(field_of(Vec3(0, std::nan(""), 1), limits, {}), "direction");
  EXPECT_EQ(field_of(kDir, limits, {"nope"}), "extra_joints");
  EXPECT_EQ(field_of(kDir, limits, {"r_grasp_joint"}), "extra_joints");  // fixed
  EXPECT_EQ(field_of(kDir, limits, {"r2"}), "extra_joints");             // already active
  EXPECT_EQ(field_of(kDir, limits, {"l1", "l1"}), "extra_joints");
  ActuatorLimits unknown = limits;
  unknown.max_velocity[*arm.model.find_q("l1")] = 0.0;
  EXPECT_EQ(field_of(kDir, unknown, {"l1"}), "extra_joints");
  unknown = limits;
  unknown.max_velocity[*arm.model.find_q("r3")] = 0.0;
  EXPECT_EQ(field_of(kDir, unknown, {}), "limits");
  ActuatorLimits short_limits = limits;
  short_limits.max_velocity = VecX::Ones(2);
  EXPECT_EQ(field_of(kDir, short_limits, {}), "limits");
  // A map built for another model.
  const Model other = load_model_from_string(
      R"(<robot name="x"><link name="a"/><joint name="j" type="revolute"><parent link="a"/><child link="b"/>
         <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint><link name="b"/></robot>)",
      std::filesystem::temp_directory_path());
  EXPECT_THROW(srm_velocity_capability(other, arm_map(), kDir, urdf_actuator_limits(other), 1), InputError);
}

TEST(SrmVelocityCapability, HuboTorsoYawIsASupportJointThatOnlyAdds) {
  // The shipped Hubo (a missing asset fails here): Torso is the root, so TY's child side
  // is the hip and legs, which stand still while the torso turns above them.
  const Model& model = test::hubo();
  const CollisionWorld world(model, CollisionOptions{}, load_default_acm(model));
  const SparseReachableMap map = test::hubo_right_arm_srm(world, 4000);
  ASSERT_GT(map.size(), 2000u);
  const ActuatorLimits limits = default_actuator_limits(model);
  const CapabilityColumns cols = capability_columns(model, map, limits, {"TY"});
  ASSERT_EQ(cols.size(), 8);
  EXPECT_EQ(cols.extra_sign, std::vector<double>{-1.0});
  EXPECT_EQ(cols.v_max[7], limits.max_velocity[*model.find_q("TY")]);
  const Vec3 d(std::cos(M_PI / 4) * std::cos(4 * M_PI / 180), std::cos(M_PI / 4) * std::sin(4 * M_PI / 180),
               std::sin(M_PI / 4));
  const auto arm = srm_velocity_capability(model, map, d, limits, 2);
  const auto with_ty = srm_velocity_capability(model, map, d, limits, 2, {"TY"});
  KinematicsData data(model);
  const CapabilityColumns arm_cols = capability_columns(model, map, limits);
  double best = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    ASSERT_GE(with_ty[i], arm[i] * (1 - 1e-6)) << i;
    best = std::max(best, static_cast<double>(arm[i]));
    if (i % 50 != 0) continue;
    const VecX q = srm_configuration(cols.binding, map.joints(i));
    const Jacobian3X J = capability_jacobian(model, arm_cols, q, data);
    EXPECT_GE(capability_upper_bound(J, arm_cols.v_max, d), arm[i] * (1 - 1e-6)) << i;
    // The TY column: the hand turning about the TY axis (world z through the joint), reversed.
    const Jacobian3X J8 = capability_jacobian(model, cols, q, data);
    const Vec3 p = chain_point(cols.binding.chain, data);
    const Iso3& X_WHip = data.X_WL[static_cast<std::size_t>(*model.find_link("Hip"))];
    EXPECT_LT((J8.col(7) + Vec3::UnitZ().cross(p - X_WHip.translation())).norm(), 1e-12) << i;
  }
  EXPECT_GT(best, 0.0);
}

}  // namespace
}  // namespace throwmap

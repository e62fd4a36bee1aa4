// Recursive Newton-Euler against an analytic pendulum, a hand-computed static gravity
// load and the Euler-Lagrange equations by finite differences of the energies.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "test_support.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

// Pendulum about +y at the origin; COM 0.4 m along +x, I_yy 0.02 about the COM.
const char* kPendulum = R"(<robot name="pendulum">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.4 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" iyy="0.02" izz="0.015" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-3" upper="3" velocity="5" effort="50"/></joint></robot>)";

// A branched, skewed tree with a prismatic joint and full inertia tensors.
const char* kTree = R"(<robot name="tree">
  <link name="base"><inertial><mass value="3"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l1"><inertial><origin xyz="0.05 0.1 -0.2" rpy="0.3 0.1 -0.2"/><mass value="1.5"/>
    <inertia ixx="0.03" iyy="0.02" izz="0.01" ixy="0.002" ixz="-0.001" iyz="0.003"/></inertial></link>
  <link name="l2"><inertial><origin xyz="0.2 0 0.02" rpy="0 0.4 0"/><mass value="0.8"/>
    <inertia ixx="0.01" iyy="0.012" izz="0.004" ixy="0.001" ixz="0" iyz="-0.0005"/></inertial></link>
  <link name="l3"><inertial><origin xyz="0 0 -0.1"/><mass value="0.3"/>
    <inertia ixx="0.002" iyy="0.002" izz="0.001" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l4"><inertial><origin xyz="0.03 0.02 0"/><mass value="0.5"/>
    <inertia ixx="0.004" iyy="0.003" izz="0.002" ixy="0" ixz="0.0002" iyz="0"/></inertial></link>
  <link name="tip"><inertial><origin xyz="0 0 -0.03"/><mass value="0.2"/>
    <inertia ixx="0.0004" iyy="0.0004" izz="0.0002" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0.1 -0.2 0.3" rpy="0.2 -0.1 0.3"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="5" effort="50"/></joint>
  <joint name="b" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 -0.3" rpy="0 0 0.5"/>
    <axis xyz="1 0 1"/><limit lower="-3" upper="3" velocity="5" effort="50"/></joint>
  <joint name="c" type="prismatic"><parent link="l2"/><child link="l3"/><origin xyz="0.25 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-0.1" upper="0.1" velocity="1" effort="100"/></joint>
  <joint name="d" type="continuous"><parent link="l1"/><child link="l4"/><origin xyz="0 0.1 0" rpy="0.5 0 0"/>
    <axis xyz="0 0 1"/></joint>
  <joint name="f" type="fixed"><parent link="l3"/><child link="tip"/><origin xyz="0 0 -0.2"/></joint></robot>)";

TEST(InverseDynamics, PendulumMatchesTheAnalyticSolution) {
  const Model m = load_model_from_string(kPendulum, ".");
  KinematicsData d(m);
  DynamicsOptions o;
  const double mass = 2.0, l = 0.4, I = 0.02, g = 9.81;
  for (double q : {-1.0, 0.0, 0.7}) {
    for (double qd : {0.0, 3.0}) {
      for (double qdd : {0.0, -2.0, 5.0}) {
        // Rotation about +y by q puts the COM at height -l sin q: V = -m g l sin q.
        const double expect = (I + mass * l * l) * qdd - mass * g * l * std::cos(q);
        const VecX tau = inverse_dynamics(m, VecX::Constant(1, q), VecX::Constant(1, qd), VecX::Constant(1, qdd), o, d);
        EXPECT_NEAR(tau[0], expect, 1e-12);
      }
    }
  }
  // A ball at the end (0.6 m out) adds m_b (l_b^2 qdd - g l_b cos q).
  o.payload = {1, Vec3(0.6, 0, 0), 0.0427};
  const double q = 0.3, qdd = 4.0;
  const double expect = (I + mass * l * l + 0.0427 * 0.36) * qdd - (mass * l + 0.0427 * 0.6) * g * std::cos(q);
  const VecX tau = inverse_dynamics(m, VecX::Constant(1, q), VecX::Constant(1, 1.0), VecX::Constant(1, qdd), o, d);
  EXPECT_NEAR(tau[0], expect, 1e-12);
}

// Static load by hand: joint torque = axis . sum over the subtree of (c - o) x (m g z).
VecX hand_gravity(const Model& m, const VecX& q, const DynamicsOptions& o) {
  KinematicsData d(m);
  forward_kinematics(m, q, d);
  VecX tau = VecX::Zero(m.nq());
  for (int qi = 0; qi < m.nq(); ++qi) {
    const Joint& j = m.q_joint(qi);
    const Iso3& X = d.X_WL[static_cast<std::size_t>(j.child_link)];
    const Vec3 z = X.linear() * j.axis;
    for (std::size_t k = 0; k < m.links.size(); ++k) {
      bool below = false;
      for (int l = static_cast<int>(k); l >= 0; l = m.links[static_cast<std::size_t>(l)].parent_link)
        below = below || l == j.child_link;
      if (!below) continue;
      auto add = [&](double mass, const Vec3& c) {
        const Vec3 F(0, 0, mass * o.gravity);
        tau[qi] += j.type == JointType::kPrismatic ? z.dot(F) : z.dot((c - X.translation()).cross(F));
      };
      add(m.links[k].inertial.mass, d.X_WL[k] * m.links[k].inertial.p_LCom);
      if (o.payload.link == static_cast<int>(k)) add(o.payload.mass, d.X_WL[k] * o.payload.p_L);
    }
  }
  return tau;
}

TEST(InverseDynamics, StaticGravityMatchesAHandComputation) {
  const Model m = load_model_from_string(kTree, ".");
  KinematicsData d(m);
  DynamicsOptions o;
  o.payload = {static_cast<int>(*m.find_link("tip")), Vec3(0.01, 0, -0.05), 0.0427};
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 20; ++trial) {
    VecX q(m.nq());
    for (int i = 0; i < m.nq(); ++i) q[i] = U(rng) * (m.q_joint(i).type == JointType::kPrismatic ? 0.1 : 2.0);
    EXPECT_TRUE(gravity_torques(m, q, o, d).isApprox(hand_gravity(m, q, o), 1e-10)) << trial;
  }
}

// tau_i = d/dt dL/dqd_i - dL/dq_i with L = T - V, by finite differences along
// q(t) = q + qd t + qdd t^2 / 2. T is quadratic in qd, so dT/dqd by central differences
// is exact to rounding; the time derivative and dL/dq use step h.
void expect_lagrangian(const Model& m, const DynamicsOptions& o, std::uint64_t seed) {
  KinematicsData d(m);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  const int n = m.nq();
  for (int trial = 0; trial < 10; ++trial) {
    VecX q(n), qd(n), qdd(n);
    for (int i = 0; i < n; ++i) {
      const Joint& j = m.q_joint(i);
      const double lo = std::isfinite(j.lower) ? j.lower : -3.0, hi = std::isfinite(j.upper) ? j.upper : 3.0;
      q[i] = 0.5 * (lo + hi) + 0.4 * (hi - lo) * U(rng);
      qd[i] = 2 * U(rng);
      qdd[i] = 3 * U(rng);
    }
    const VecX tau = inverse_dynamics(m, q, qd, qdd, o, d);
    auto momentum = [&](const VecX& qq, const VecX& vv) {
      VecX p(n);
      for (int i = 0; i < n; ++i) {
        VecX a = vv, b = vv;
        a[i] += 1e-3;
        b[i] -= 1e-3;
        p[i] = (kinetic_energy(m, qq, a, o, d) - kinetic_energy(m, qq, b, o, d)) / 2e-3;
      }
      return p;
    };
    const double h = 1e-5;
    const VecX dp = (momentum(q + qd * h + qdd * h * h / 2, qd + qdd * h) -
                     momentum(q - qd * h + qdd * h * h / 2, qd - qdd * h)) / (2 * h);
    VecX dL(n);
    for (int i = 0; i < n; ++i) {
      VecX a = q, b = q;
      a[i] += h;
      b[i] -= h;
      dL[i] = ((kinetic_energy(m, a, qd, o, d) - potential_energy(m, a, o, d)) -
               (kinetic_energy(m, b, qd, o, d) - potential_energy(m, b, o, d))) / (2 * h);
    }
    const VecX lagrange = dp - dL;
    for (int i = 0; i < n; ++i)
      EXPECT_NEAR(tau[i], lagrange[i], 1e-5 * (1 + std::abs(tau[i]))) << "trial " << trial << " joint " << m.q_joint(i).name;
  }
}

TEST(InverseDynamics, TreeSatisfiesEulerLagrange) {
  const Model m = load_model_from_string(kTree, ".");
  DynamicsOptions o;
  expect_lagrangian(m, o, 7);
  o.payload = {static_cast<int>(*m.find_link("tip")), Vec3(0.01, 0, -0.05), 0.0427};
  expect_lagrangian(m, o, 8);
}

TEST(InverseDynamics, HuboSatisfiesEulerLagrangeWithTheBall) {
  ASSERT_TRUE(std::filesystem::exists(test::hubo_urdf())) << "the committed Hubo URDF is missing";
  const Model m = load_model(test::hubo_urdf());
  DynamicsOptions o;
  o.payload = {*m.find_link("rightPalmDummy"), Vec3(0, 0, -0.075), 0.0427};
  expect_lagrangian(m, o, 9);
  KinematicsData d(m);
  const VecX q = m.zero_configuration();
  EXPECT_TRUE(gravity_torques(m, q, o, d).isApprox(hand_gravity(m, q, o), 1e-9));
}

TEST(InverseDynamics, InputErrors) {
  const Model m = load_model_from_string(kPendulum, ".");
  KinematicsData d(m);
  DynamicsOptions o;
  const VecX z = VecX::Zero(1);
  EXPECT_THROW(inverse_dynamics(m, VecX::Zero(2), z, z, o, d), InputError);
  EXPECT_THROW(inverse_dynamics(m, VecX::Constant(1, NAN), z, z, o, d), InputError);
  o.payload = {5, Vec3::Zero(), 1.0};
  EXPECT_THROW(inverse_dynamics(m, z, z, z, o, d), InputError);
  o.payload = {1, Vec3::Zero(), -1.0};
  EXPECT_THROW(inverse_dynamics(m, z, z, z, o, d), InputError);
}

}  // namespace
}  // namespace throwmap

// The actuator side of the simulation: the composite-rigid-body mass matrix against the
// inverse dynamics' columns, the armature identity (Bullet, handed tau_m - A qdd*,
// accelerates as (M + A)^-1 (tau_m - h)), and the implicit velocity loop's torque limits.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "throw_simulation_actuator.hpp"
#include "throw_simulation_bullet.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/random.hpp"

namespace throwmap {
namespace {

// A branched tree with a prismatic joint, skewed axes and full inertia tensors.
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

Eigen::MatrixXd columns(const Model& m, const VecX& q, int grasp, double m_ball) {
  DynamicsOptions dyn;
  dyn.gravity = 0.0;
  if (grasp >= 0) dyn.payload = PointMass{grasp, Vec3::Zero(), m_ball};
  KinematicsData kin(m);
  Eigen::MatrixXd M(m.nq(), m.nq());
  for (int j = 0; j < m.nq(); ++j) {
    VecX e = VecX::Zero(m.nq());
    e[j] = 1.0;
    M.col(j) = inverse_dynamics(m, q, VecX::Zero(m.nq()), e, dyn, kin);
  }
  return M;
}

TEST(ThrowSimulationActuator, CompositeRigidBodyMassMatrixEqualsInverseDynamicsColumns) {
  const Model tree = load_model_from_string(kTree, ".");
  const Model& hubo = test::hubo();
  for (int trial = 0; trial < 4; ++trial) {
    SampleRng rng(11, static_cast<std::uint64_t>(trial));
    for (const Model* m : {&tree, &hubo}) {
      VecX q(m->nq());
      for (int i = 0; i < m->nq(); ++i) q[i] = rng.uniform(-1.2, 1.2);
      if (m == &tree) q[*m->find_q("c")] = rng.uniform(-0.1, 0.1);
      const int grasp = m == &tree ? *m->find_link("tip") : *m->find_link("rightHandGrasp");
      for (const double ball : {0.0, 0.0427}) {
        const Eigen::MatrixXd ref = columns(*m, q, ball > 0 ? grasp : -1, ball);
        const Eigen::MatrixXd M = sim::mass_matrix(*m, q, ball > 0 ? grasp : -1, ball);
        EXPECT_LT((M - ref).cwiseAbs().maxCoeff(), 1e-10 * std::max(1.0, ref.cwiseAbs().maxCoeff()))
            << m->name << " trial " << trial;
      }
    }
  }
}

// The implicit armature: Bullet (no armature of its own), handed tau_link = tau_m - A qdd*,
// reaches qd + h qdd* after one step, qdd* = (M + A)^-1 (tau_m - h).
TEST(ThrowSimulationActuator, BulletAcceleratesAsTheArmatureSolveSays) {
  const Model& m = test::hubo();
  const int grasp = *m.find_link("rightHandGrasp");
  SampleRng rng(3, 0);
  VecX A(m.nq()), q(m.nq()), qd(m.nq()), tau(m.nq());
  for (int i = 0; i < m.nq(); ++i) {
    A[i] = rng.uniform(0.0, 0.5);
    q[i] = rng.uniform(-1.0, 1.0);
    qd[i] = rng.uniform(-1.0, 1.0);
    tau[i] = rng.uniform(-5.0, 5.0);
  }
  const sim::BallParameters ball;
  sim::ActuatorDynamics act(m, A, grasp, ball.mass, 2.0 / 3.0 * ball.mass * ball.radius * ball.radius, 9.81);
  ASSERT_TRUE(act.armature_active());
  act.refresh(q, true);
  sim::DriveInput in;
  in.kd = VecX::Zero(m.nq());
  in.v = VecX::Zero(m.nq());
  in.tau_ff = tau;  // kd = 0: the motor torque is the feedforward
  in.tau_max = VecX::Constant(m.nq(), std::numeric_limits<double>::infinity());
  in.off.assign(static_cast<std::size_t>(m.nq()), 0);
  sim::DriveOutput out;
  const double h = 1e-4;
  act.solve_implicit(q, qd, h, true, in, out);
  EXPECT_LT((out.tau_m - tau).cwiseAbs().maxCoeff(), 1e-12);
  sim::BulletWorld world(&m, grasp, sim::BallParameters{}, 9.81, -1.074453);
  world.set_state(q, qd);
  world.set_torques(out.tau_link);
  world.step(h);
  VecX q1, qd1;
  world.get_state(q1, qd1);
  const VecX qdd_bullet = (qd1 - qd) / h;
  // Bullet in float: velocities to ~1e-7 rad/s, over h = 1e-4 s -> ~1e-3 rad/s^2.
  const double scale = out.qdd.cwiseAbs().maxCoeff();
  EXPECT_LT((qdd_bullet - out.qdd).cwiseAbs().maxCoeff(), 2e-3 * scale + 0.05) << "max |qdd*| " << scale;
  // Without the correction Bullet accelerates as if there were no armature: far off.
  sim::BulletWorld bare(&m, grasp, sim::BallParameters{}, 9.81, -1.074453);
  bare.set_state(q, qd);
  bare.set_torques(tau);
  bare.step(h);
  bare.get_state(q1, qd1);
  EXPECT_GT(((qd1 - qd) / h - out.qdd).cwiseAbs().maxCoeff(), 0.2 * scale);
}

// The velocity loop's active set: torques at the limit where the loop asks for more, the
// rest in their linear range, and the switched-off joints at zero.
TEST(ThrowSimulationActuator, ImplicitLoopRespectsTheTorqueLimits) {
  const Model& m = test::hubo();
  const int grasp = *m.find_link("rightHandGrasp");
  sim::ActuatorDynamics act(m, VecX::Zero(m.nq()), grasp, 0.0427, 0.0, 9.81);
  const VecX q = m.home_configuration(), qd = VecX::Zero(m.nq());
  act.refresh(q, true);
  sim::DriveInput in;
  in.kd = VecX::Constant(m.nq(), 5.0);
  in.v = VecX::Zero(m.nq());
  in.tau_ff = VecX::Zero(m.nq());
  in.tau_max = VecX::Constant(m.nq(), 20.0);
  in.off.assign(static_cast<std::size_t>(m.nq()), 0);
  const int rsp = *m.find_q("RSP"), rep = *m.find_q("REP");
  in.v[rsp] = 50.0;  // far beyond what 20 N m gives in a step
  in.off[static_cast<std::size_t>(rep)] = 1;
  sim::DriveOutput out;
  act.solve_implicit(q, qd, 1e-3, true, in, out);
  EXPECT_DOUBLE_EQ(out.tau_m[rsp], 20.0);
  EXPECT_GT(out.demand[rsp], 20.0);
  EXPECT_EQ(out.tau_m[rep], 0.0);
  for (int i = 0; i < m.nq(); ++i) EXPECT_LE(std::abs(out.tau_m[i]), 20.0 + 1e-12);
  // Joints in their linear range: the torque is the loop's at the step's end velocity.
  for (int i = 0; i < m.nq(); ++i) {
    if (i == rsp || i == rep || std::abs(out.tau_m[i]) >= 20.0) continue;
    EXPECT_NEAR(out.tau_m[i], in.kd[i] * (in.v[i] - qd[i] - 1e-3 * out.qdd[i]), 1e-9);
  }
}

}  // namespace
}  // namespace throwmap

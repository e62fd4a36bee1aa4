// Forward kinematics against hand-computed poses.
#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

// base -(j1: z, at 0 0 0.2)-> l1 -(j2: y, at 0 0 0.1)-> l2 -(j3: y, at 0.3 0 0)-> l3 -(fixed 0.25 0 0)-> tool
// plus a prismatic slider on the base for the translation case.
constexpr const char* kArm = R"(<robot name="arm">
  <link name="base"/>
  <link name="l1"/><link name="l2"/><link name="l3"/><link name="tool"/><link name="slider"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><origin xyz="0 0 0.2"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.1"/>
    <axis xyz="0 1 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 1 0"/></joint>
  <joint name="tool_fixed" type="fixed"><parent link="l3"/><child link="tool"/><origin xyz="0.25 0 0"/></joint>
  <joint name="s" type="prismatic"><parent link="base"/><child link="slider"/><origin xyz="0 0 0" rpy="0 0 1.5707963267948966"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="1" velocity="1" effort="1"/></joint>
</robot>)";

Vec3 link_pos(const Model& m, const KinematicsData& d, const char* name) {
  return d.X_WL[static_cast<std::size_t>(*m.find_link(name))].translation();
}

TEST(Kinematics, HandComputedArmPoses) {
  const Model m = load_model_from_string(kArm, ".");
  ASSERT_EQ(m.nq(), 4);
  KinematicsData d(m);
  // Depth-first q order: the j1-j2-j3 chain is contiguous, the slider comes after it.
  EXPECT_EQ(*m.find_q("j1"), 0);
  EXPECT_EQ(*m.find_q("j3"), 2);
  EXPECT_EQ(*m.find_q("s"), 3);
  VecX q = VecX::Zero(4);
  forward_kinematics(m, q, d);
  EXPECT_TRUE(link_pos(m, d, "tool").isApprox(Vec3(0.55, 0, 0.3), 1e-12));
  // j1 = 90 deg swings the arm to +y.
  q << M_PI / 2, 0, 0, 0;
  forward_kinematics(m, q, d);
  EXPECT_NEAR((link_pos(m, d, "tool") - Vec3(0, 0.55, 0.3)).norm(), 0, 1e-12);
  // j2 = -90 deg about +y points the arm straight up: x' = x cos + z sin.
  q << 0, -M_PI / 2, 0, 0;
  forward_kinematics(m, q, d);
  EXPECT_NEAR((link_pos(m, d, "tool") - Vec3(0, 0, 0.3 + 0.55)).norm(), 0, 1e-12);
  // j3 = +90 deg bends the forearm down: tool = elbow + (0, 0, -0.25).
  q << 0, 0, M_PI / 2, 0;
  forward_kinematics(m, q, d);
  EXPECT_NEAR((link_pos(m, d, "tool") - Vec3(0.3, 0, 0.3 - 0.25)).norm(), 0, 1e-12);
  // The slider's x axis is the base's y axis (rpy yaw 90 deg).
  q << 0, 0, 0, 0.4;
  forward_kinematics(m, q, d);
  EXPECT_NEAR((link_pos(m, d, "slider") - Vec3(0, 0.4, 0)).norm(), 0, 1e-12);
}

// FK takes a shortcut for coordinate axes (two columns mixed); the oracle is the textbook
// product X_WP * X_PJ * AngleAxis(q, axis) over every axis kind: +x, -y, +z, -z and a skew one.
constexpr const char* kAxes = R"(<robot name="axes">
  <link name="base"/><link name="a"/><link name="b"/><link name="c"/><link name="d"/><link name="e"/>
  <joint name="ja" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0.1 0 0.2" rpy="0.3 -0.2 0.7"/>
    <axis xyz="1 0 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="jb" type="revolute"><parent link="a"/><child link="b"/><origin xyz="0 0.2 0.1" rpy="-0.5 0.1 0"/>
    <axis xyz="0 -1 0"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="jc" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0.3 0 0"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
  <joint name="jd" type="continuous"><parent link="c"/><child link="d"/><origin xyz="0 0 0.15" rpy="1 0 0"/>
    <axis xyz="0 0 -1"/></joint>
  <joint name="je" type="revolute"><parent link="d"/><child link="e"/><origin xyz="0.05 0.05 0"/>
    <axis xyz="0.48 -0.6 0.64"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint>
</robot>)";

TEST(Kinematics, EveryAxisKindMatchesTheAngleAxisProduct) {
  const Model m = load_model_from_string(kAxes, ".");
  ASSERT_EQ(m.nq(), 5);
  KinematicsData d(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-3, 3);
  for (int trial = 0; trial < 50; ++trial) {
    VecX q(5);
    for (int i = 0; i < 5; ++i) q[i] = u(rng);
    forward_kinematics(m, q, d);
    std::vector<Iso3> X_WL(m.links.size(), Iso3::Identity());
    for (std::size_t i = 1; i < m.links.size(); ++i) {
      const Joint& j = m.joints[static_cast<std::size_t>(m.links[i].parent_joint)];
      Iso3 R = Iso3::Identity();
      R.linear() = Eigen::AngleAxisd(q[j.q_index], j.axis.normalized()).toRotationMatrix();
      X_WL[i] = X_WL[static_cast<std::size_t>(m.links[i].parent_link)] * j.X_PJ * R;
      EXPECT_LT((d.X_WL[i].matrix() - X_WL[i].matrix()).cwiseAbs().maxCoeff(), 1e-12) << m.links[i].name;
    }
  }
}

TEST(Kinematics, HuboRightArmRaisedForward) {
  // Negative RSP raises the right arm forward (facts: joint_sign). The wrist centre
  // rotates about the shoulder-pitch axis through (0, -0.1425, 0):
  // offset (-0.001622, -0.072, -0.341941) -> R_y(-pi/2) -> (0.341941, -0.072, -0.001622).
  const Model m = load_model(test::hubo_urdf());
  KinematicsData d(m);
  VecX q = m.zero_configuration();
  q[*m.find_q("RSP")] = -M_PI / 2;
  forward_kinematics(m, q, d);
  EXPECT_NEAR((link_pos(m, d, "rightUJoint") - Vec3(0.341941, -0.2145, -0.001622)).norm(), 0, 1e-9);
  // Elbow flexion by -90 deg (negative REP) from the zero pose: forearm points forward.
  // Wrist offset from the elbow anchor (0.020379, -0.226, -0.178941) is (-0.022001, 0.0115, -0.163).
  q = m.zero_configuration();
  q[*m.find_q("REP")] = -M_PI / 2;
  forward_kinematics(m, q, d);
  EXPECT_NEAR((link_pos(m, d, "rightUJoint") - Vec3(0.020379 + 0.163, -0.2145, -0.178941 - 0.022001)).norm(), 0, 1e-9);
}

TEST(Kinematics, IncrementalMatchesFull) {
  const Model m = load_model(test::hubo_urdf());
  KinematicsData inc(m), full(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  VecX q = m.zero_configuration();
  for (int it = 0; it < 200; ++it) {
    // Change a random subset of joints, as the SRM sampler does with the active ones.
    for (int k = 0; k < m.nq(); ++k)
      if (u(rng) > 0.6) q[k] = u(rng);
    update_kinematics(m, q, inc);
    forward_kinematics(m, q, full);
    for (std::size_t l = 0; l < m.links.size(); ++l)
      ASSERT_TRUE(inc.X_WL[l].isApprox(full.X_WL[l], 1e-14)) << it << " " << m.links[l].name;
  }
  // An unchanged q moves nothing.
  update_kinematics(m, q, inc);
  for (char moved : inc.moved) EXPECT_EQ(moved, 0);
}

TEST(Kinematics, OnlyDescendantsOfAChangedJointMove) {
  const Model m = load_model(test::hubo_urdf());
  KinematicsData d(m);
  VecX q = m.zero_configuration();
  update_kinematics(m, q, d);
  q[*m.find_q("REP")] = -0.3;
  update_kinematics(m, q, d);
  for (std::size_t l = 0; l < m.links.size(); ++l) {
    bool below_elbow = false;
    for (int a = static_cast<int>(l); a >= 0; a = m.links[static_cast<std::size_t>(a)].parent_link)
      if (m.links[static_cast<std::size_t>(a)].name == "Body_REP") below_elbow = true;
    EXPECT_EQ(d.moved[l] != 0, below_elbow) << m.links[l].name;
  }
}

}  // namespace
}  // namespace throwmap

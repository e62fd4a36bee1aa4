// Chains and Jacobians against central finite differences.
#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

// Rotation vector of R (log map), for the angular part of the finite difference.
Vec3 log_so3(const Mat3& R) {
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

void expect_jacobian_matches_fd(const Model& m, const Chain& chain, const VecX& q0) {
  KinematicsData d(m);
  forward_kinematics(m, q0, d);
  const auto J = geometric_jacobian(m, chain, d);
  const Mat3 R0 = d.X_WL[static_cast<std::size_t>(chain.tip_link)].linear();
  const double h = 1e-6;
  for (int c = 0; c < chain.dof(); ++c) {
    VecX qp = q0, qm = q0;
    qp[chain.q_indices[static_cast<std::size_t>(c)]] += h;
    qm[chain.q_indices[static_cast<std::size_t>(c)]] -= h;
    forward_kinematics(m, qp, d);
    const Vec3 pp = chain_point(chain, d);
    const Mat3 Rp = d.X_WL[static_cast<std::size_t>(chain.tip_link)].linear();
    forward_kinematics(m, qm, d);
    const Vec3 pm = chain_point(chain, d);
    const Mat3 Rm = d.X_WL[static_cast<std::size_t>(chain.tip_link)].linear();
    const Vec3 v_fd = (pp - pm) / (2 * h);
    const Vec3 w_fd = (log_so3(Rp * R0.transpose()) - log_so3(Rm * R0.transpose())) / (2 * h);
    EXPECT_NEAR((J.col(c).head<3>() - v_fd).norm(), 0, 1e-7) << "column " << c;
    EXPECT_NEAR((J.col(c).tail<3>() - w_fd).norm(), 0, 1e-7) << "column " << c;
  }
}

TEST(Chain, HuboRightArmChain) {
  const Model m = load_model(test::hubo_urdf());
  const Chain chain = make_chain(m, "Torso", "rightPalmDummy");
  ASSERT_EQ(chain.dof(), 7);
  const char* names[] = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
  for (int i = 0; i < 7; ++i) EXPECT_EQ(m.joints[static_cast<std::size_t>(chain.joints[static_cast<std::size_t>(i)])].name, names[i]);
}

TEST(Chain, JacobianMatchesFiniteDifferences) {
  const Model m = load_model(test::hubo_urdf());
  const Chain chain = make_chain(m, "Torso", "rightPalmDummy", Vec3(0, 0, -0.075));
  std::mt19937_64 rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    VecX q = m.zero_configuration();
    for (int qi : chain.q_indices) {
      std::uniform_real_distribution<double> u(std::max(-2.0, m.q_joint(qi).lower), std::min(2.0, m.q_joint(qi).upper));
      q[qi] = u(rng);
    }
    expect_jacobian_matches_fd(m, chain, q);
  }
}

TEST(Chain, PrismaticAndRevoluteColumns) {
  const Model m = load_model_from_string(R"(<robot name="pr">
    <link name="a"/><link name="b"/><link name="c"/>
    <joint name="p" type="prismatic"><parent link="a"/><child link="b"/><origin xyz="0.1 0 0" rpy="0.3 0.2 0.1"/>
      <axis xyz="1 1 0"/><limit lower="-1" upper="1" velocity="1" effort="1"/></joint>
    <joint name="r" type="revolute"><parent link="b"/><child link="c"/><origin xyz="0 0.2 0"/>
      <axis xyz="0 0 1"/><limit lower="-3" upper="3" velocity="1" effort="1"/></joint></robot>)", ".");
  const Chain chain = make_chain(m, "a", "c", Vec3(0.3, 0.1, 0.0));
  VecX q(2);
  q << 0.2, 0.7;
  expect_jacobian_matches_fd(m, chain, q);
}

TEST(Chain, BadChainsAreInputErrors) {
  const Model m = load_model(test::hubo_urdf());
  EXPECT_THROW(make_chain(m, "Torso", "noSuchLink"), InputError);
  EXPECT_THROW(make_chain(m, "rightPalmDummy", "Torso"), InputError);
  EXPECT_THROW(make_chain(m, "Body_LSP", "rightPalmDummy"), InputError);
  EXPECT_THROW(make_chain(m, "Torso", "rightPalmDummy", Vec3(0, std::nan(""), 0)), InputError);
}

}  // namespace
}  // namespace throwmap

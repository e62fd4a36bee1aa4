// reroot(): the same robot held at another link. Oracle: the world pose of every shape
// and centre of mass of the re-rooted tree equals that of the loaded tree moved by one
// rigid motion G(q) (the one that keeps the held link where it was placed), whatever the
// new link frames are; at the placing pose G is the identity.
#include <gtest/gtest.h>

#include <random>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/model_reroot.hpp"

namespace throwmap {
namespace {

VecX random_q(const Model& m, std::mt19937_64& rng) {
  VecX q = m.zero_configuration();
  for (int i = 0; i < m.nq(); ++i) {
    const Joint& j = m.q_joint(i);
    const double lo = std::isfinite(j.lower) ? j.lower : -M_PI, hi = std::isfinite(j.upper) ? j.upper : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo, hi)(rng);
  }
  return q;
}

// Largest distance between the world positions of a link's shape-frame corners and COM
// in the re-rooted tree and G times those of the loaded tree.
double worst_mismatch(const Model& a, const Model& b, const VecX& q, Iso3* G_out = nullptr) {
  KinematicsData ka(a), kb(b);
  forward_kinematics(a, q, ka);
  forward_kinematics(b, q, kb);
  const int r_a = *a.find_link(b.reroot_link), r_b = *b.find_link(b.reroot_link);
  // The held link's frame is not re-expressed (T_0 = I): G maps its old pose to its new one.
  const Iso3 G = kb.X_WL[static_cast<std::size_t>(r_b)] * ka.X_WL[static_cast<std::size_t>(r_a)].inverse();
  if (G_out) *G_out = G;
  double worst = 0;
  for (std::size_t la = 0; la < a.links.size(); ++la) {
    const Link& A = a.links[la];
    const auto lb = b.find_link(A.name);
    EXPECT_TRUE(lb.has_value()) << A.name;
    if (!lb) continue;
    const Link& B = b.links[static_cast<std::size_t>(*lb)];
    EXPECT_EQ(A.visuals.size(), B.visuals.size());
    EXPECT_EQ(A.collisions.size(), B.collisions.size());
    auto compare = [&](const Iso3& X_a, const Iso3& X_b) {
      for (const Vec3& c : {Vec3(0, 0, 0), Vec3(0.1, 0, 0), Vec3(0, 0.1, 0), Vec3(0, 0, 0.1)})
        worst = std::max(worst, ((G * X_a) * c - X_b * c).norm());
    };
    const Iso3& Xa = ka.X_WL[la];
    const Iso3& Xb = kb.X_WL[static_cast<std::size_t>(*lb)];
    for (std::size_t s = 0; s < A.visuals.size() && s < B.visuals.size(); ++s) compare(Xa * A.visuals[s].X_LG, Xb * B.visuals[s].X_LG);
    for (std::size_t s = 0; s < A.collisions.size() && s < B.collisions.size(); ++s)
      compare(Xa * A.collisions[s].X_LG, Xb * B.collisions[s].X_LG);
    worst = std::max(worst, (G * (Xa * A.inertial.p_LCom) - Xb * B.inertial.p_LCom).norm());
    // Rotational inertia about the COM, in world axes, moves with G's rotation.
    const Mat3 Ia = G.linear() * Xa.linear() * A.inertial.I_Com * Xa.linear().transpose() * G.linear().transpose();
    const Mat3 Ib = Xb.linear() * B.inertial.I_Com * Xb.linear().transpose();
    worst = std::max(worst, (Ia - Ib).cwiseAbs().maxCoeff());
  }
  return worst;
}

TEST(ModelReroot, HuboHeldAtTheHipIsTheSameRobot) {
  const Model& H = test::hubo();
  const Model R = reroot(H, "Hip");
  EXPECT_EQ(R.links.front().name, anchor_link_name("Hip"));
  EXPECT_EQ(R.links.size(), H.links.size() + 1);
  ASSERT_EQ(R.nq(), H.nq());
  for (int i = 0; i < H.nq(); ++i) {
    EXPECT_EQ(R.q_joint(i).name, H.q_joint(i).name);
    EXPECT_EQ(R.q_joint(i).lower, H.q_joint(i).lower);
    EXPECT_EQ(R.q_joint(i).upper, H.q_joint(i).upper);
  }
  // Topological order: every parent before its children.
  for (std::size_t l = 1; l < R.links.size(); ++l) EXPECT_LT(R.links[l].parent_link, static_cast<int>(l));
  // TY is now the torso's parent joint, turning it about the same (negated) axis.
  const Joint& ty = R.joints[static_cast<std::size_t>(*R.find_joint("TY"))];
  EXPECT_EQ(R.links[static_cast<std::size_t>(ty.parent_link)].name, "Hip");
  EXPECT_EQ(R.links[static_cast<std::size_t>(ty.child_link)].name, "Torso");
  EXPECT_NEAR(R.total_mass(), H.total_mass(), 1e-12);
  EXPECT_EQ(R.collision_hash(), H.hash());
  EXPECT_NE(R.hash(), H.hash());

  // At the placing (home) pose the world does not move.
  Iso3 G;
  EXPECT_LT(worst_mismatch(H, R, H.home_configuration(), &G), 1e-12);
  EXPECT_LT((G.matrix() - Iso3::Identity().matrix()).cwiseAbs().maxCoeff(), 1e-12);
  // Anywhere else, everything moves rigidly together; the hip stays put.
  std::mt19937_64 rng(7);
  const Iso3 X_WHip = [&] {
    KinematicsData k(R);
    forward_kinematics(R, R.home_configuration(), k);
    return k.X_WL[static_cast<std::size_t>(*R.find_link("Hip"))];
  }();
  KinematicsData kr(R);
  for (int t = 0; t < 50; ++t) {
    const VecX q = random_q(H, rng);
    EXPECT_LT(worst_mismatch(H, R, q), 1e-9) << t;
    forward_kinematics(R, q, kr);
    EXPECT_LT((kr.X_WL[static_cast<std::size_t>(*R.find_link("Hip"))].matrix() - X_WHip.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  }
  // The torso yaw now turns the torso about the vertical through the hip joint: TY turns
  // the hip by +q relative to the torso, so the torso by -q relative to the held hip.
  VecX q = H.home_configuration();
  q[*H.find_q("TY")] += 0.3;
  forward_kinematics(R, q, kr);
  const Mat3 R_WT = kr.X_WL[static_cast<std::size_t>(*R.find_link("Torso"))].linear();
  EXPECT_NEAR(std::atan2(R_WT(1, 0), R_WT(0, 0)), -0.3, 1e-12);
}

TEST(ModelReroot, ADeepLinkAndTheLoaderOption) {
  const Model& H = test::hubo();
  // A foot: six reversed leg joints and the torso yaw beyond them.
  const Model F = reroot(H, "rightFoot");
  std::mt19937_64 rng(11);
  for (int t = 0; t < 20; ++t) EXPECT_LT(worst_mismatch(H, F, random_q(H, rng)), 1e-9) << t;
  // Twice: the second re-rooting is a plain one of the first (its hash is still the loaded tree's).
  const Model FF = reroot(F, "Hip");
  EXPECT_EQ(FF.collision_hash(), H.hash());
  ModelLoadOptions o;
  o.root_link = "Hip";
  const Model L = load_model(test::hubo_urdf(), o);
  EXPECT_EQ(L.hash(), reroot(H, "Hip").hash());
  EXPECT_EQ(L.named_poses.size(), H.named_poses.size());
}

TEST(ModelReroot, BadInput) {
  const Model& H = test::hubo();
  EXPECT_THROW(reroot(H, "NoSuchLink"), InputError);
  EXPECT_THROW(reroot(H, "Hip", VecX::Zero(3)), InputError);
  // Already the root: the model as it is.
  EXPECT_EQ(reroot(H, H.links.front().name).hash(), H.hash());
  const Model R = reroot(H, "Hip");
  EXPECT_THROW(reroot(R, "Hip_anchor" + std::string("x")), InputError);
}

}  // namespace
}  // namespace throwmap

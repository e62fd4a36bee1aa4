#include "throwmap/collision_world.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "collision_world_impl.hpp"
#include "test_support.hpp"
#include "throwmap/acm_sampler.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

constexpr double kHalfPi = 1.5707963267948966;

const Model& three_link_arm() {
  static const Model model = load_model(test::data_dir() / "three_link_arm.urdf");
  return model;
}
const Model& mesh_only_arm() {
  static const Model model = load_model(test::data_dir() / "mesh_only_arm" / "mesh_only_arm.urdf");
  return model;
}
const Model& hubo() {
  static const Model model = load_model(test::hubo_urdf());
  return model;
}
// The shipped ACM when it matches, else a quick sampled one: with adjacent pairs only,
// the Hubo's hip and thigh proxies overlap in every pose.
const AllowedCollisionMatrix& hubo_acm() {
  static const AllowedCollisionMatrix acm = [] {
    std::string why;
    if (auto shipped = try_load_default_acm(hubo(), why)) return *shipped;
    return sample_acm(hubo(), {}, 3000, 1, 2);
  }();
  return acm;
}

CollisionOptions options_with(CollisionMode mode, double inflation) {
  CollisionOptions o;
  o.mode = mode;
  o.inflation = inflation;
  return o;
}

// Two vertical cylinders (r = 0.05, l = 0.2) whose axes are `x` apart: base and `b`, linked
// through a prismatic x joint and a revolute z joint, so the pair is not adjacent.
const Model& parallel_cylinders() {
  static const Model model = load_model_from_string(R"(<?xml version="1.0"?>
<robot name="parallel_cylinders">
  <link name="base"><collision><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision></link>
  <link name="slider"/>
  <link name="b"><collision><geometry><cylinder radius="0.05" length="0.2"/></geometry></collision></link>
  <joint name="x" type="prismatic"><parent link="base"/><child link="slider"/><axis xyz="1 0 0"/>
    <limit lower="0" upper="1" effort="1" velocity="1"/></joint>
  <joint name="yaw" type="revolute"><parent link="slider"/><child link="b"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
</robot>)",
                                                    test::data_dir());
  return model;
}

VecX pose(const Model& model, std::initializer_list<std::pair<const char*, double>> values) {
  VecX q = model.zero_configuration();
  for (const auto& [name, v] : values) q[*model.find_q(name)] = v;
  return q;
}

double pair_depth(const CollisionResult& r, const Model& m, const char* a, const char* b) {
  const int ia = *m.find_link(a), ib = *m.find_link(b);
  for (const auto& c : r.contacts)
    if ((c.link_a == ia && c.link_b == ib) || (c.link_a == ib && c.link_b == ia)) return c.depth;
  return -1.0;
}

TEST(CollisionWorld, ModeNames) {
  EXPECT_EQ(collision_mode_from_string("proxy"), CollisionMode::kProxy);
  EXPECT_EQ(collision_mode_from_string("mesh"), CollisionMode::kMesh);
  EXPECT_STREQ(to_string(CollisionMode::kMesh), "mesh");
  EXPECT_THROW(collision_mode_from_string("fcl"), InputError);
}

TEST(CollisionWorld, ParallelCylindersExactDepth) {
  const Model& m = parallel_cylinders();
  for (double inflation : {0.0, 0.05}) {
    const CollisionWorld world(m, options_with(CollisionMode::kProxy, inflation), adjacent_acm(m));
    ASSERT_EQ(world.checked_pairs().size(), 1u);
    CollisionScratch scratch(world);
    const double r = 0.05 * std::cbrt(1.0 + inflation);
    for (double gap : {0.09, 0.095, 0.099}) {
      const CollisionResult res = world.check(pose(m, {{"x", gap}}), scratch);
      ASSERT_FALSE(res.free) << gap;
      EXPECT_NEAR(pair_depth(res, m, "base", "b"), 2 * r - gap, 1e-3) << "gap " << gap << " inflation " << inflation;
      EXPECT_FALSE(world.is_free(pose(m, {{"x", gap}, {"yaw", 0.3}}), scratch));
    }
    for (double gap : {2 * r + 0.002, 0.2, 0.5}) {
      EXPECT_TRUE(world.check(pose(m, {{"x", gap}}), scratch).free) << gap;
      EXPECT_TRUE(world.is_free(pose(m, {{"x", gap}, {"yaw", 1.0}}), scratch)) << gap;
    }
  }
}

TEST(CollisionWorld, ThreeLinkArmKnownPoses) {
  const Model& m = three_link_arm();
  const CollisionWorld world(m, options_with(CollisionMode::kProxy, 0.0), adjacent_acm(m));
  CollisionScratch scratch(world);
  // Zero pose: link2 lies along x, its bottom 0.06 above the box.
  EXPECT_TRUE(world.is_free(m.zero_configuration(), scratch));
  EXPECT_TRUE(world.check(m.zero_configuration(), scratch).free);
  EXPECT_TRUE(world.check_reference(m.zero_configuration(), scratch).free);
  // j2 = pi/2: the arm points straight down into the box. link2 (r 0.04, z in [0, 0.3])
  // leaves the box (|x|, |y| <= 0.1) sideways after 0.1 + 0.04; link3 after 0.1 + 0.03.
  const VecX down = pose(m, {{"j2", kHalfPi}});
  const CollisionResult res = world.check(down, scratch);
  ASSERT_FALSE(res.free);
  EXPECT_NEAR(pair_depth(res, m, "base", "link2"), 0.14, 1e-3);
  EXPECT_NEAR(pair_depth(res, m, "base", "link3"), 0.13, 1e-3);
  EXPECT_FALSE(world.is_free(down, scratch));
  const CollisionResult ref = world.check_reference(down, scratch);
  EXPECT_FALSE(ref.free);
  EXPECT_EQ(ref.contacts.size(), res.contacts.size());
  // Folded elbow: link3 swings back over link2 but stays above the box.
  EXPECT_TRUE(world.is_free(pose(m, {{"j3", -2.0}}), scratch));
}

TEST(CollisionWorld, InflationScalesSizesByTheCubeRoot) {
  const Model& m = three_link_arm();
  const CollisionWorld plain(m, options_with(CollisionMode::kProxy, 0.0), {});
  for (double inflation : {0.05, 0.3}) {
    const CollisionWorld inflated(m, options_with(CollisionMode::kProxy, inflation), {});
    const double s = std::cbrt(1.0 + inflation);
    for (int l = 0; l < static_cast<int>(m.links.size()); ++l) {
      ASSERT_EQ(plain.link_shapes(l).size(), inflated.link_shapes(l).size());
      for (std::size_t k = 0; k < plain.link_shapes(l).size(); ++k) {
        const Shape& a = plain.link_shapes(l)[k];
        const Shape& b = inflated.link_shapes(l)[k];
        EXPECT_TRUE(a.X_LG.isApprox(b.X_LG));  // about the centre: the pose stays
        EXPECT_TRUE((b.half_extents - s * a.half_extents).norm() < 1e-12);
        EXPECT_NEAR(b.radius, s * a.radius, 1e-12);
        EXPECT_NEAR(b.length, s * a.length, 1e-12);
      }
    }
    // Volume grows by exactly 1 + inflation.
    const Shape& box0 = plain.link_shapes(0)[0];
    const Shape& box1 = inflated.link_shapes(0)[0];
    EXPECT_NEAR(box1.half_extents.prod() / box0.half_extents.prod(), 1.0 + inflation, 1e-12);
  }
}

TEST(CollisionWorld, MarginIsRecordedAndApplied) {
  const Model& m = three_link_arm();
  CollisionOptions o = options_with(CollisionMode::kProxy, 0.05);
  o.margin = 0.002;
  const CollisionWorld world(m, o, {});
  EXPECT_DOUBLE_EQ(world.options().margin, 0.002);
  for (const BulletPrim& p : world.impl().prims) {
    if (p.shape->getShapeType() == SPHERE_SHAPE_PROXYTYPE) continue;
    EXPECT_NEAR(p.shape->getMargin(), 0.002, 1e-7);
  }
  const std::string json = proxies_json(world);
  EXPECT_NE(json.find("\"margin\": 0.002"), std::string::npos);
}

TEST(CollisionWorld, BadInputThrows) {
  const Model& m = three_link_arm();
  const CollisionWorld world(m, {}, {});
  CollisionScratch scratch(world);
  EXPECT_THROW(world.is_free(VecX::Zero(m.nq() + 1), scratch), InputError);
  VecX q = m.zero_configuration();
  q[1] = std::nan("");
  EXPECT_THROW(world.check(q, scratch), InputError);
  EXPECT_THROW(CollisionWorld(m, {}, AllowedCollisionMatrix(2)), InputError);
  CollisionOptions bad;
  bad.inflation = -2;
  EXPECT_THROW(CollisionWorld(m, bad, {}), InputError);
}

// Fast loop against the btCollisionWorld oracle: same verdicts; a disagreement is only
// allowed for shallow contacts (below 6 mm by whichever side saw it): the oracle's
// btGjkPairDetector was measured to report 1-3 mm separation for cylinders that overlap
// by 2-5 mm (brute-force point sampling agrees with the fast loop there).
void expect_agreement(const CollisionWorld& world, int poses, std::uint64_t seed, bool right_arm_only,
                      bool expect_collisions = true) {
  const Model& m = world.model();
  CollisionScratch fast(world), ref(world), first_hit(world);
  int colliding = 0, grazing_mismatch = 0;
  std::vector<int> arm;
  if (right_arm_only)
    for (const char* j : {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"}) arm.push_back(*m.find_q(j));
  for (int i = 0; i < poses; ++i) {
    VecX q = sample_configuration(m, seed, static_cast<std::uint64_t>(i));
    if (right_arm_only) {
      VecX z = m.zero_configuration();
      z[*m.find_q("LSR")] = 0.15;  // at exact zero the inflated left wrist touches the thigh
      for (int k : arm) z[k] = q[k];
      q = z;
    }
    const CollisionResult a = world.check(q, fast);
    const CollisionResult b = world.check_reference(q, ref);
    EXPECT_EQ(world.is_free(q, first_hit), a.free) << "is_free vs check at pose " << i;
    colliding += a.free ? 0 : 1;
    if (a.free == b.free) continue;
    double deepest = 0;
    for (const auto& c : a.contacts) deepest = std::max(deepest, c.depth);
    for (const auto& c : b.contacts) deepest = std::max(deepest, c.depth);
    EXPECT_LT(deepest, 6e-3) << "pose " << i << ": fast " << a.free << " vs reference " << b.free;
    ++grazing_mismatch;
  }
  // Right-arm poses graze the body often, where the oracle's defect shows: 3% allowed.
  EXPECT_LE(grazing_mismatch, std::max(1, 3 * poses / 100));
  if (!right_arm_only && expect_collisions) {
    EXPECT_GT(colliding, 0);
  }
  if (right_arm_only) {
    EXPECT_LT(colliding, poses);
  }
}

TEST(CollisionWorld, ThreeLinkArmFastMatchesReference) {
  const Model& m = three_link_arm();
  const CollisionWorld world(m, options_with(CollisionMode::kProxy, 0.05), {});
  expect_agreement(world, 3000, 11, false);
}

TEST(CollisionWorld, HuboProxyFastMatchesReference) {
  const Model& m = hubo();
  const CollisionWorld world(m, options_with(CollisionMode::kProxy, 0.05), hubo_acm());
  expect_agreement(world, 3000, 21, false);
  expect_agreement(world, 2000, 22, true);
}

TEST(CollisionWorld, HuboMeshFastMatchesReference) {
  const Model& m = hubo();
  const CollisionWorld world(m, options_with(CollisionMode::kMesh, 0.0), hubo_acm());
  expect_agreement(world, 25, 31, false);
}

// Cached answers (static links) equal fresh ones, for right-arm motions on the Hubo.
TEST(CollisionWorld, CachedResultsMatchFreshScratch) {
  const Model& m = hubo();
  const CollisionWorld world(m, options_with(CollisionMode::kProxy, 0.05), hubo_acm());
  CollisionScratch cached(world);
  std::uint64_t before = 0;
  for (int i = 0; i < 300; ++i) {
    VecX q = m.zero_configuration();
    q[*m.find_q("LSR")] = 0.15;
    const VecX r = sample_configuration(m, 5, static_cast<std::uint64_t>(i));
    for (const char* j : {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"}) q[*m.find_q(j)] = r[*m.find_q(j)];
    if (i % 7 == 3) q[*m.find_q("LKP")] = r[*m.find_q("LKP")];  // now and then a leg moves too
    CollisionScratch fresh(world);
    const CollisionResult a = i % 2 ? world.check(q, cached) : CollisionResult{world.is_free(q, cached), {}, 0, 0};
    const CollisionResult b = world.check(q, fresh);
    ASSERT_EQ(a.free, b.free) << i;
    if (i % 2) {
      ASSERT_EQ(a.contacts.size(), b.contacts.size());
      for (std::size_t k = 0; k < a.contacts.size(); ++k) EXPECT_NEAR(a.contacts[k].depth, b.contacts[k].depth, 1e-6);
    }
  }
  EXPECT_GT(cached.cached_pairs_total(), before);
}

TEST(CollisionWorld, SharedWorldAcrossThreads) {
  const Model& m = hubo();
  const CollisionWorld world(m, options_with(CollisionMode::kProxy, 0.05), hubo_acm());
  const int n = 2000;
  std::vector<char> serial(n), parallel(n);
  {
    CollisionScratch s(world);
    for (int i = 0; i < n; ++i) serial[static_cast<std::size_t>(i)] = world.is_free(sample_configuration(m, 9, static_cast<std::uint64_t>(i)), s);
  }
  auto work = [&](int t) {
    CollisionScratch s(world);
    for (int i = t; i < n; i += 2) parallel[static_cast<std::size_t>(i)] = world.is_free(sample_configuration(m, 9, static_cast<std::uint64_t>(i)), s);
  };
  std::thread t1(work, 1);
  work(0);
  t1.join();
  EXPECT_EQ(serial, parallel);
}

TEST(CollisionWorld, MeshOnlyRobotWorksInBothModes) {
  const Model& m = mesh_only_arm();
  for (MeshProxyFit fit : {MeshProxyFit::kConvexHull, MeshProxyFit::kPrimitive}) {
    CollisionOptions o = options_with(CollisionMode::kProxy, 0.05);
    o.mesh_fit = fit;
    const CollisionWorld world(m, o, {});
    for (int l = 0; l < static_cast<int>(m.links.size()); ++l) {
      EXPECT_TRUE(world.link_has_geometry(l)) << m.links[static_cast<std::size_t>(l)].name;
      for (const Shape& s : world.link_shapes(l))
        EXPECT_EQ(s.type == ShapeType::kMesh, fit == MeshProxyFit::kConvexHull);
    }
    EXPECT_FALSE(world.checked_pairs().empty());
    expect_agreement(world, 1500, 41, false, false);
    const auto path = std::filesystem::temp_directory_path() / "throwmap_test_proxies.json";
    write_proxies_json(world, path);
    std::ifstream in(path);
    const auto j = nlohmann::json::parse(in);
    EXPECT_EQ(j.at("links").size(), m.links.size());
    EXPECT_EQ(j.at("mode"), "proxy");
    std::filesystem::remove(path);
  }
  const CollisionWorld mesh(m, options_with(CollisionMode::kMesh, 0.0), {});
  expect_agreement(mesh, 200, 42, false, false);
}

}  // namespace
}  // namespace throwmap

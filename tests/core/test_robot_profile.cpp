// Robot profiles: derived for a third-party humanoid (tests/data/vendor_humanoid) and for
// the Hubo (whose shipped files are its profile), written and read back, bad files refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "test_support.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/error.hpp"
#include "throwmap/proxy_coverage.hpp"
#include "throwmap/robot_profile.hpp"
#include "throwmap/srm_diagnosis.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {
namespace {

namespace fs = std::filesystem;

fs::path vendor_urdf() { return test::data_dir() / "vendor_humanoid" / "vendor_humanoid.urdf"; }

const Model& vendor() {
  static const Model model = load_model(vendor_urdf());
  return model;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() / ("throwmap_profile_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

ProfileOptions options_in(const fs::path& cache) {
  ProfileOptions o;
  o.cache_dir = cache;
  o.threads = 2;
  o.acm_samples = 4000;  // enough for the always / never pairs of this small robot
  return o;
}

TEST(ModelLoaderFloatingBase, IsFixedAtItsOriginByDefaultAndRefusedOnRequest) {
  const Model& m = vendor();
  ASSERT_EQ(m.fixed_floating_joints.size(), 1u);
  EXPECT_EQ(m.fixed_floating_joints[0], "floating_base_joint");
  const auto j = m.find_joint("floating_base_joint");
  ASSERT_TRUE(j);
  EXPECT_FALSE(m.joints[static_cast<std::size_t>(*j)].movable());
  ModelLoadOptions refuse;
  refuse.floating_base = FloatingBase::kRefuse;
  try {
    load_model(vendor_urdf(), refuse);
    FAIL() << "a refused floating joint loaded";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("floating_base_joint"), std::string::npos) << e.what();
  }
}

TEST(RobotProfile, TheVendorHumanoidIsDerivedFromItsTree) {
  const TempDir cache("derive");
  const RobotProfile p = load_robot_profile(vendor(), "", options_in(cache.path));
  ASSERT_EQ(p.chains.size(), 2u);
  EXPECT_EQ(p.chains[0].name, "right");
  EXPECT_EQ(p.chains[0].base, "chest");
  EXPECT_EQ(p.chains[0].tip, "r_hand");
  EXPECT_EQ(p.chains[1].name, "left");
  EXPECT_EQ(p.chains[1].tip, "l_hand");
  EXPECT_EQ(derive_chain_base(vendor(), "r_hand"), "chest");
  EXPECT_EQ(derive_chain_base(vendor(), "r_foot"), "pelvis");
  // The feet's boxes end 0.80 m below the pelvis (make_robot.py: -0.06 - 0.05 - 0.32 - 0.32 - 0.05).
  EXPECT_EQ(p.floor_source, "feet");
  EXPECT_NEAR(p.floor_z, -0.80, 1e-6);
  EXPECT_EQ(p.feet, (std::vector<std::string>{"l_foot", "r_foot"}));
  // Two 0.22 x 0.12 m soles at y = +-0.09: the polygon spans x in [-0.09, 0.13], y in [-0.15, 0.15].
  ASSERT_GE(p.support_polygon.size(), 4u);
  Eigen::Vector2d lo(1e9, 1e9), hi(-1e9, -1e9);
  for (const auto& v : p.support_polygon) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  EXPECT_NEAR(lo.x(), -0.09, 1e-6);
  EXPECT_NEAR(hi.x(), 0.13, 1e-6);
  EXPECT_NEAR(lo.y(), -0.15, 1e-6);
  EXPECT_NEAR(hi.y(), 0.15, 1e-6);
  // Actuators: the URDF's effort and velocity, nothing defaulted (every joint has both).
  EXPECT_EQ(p.actuators_source, "urdf");
  const int rsp = *vendor().find_q("r_shoulder_pitch_joint");
  EXPECT_EQ(p.actuators.max_velocity[rsp], 20.0);
  EXPECT_EQ(p.actuators.max_torque[rsp], 120.0);
  for (const std::string& w : p.warnings) EXPECT_EQ(w.find("default"), std::string::npos) << w;
  // The chest's hull overlaps the upper arms at zero (under the sampled ACM too): the rest
  // pose was searched, moving the arms only.
  EXPECT_EQ(p.rest_source, "search");
  for (const char* still : {"waist_yaw_joint", "head_yaw_joint", "r_knee_joint", "l_hip_pitch_joint"})
    EXPECT_EQ(p.rest[*vendor().find_q(still)], 0.0) << still;
  // The rest pose is free of self-collision under the profile's (sampled) ACM.
  ASSERT_TRUE(p.proxy_acm);
  const CollisionWorld world(vendor(), CollisionOptions{}, *p.proxy_acm);
  CollisionScratch scratch(world);
  EXPECT_TRUE(world.is_free(p.rest, scratch));
  // The sampled ACM went to the cache, keyed by model hash and mode.
  EXPECT_TRUE(fs::exists(cache.path / "acm" / (hash_to_hex(vendor().hash()) + "-proxy.json")));
  EXPECT_FALSE(p.notes.empty());
}

TEST(RobotProfile, TheChestHullSwallowsTheShoulderButTheMeshDoesNot) {
  // The trait the test robot exists for: at the zero pose the chest's convex hull (proxy
  // mode, no ACM beyond adjacency) overlaps the shoulder-roll and upper-arm links; the
  // real meshes are clear of each other.
  const Model& m = vendor();
  CollisionOptions proxy;
  proxy.inflation = 0.0;
  const CollisionWorld hull(m, proxy, adjacent_acm(m));
  CollisionScratch s1(hull);
  const CollisionResult r = hull.check(m.zero_configuration(), s1);
  bool chest_arm = false;
  for (const auto& c : r.contacts)
    chest_arm |= m.links[static_cast<std::size_t>(c.link_a)].name == "chest" &&
                 m.links[static_cast<std::size_t>(c.link_b)].name.find("r_upper_arm") != std::string::npos;
  EXPECT_TRUE(chest_arm);
  CollisionOptions mesh;
  mesh.mode = CollisionMode::kMesh;
  const CollisionWorld shells(m, mesh, adjacent_acm(m));
  CollisionScratch s2(shells);
  EXPECT_TRUE(shells.is_free(m.zero_configuration(), s2));
}

TEST(RobotProfile, TheRestPoseIsFreeInMeshModeToo) {
  // The rest pose is searched in proxy mode; the shells (mesh mode, adjacent pairs only for
  // the vendor robot, the shipped acm_mesh.json for the Hubo) are free there as well.
  const TempDir cache("mesh");
  const RobotProfile v = load_robot_profile(vendor(), "", options_in(cache.path));
  CollisionOptions mesh;
  mesh.mode = CollisionMode::kMesh;
  const CollisionWorld vw(vendor(), mesh, adjacent_acm(vendor()));
  CollisionScratch vs(vw);
  EXPECT_TRUE(vw.is_free(v.rest, vs));
  const RobotProfile h = load_robot_profile(test::hubo(), "", options_in(cache.path));
  const CollisionWorld hw(test::hubo(), mesh, load_default_acm(test::hubo(), CollisionMode::kMesh));
  CollisionScratch hs(hw);
  EXPECT_TRUE(hw.is_free(h.rest, hs));
}

TEST(RobotProfile, TheCachedAcmIsReusedNotResampled) {
  const TempDir cache("reuse");
  const RobotProfile first = load_robot_profile(vendor(), "", options_in(cache.path));
  const RobotProfile second = load_robot_profile(vendor(), "", options_in(cache.path));
  EXPECT_TRUE(second.notes.empty()) << second.notes.front();  // nothing sampled the second time
  ASSERT_TRUE(first.proxy_acm && second.proxy_acm);
  for (int a = 0; a < first.proxy_acm->size(); ++a)
    for (int b = 0; b < first.proxy_acm->size(); ++b)
      ASSERT_EQ(first.proxy_acm->reason(a, b), second.proxy_acm->reason(a, b));
}

TEST(RobotProfile, TheHuboShippedFilesAreItsProfile) {
  const TempDir cache("hubo");
  const RobotProfile p = load_robot_profile(test::hubo(), "", options_in(cache.path));
  ASSERT_GE(p.chains.size(), 2u);
  EXPECT_EQ(p.chains[0].name, "right");
  EXPECT_EQ(p.chains[0].base, "Torso");
  EXPECT_EQ(p.chains[0].tip, "rightHandGrasp");
  EXPECT_EQ(p.chains[1].tip, "leftHandGrasp");
  // The soles (conventions.sole): exactly the simulator's Hubo floor, so nothing moves.
  EXPECT_EQ(p.floor_z, SimulationOptions{}.floor_z);
  EXPECT_EQ(p.rest_source, "home");
  EXPECT_TRUE(p.rest == test::hubo().home_configuration());
  const ActuatorLimits shipped = default_actuator_limits(test::hubo());
  EXPECT_TRUE(p.actuators.max_velocity == shipped.max_velocity);
  EXPECT_TRUE(p.actuators.max_torque == shipped.max_torque);
  EXPECT_TRUE(p.actuators.caps.max_acceleration == shipped.caps.max_acceleration);
  EXPECT_TRUE(p.actuators.shutdown_torque == shipped.shutdown_torque);
  EXPECT_TRUE(p.notes.empty());  // acm.json beside the URDF: nothing sampled
  EXPECT_TRUE(fs::is_empty(cache.path));
}

TEST(RobotProfile, AWrittenProfileReadsBackTheSame) {
  const TempDir dir("roundtrip");
  const RobotProfile p = load_robot_profile(vendor(), "", options_in(dir.path / "cache"));
  const fs::path file = dir.path / "profile.json";
  std::ofstream(file) << robot_profile_json(p, vendor());
  const RobotProfile q = load_robot_profile(vendor(), file, options_in(dir.path / "cache"));
  EXPECT_EQ(q.path, file.string());
  ASSERT_EQ(q.chains.size(), p.chains.size());
  for (std::size_t i = 0; i < p.chains.size(); ++i) {
    EXPECT_EQ(q.chains[i].base, p.chains[i].base);
    EXPECT_EQ(q.chains[i].tip, p.chains[i].tip);
  }
  EXPECT_TRUE(q.rest == p.rest);
  EXPECT_EQ(q.rest_source, "profile");
  EXPECT_EQ(q.floor_z, p.floor_z);
  EXPECT_EQ(q.floor_source, "profile");
  EXPECT_EQ(q.support_polygon.size(), p.support_polygon.size());
  EXPECT_TRUE(q.actuators.max_velocity == p.actuators.max_velocity);
  EXPECT_TRUE(q.actuators.max_torque == p.actuators.max_torque);
  EXPECT_EQ(q.actuators_source, "profile");
}

TEST(RobotProfile, EditedFieldsWinAndBadOnesAreRefused) {
  const TempDir dir("edit");
  const ProfileOptions o = options_in(dir.path / "cache");
  auto load_text = [&](const std::string& text) {
    const fs::path f = dir.path / "p.json";
    std::ofstream(f) << text;
    return load_robot_profile(vendor(), f, o);
  };
  const RobotProfile p = load_text(R"({"chains": [{"tip": "l_hand"}], "floor_z": -0.9,
                                       "actuators": {"joints": {"l_elbow_joint": {"max_velocity_rad_s": 3}}}})");
  ASSERT_EQ(p.chains.size(), 1u);
  EXPECT_EQ(p.chains[0].base, "chest");  // derived for the given tip
  EXPECT_EQ(p.floor_z, -0.9);
  EXPECT_EQ(p.actuators.max_velocity[*vendor().find_q("l_elbow_joint")], 3.0);
  EXPECT_EQ(p.actuators.max_torque[*vendor().find_q("l_elbow_joint")], 80.0);  // the URDF's, under the profile
  struct Bad {
    std::string text, field;
  };
  const std::vector<Bad> bad = {
      {"[1, 2]", "p.json"},
      {"{\"flor_z\": 1}", "flor_z"},
      {"{\"floor_z\": \"low\"}", "floor_z"},
      {"{\"chains\": [{\"tip\": \"no_such_link\"}]}", "chains[0].tip"},
      {"{\"rest_pose\": {\"no_such_joint\": 0}}", "rest_pose.no_such_joint"},
      {"{\"rest_pose\": {\"r_elbow_joint\": 1.0}}", "rest_pose"},  // outside [-2.4, 0]
      {"{\"actuators\": {\"joints\": {\"r_elbow_joint\": {\"max_torque_Nm\": -1}}}}", "r_elbow_joint.max_torque_Nm"},
      {"not json", "p.json"},
  };
  for (const Bad& b : bad) {
    try {
      load_text(b.text);
      ADD_FAILURE() << "accepted: " << b.text;
    } catch (const InputError& e) {
      EXPECT_NE(e.field().find(b.field), std::string::npos) << b.text << " -> " << e.field() << ": " << e.rule();
    }
  }
  EXPECT_THROW(load_robot_profile(vendor(), dir.path / "missing.json", o), InputError);
}

TEST(RobotProfile, ARestPoseInCollisionIsSearchedAwayFrom) {
  // The shoulder-roll links allowed (always inside the chest hull), the upper arms not:
  // the hull overlaps them by ~2.5 mm at zero, so the zero pose collides; with this ACM
  // given as a file, the search finds a free pose nearby (the arms rolled out a little).
  const TempDir dir("search");
  AllowedCollisionMatrix allowed = adjacent_acm(vendor());
  for (const char* roll : {"r_shoulder_roll_link", "l_shoulder_roll_link"})
    allowed.set(*vendor().find_link("chest"), *vendor().find_link(roll), AllowReason::kUser);
  save_acm(allowed, vendor(), dir.path / "acm.json");
  std::ofstream(dir.path / "p.json") << R"({"acm": "acm.json"})";
  const RobotProfile p = load_robot_profile(vendor(), dir.path / "p.json", options_in(dir.path / "cache"));
  EXPECT_EQ(p.rest_source, "search");
  ASSERT_FALSE(p.warnings.empty());
  const CollisionWorld world(vendor(), CollisionOptions{}, allowed);
  CollisionScratch scratch(world);
  EXPECT_FALSE(world.is_free(vendor().zero_configuration(), scratch));
  EXPECT_TRUE(world.is_free(p.rest, scratch));
  EXPECT_TRUE(vendor().within_limits(p.rest));
  EXPECT_LE((p.rest - vendor().zero_configuration()).cwiseAbs().maxCoeff(), 0.5 + 1e-12);
  // Only the arms' joints moved (the legs, waist and head stay at zero).
  for (const char* still : {"waist_yaw_joint", "head_yaw_joint", "r_knee_joint", "l_hip_pitch_joint", "r_elbow_joint"})
    EXPECT_EQ(p.rest[*vendor().find_q(still)], 0.0) << still;
}

TEST(RobotProfile, ATargetOnTheFloorIsTwoNumbers) {
  ThrowRequestLimits limits;
  limits.floor_z = -0.8;
  const ThrowRequest r = throw_request_from_json(nlohmann::json::parse(R"({"target": [2.0, 0.5]})"), vendor(), {}, limits);
  EXPECT_EQ(r.p_WT, Vec3(2.0, 0.5, -0.8 + SimulationOptions{}.ball_radius));
  EXPECT_THROW(throw_request_from_json(nlohmann::json::parse(R"({"target": [2.0, 0.5]})"), vendor()), InputError);
  EXPECT_THROW(throw_request_from_json(nlohmann::json::parse(R"({"target": [2.0]})"), vendor(), {}, limits), InputError);
}

TEST(SrmDiagnosis, AnEmptyMapNamesThePairsThatRejectedItsSamples) {
  // Adjacent pairs only, the right arm: every sample has the shoulder-roll link inside the
  // chest's hull.
  const CollisionWorld world(vendor(), CollisionOptions{}, adjacent_acm(vendor()));
  SrmRequest r;
  r.chain_base = "chest";
  r.chain_tip = "r_hand";
  r.samples = 300;
  r.seed = 1;
  const SparseReachableMap map = build_srm(world, r);
  ASSERT_TRUE(srm_degenerate(map)) << map.size() << " kept";
  const auto pairs = srm_rejecting_pairs(world, map, 200);
  ASSERT_FALSE(pairs.empty());
  EXPECT_EQ(pairs[0].a, "chest");
  EXPECT_GE(pairs[0].samples, 190u);
  const auto w = srm_warnings(world, map);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[1].find("chest-"), std::string::npos) << w[1];
}

TEST(ProxyCoverageWithParent, CountsTheParentsProxiesToo) {
  // The union of a link's and its parent's proxies holds at least what the link's own do;
  // the vendor's hands have only a visual, so neither covers them (issue 13).
  for (const Model* m : {&test::hubo(), &vendor()}) {
    const CollisionWorld world(*m, CollisionOptions{}, adjacent_acm(*m));
    const CoverageReport r = proxy_coverage(world);
    EXPECT_GE(r.inside_with_parent, r.inside) << m->name;
    for (const LinkCoverage& c : r.links) {
      EXPECT_GE(c.inside_with_parent, c.inside) << c.name;
      EXPECT_LE(c.inside_with_parent, c.vertices) << c.name;
    }
    if (m == &vendor()) {
      const auto hand = std::find_if(r.links.begin(), r.links.end(), [](const LinkCoverage& c) { return c.name == "r_hand"; });
      ASSERT_NE(hand, r.links.end());
      EXPECT_EQ(hand->proxies, 0u);
      EXPECT_EQ(hand->inside, 0u);
    }
  }
}

}  // namespace
}  // namespace throwmap

// Loading URDFs: the shipped Hubo against the published facts, and bad input.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

nlohmann::json facts() {
  std::ifstream in(test::hubo_facts());
  return nlohmann::json::parse(in);
}

Vec3 vec3(const nlohmann::json& j) { return Vec3(j[0].get<double>(), j[1].get<double>(), j[2].get<double>()); }

// Expects load to throw InputError whose message contains every fragment.
template <typename F>
void expect_input_error(F&& load, std::initializer_list<std::string> fragments) {
  try {
    load();
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    for (const auto& f : fragments) EXPECT_NE(std::string(e.what()).find(f), std::string::npos) << e.what();
  }
}

TEST(ModelLoader, HuboHasEveryJointOfTheFacts) {
  const Model model = load_model(test::hubo_urdf());
  const auto f = facts();
  int movable = 0;
  for (const auto& j : f["joints"]) {
    const auto ji = model.find_joint(j["name"]);
    ASSERT_TRUE(ji) << j["name"];
    const Joint& joint = model.joints[static_cast<std::size_t>(*ji)];
    EXPECT_EQ(model.links[static_cast<std::size_t>(joint.parent_link)].name, j["parent"]);
    EXPECT_EQ(model.links[static_cast<std::size_t>(joint.child_link)].name, j["child"]);
    if (j.value("fixed", false)) {
      EXPECT_EQ(joint.type, JointType::kFixed);
      continue;
    }
    ++movable;
    EXPECT_TRUE(joint.axis.isApprox(vec3(j["axis_world"]), 1e-12)) << joint.name;
    EXPECT_NEAR(joint.lower, j["limits_deg"][0].get<double>() * M_PI / 180.0, 1e-12) << joint.name;
    EXPECT_NEAR(joint.upper, j["limits_deg"][1].get<double>() * M_PI / 180.0, 1e-12) << joint.name;
    EXPECT_GT(joint.max_velocity, 0.0) << joint.name;
    EXPECT_GT(joint.max_effort, 0.0) << joint.name;
  }
  // waist + 3 neck + 2x7 arm + 2x6 leg
  EXPECT_EQ(movable, 1 + 3 + 14 + 12);
  EXPECT_EQ(model.nq(), movable);
}

TEST(ModelLoader, HuboZeroPoseMatchesFacts) {
  const Model model = load_model(test::hubo_urdf());
  KinematicsData data(model);
  forward_kinematics(model, model.zero_configuration(), data);
  const auto f = facts();
  // Every joint anchor is the child link origin at the zero pose, world-aligned.
  for (const auto& j : f["joints"]) {
    const int child = *model.find_link(j["child"]);
    EXPECT_TRUE(data.X_WL[static_cast<std::size_t>(child)].translation().isApprox(vec3(j["anchor_world"]), 1e-9))
        << j["name"] << ": " << data.X_WL[static_cast<std::size_t>(child)].translation().transpose();
    EXPECT_TRUE(data.X_WL[static_cast<std::size_t>(child)].linear().isIdentity(1e-12));
  }
  // The issue's example: the right wrist centre.
  const int wrist = *model.find_link("rightUJoint");
  EXPECT_NEAR((data.X_WL[static_cast<std::size_t>(wrist)].translation() - Vec3(-0.001622, -0.2145, -0.341941)).norm(),
              0.0, 1e-9);
  // Centres of mass and masses.
  for (const auto& l : f["links"]) {
    if (!l.contains("mass_kg")) continue;
    const Link& link = model.links[static_cast<std::size_t>(*model.find_link(l["name"]))];
    EXPECT_NEAR(link.inertial.mass, l["mass_kg"].get<double>(), 1e-12) << link.name;
    const Vec3 p_WCom = data.X_WL[static_cast<std::size_t>(*model.find_link(l["name"]))] * link.inertial.p_LCom;
    EXPECT_TRUE(p_WCom.isApprox(vec3(l["com_world"]), 1e-9)) << link.name;
    if (l.contains("inertia_about_com")) {
      for (int k = 0; k < 9; ++k)
        EXPECT_NEAR(link.inertial.I_Com(k / 3, k % 3), l["inertia_about_com"][static_cast<std::size_t>(k)].get<double>(),
                    1e-15)
            << link.name;
    }
  }
}

TEST(ModelLoader, HuboCollisionPrimitivesMatchFacts) {
  const Model model = load_model(test::hubo_urdf());
  KinematicsData data(model);
  forward_kinematics(model, model.zero_configuration(), data);
  const auto f = facts();
  for (const auto& l : f["links"]) {
    if (!l.contains("collision_primitives")) continue;
    const int li = *model.find_link(l["name"]);
    const Link& link = model.links[static_cast<std::size_t>(li)];
    ASSERT_EQ(link.collisions.size(), l["collision_primitives"].size()) << link.name;
    for (std::size_t k = 0; k < link.collisions.size(); ++k) {
      const auto& p = l["collision_primitives"][k];
      const Shape& s = link.collisions[k];
      const Iso3 X_WG = data.X_WL[static_cast<std::size_t>(li)] * s.X_LG;
      if (p["type"] == "cylinder") {
        ASSERT_EQ(s.type, ShapeType::kCylinder);
        EXPECT_TRUE(X_WG.translation().isApprox(vec3(p["center_world"]), 1e-9)) << link.name;
        // Cylinder axis (geometry z) parallel to the published axis.
        EXPECT_NEAR(std::abs(X_WG.linear().col(2).dot(vec3(p["axis_world"]).normalized())), 1.0, 1e-9) << link.name;
        EXPECT_NEAR(s.radius, p["radius"].get<double>(), 1e-12);
        EXPECT_NEAR(s.length, p["length"].get<double>(), 1e-12);
      } else if (p["type"] == "box") {
        ASSERT_EQ(s.type, ShapeType::kBox);
        EXPECT_TRUE(X_WG.translation().isApprox(vec3(p["center_world"]), 1e-9)) << link.name;
        EXPECT_TRUE(s.half_extents.isApprox(vec3(p["half_extents"]), 1e-12)) << link.name;
      } else {
        ASSERT_EQ(s.type, ShapeType::kMesh) << link.name;
        ASSERT_TRUE(s.mesh);
        EXPECT_TRUE(X_WG.translation().isApprox(vec3(p["mesh_origin_world"]), 1e-9)) << link.name;
      }
    }
  }
}

TEST(ModelLoader, HuboShellsAreHighPoly) {
  const Model model = load_model(test::hubo_urdf());
  std::size_t triangles = 0;
  for (const auto& l : model.links)
    for (const auto& v : l.visuals)
      if (v.mesh) triangles += v.mesh->triangles.size();
  EXPECT_GT(triangles, 200000u);
  EXPECT_LT(triangles, 320000u);
}

TEST(ModelLoader, TopologicalOrder) {
  const Model model = load_model(test::hubo_urdf());
  EXPECT_EQ(model.links[0].name, "Torso");
  for (std::size_t i = 1; i < model.links.size(); ++i) EXPECT_LT(model.links[i].parent_link, static_cast<int>(i));
}

TEST(ModelLoader, HashIsStableAndSensitive) {
  const Model a = load_model(test::hubo_urdf());
  const Model b = load_model(test::hubo_urdf());
  EXPECT_EQ(a.hash(), b.hash());
  Model c = a;
  c.joints[3].upper += 1e-6;
  EXPECT_NE(a.hash(), c.hash());
}

TEST(ModelLoader, PackageUrisAndRelativePathsResolve) {
  const Model model = load_model(test::data_dir() / "mesh_only_arm" / "mesh_only_arm.urdf");
  int meshes = 0;
  for (const auto& l : model.links)
    for (const auto& c : l.collisions) {
      EXPECT_EQ(c.type, ShapeType::kMesh);
      ASSERT_TRUE(c.mesh);
      EXPECT_FALSE(c.mesh->triangles.empty());
      ++meshes;
    }
  EXPECT_GT(meshes, 1);
}

TEST(ModelLoader, MissingFile) {
  expect_input_error([] { load_model(test::data_dir() / "does_not_exist.urdf"); }, {"does_not_exist.urdf", "cannot be opened"});
}

TEST(ModelLoader, NotXml) {
  expect_input_error([] { load_model(test::data_dir() / "bad" / "not_xml.urdf"); }, {"not_xml.urdf", "XML"});
}

TEST(ModelLoader, UnknownJointType) {
  expect_input_error([] { load_model(test::data_dir() / "bad" / "unknown_joint_type.urdf"); }, {"j_bad", "weird"});
}

TEST(ModelLoader, MissingMesh) {
  expect_input_error([] { load_model(test::data_dir() / "bad" / "missing_mesh.urdf"); }, {"link '", "does not exist"});
}

TEST(ModelLoader, NanOrigin) {
  expect_input_error([] { load_model(test::data_dir() / "bad" / "nan_origin.urdf"); }, {"j_nan", "origin xyz"});
}

constexpr const char* kTwoLinks = R"(<robot name="r">
  <link name="a"/><link name="b"><collision><geometry>%GEOM%</geometry></collision></link>
  <joint name="j" type="revolute"><parent link="a"/><child link="b"/><axis xyz="%AXIS%"/>
    <limit lower="-1" upper="1" velocity="1" effort="1"/></joint></robot>)";

std::string two_links(const std::string& geom, const std::string& axis = "0 0 1") {
  std::string s = kTwoLinks;
  s.replace(s.find("%GEOM%"), 6, geom);
  s.replace(s.find("%AXIS%"), 6, axis);
  return s;
}

TEST(ModelLoader, StringErrorsNameTheElement) {
  expect_input_error([] { load_model_from_string(two_links("<box size=\"1 -1 1\"/>"), "."); }, {"link 'b'", "box size", "positive"});
  expect_input_error([] { load_model_from_string(two_links("<cylinder radius=\"0.1\"/>"), "."); }, {"link 'b'", "length"});
  expect_input_error([] { load_model_from_string(two_links("<capsule radius=\"0.1\" length=\"1\"/>"), "."); }, {"capsule"});
  expect_input_error([] { load_model_from_string(two_links("<sphere radius=\"1\"/>", "0 0 0"), "."); }, {"joint 'j' axis"});
  expect_input_error([] { load_model_from_string(two_links("<sphere radius=\"1\"/>", "0 inf 0"), "."); }, {"joint 'j' axis"});
  const Model ok = load_model_from_string(two_links("<sphere radius=\"1\"/>"), ".");
  EXPECT_EQ(ok.nq(), 1);
  EXPECT_EQ(ok.links[1].collisions[0].type, ShapeType::kSphere);
}

TEST(ModelLoader, WithinLimits) {
  const Model model = load_model_from_string(two_links("<sphere radius=\"1\"/>"), ".");
  EXPECT_TRUE(model.within_limits(VecX::Constant(1, 0.5)));
  EXPECT_FALSE(model.within_limits(VecX::Constant(1, 1.5)));
  EXPECT_FALSE(model.within_limits(VecX::Constant(1, std::nan(""))));
  EXPECT_FALSE(model.within_limits(VecX::Zero(2)));
}

}  // namespace
}  // namespace throwmap

// A small fixed-base arm for the SRM tests: a torso box, a 3-joint right arm that can
// swing into it, a fixed grasp point, and a 1-joint left arm (static in the tests).
#pragma once

#include <filesystem>
#include <memory>
#include <string>

#include "throwmap/collision_world.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap::test {

inline const char* kSrmArmUrdf = R"(<?xml version="1.0"?>
<robot name="srm_test_arm">
  <link name="torso">
    <collision><geometry><box size="0.2 0.2 0.4"/></geometry></collision>
  </link>
  <joint name="r1" type="revolute">
    <parent link="torso"/><child link="r_upper"/>
    <origin xyz="0 -0.16 0.15"/><axis xyz="0 1 0"/><limit lower="-3.0" upper="3.0" effort="10" velocity="5"/>
  </joint>
  <link name="r_upper">
    <collision><origin xyz="0 0 -0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry></collision>
  </link>
  <joint name="r2" type="revolute">
    <parent link="r_upper"/><child link="r_shoulder2"/>
    <origin xyz="0 0 0"/><axis xyz="1 0 0"/><limit lower="-1.5" upper="1.5" effort="10" velocity="5"/>
  </joint>
  <link name="r_shoulder2"/>
  <joint name="r3" type="revolute">
    <parent link="r_shoulder2"/><child link="r_lower"/>
    <origin xyz="0 0 -0.2"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="0.2" effort="10" velocity="5"/>
  </joint>
  <link name="r_lower">
    <collision><origin xyz="0 0 -0.1"/><geometry><box size="0.04 0.04 0.2"/></geometry></collision>
  </link>
  <joint name="r_grasp_joint" type="fixed">
    <parent link="r_lower"/><child link="r_grasp"/><origin xyz="0 0 -0.25"/>
  </joint>
  <link name="r_grasp">
    <collision><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
  <joint name="l1" type="revolute">
    <parent link="torso"/><child link="l_upper"/>
    <origin xyz="0 0.16 0.15"/><axis xyz="0 1 0"/><limit lower="-1.0" upper="1.0" effort="10" velocity="5"/>
  </joint>
  <link name="l_upper">
    <collision><origin xyz="0 0 -0.1"/><geometry><box size="0.05 0.05 0.2"/></geometry></collision>
  </link>
</robot>
)";

inline CollisionOptions srm_arm_options() {
  CollisionOptions options;
  options.mode = CollisionMode::kProxy;
  options.inflation = 0.05;
  return options;
}

// Constructed in place: the world keeps a reference to the model.
struct SrmArm {
  Model model = load_model_from_string(kSrmArmUrdf, std::filesystem::temp_directory_path());
  CollisionWorld world{model, srm_arm_options(), AllowedCollisionMatrix()};
};

inline const SrmArm& srm_arm() {
  static const SrmArm arm;
  return arm;
}

inline SrmRequest srm_arm_request(std::uint64_t samples = 20000, std::uint64_t seed = 7) {
  SrmRequest r;
  r.chain_base = "torso";
  r.chain_tip = "r_grasp";
  r.samples = samples;
  r.seed = seed;
  return r;
}

}  // namespace throwmap::test

// Shared helpers for the test suite: paths to test data and the shipped assets.
#pragma once

#include <filesystem>
#include <string>

#include "throwmap/collision_world.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap::test {

inline std::filesystem::path data_dir() { return THROWMAP_TEST_DATA_DIR; }
inline std::filesystem::path assets_dir() { return THROWMAP_ASSETS_DIR; }
inline std::filesystem::path hubo_urdf() { return assets_dir() / "hubo_khr4" / "hubo_khr4.urdf"; }
inline std::filesystem::path hubo_facts() { return assets_dir() / "hubo_khr4" / "source" / "jaemi-hubo-khr4.json"; }

// The shipped Hubo, loaded once per test binary (loading parses ~270k triangles).
inline const Model& hubo() {
  static const Model model = load_model(hubo_urdf());
  return model;
}

// The Hubo right-arm map the planner works on (Torso -> rightHandGrasp, the seven arm
// joints, seed 1 unless given), sampled on two threads (the map does not depend on the count).
inline SparseReachableMap hubo_right_arm_srm(const CollisionWorld& world, std::uint64_t samples, std::uint64_t seed = 1) {
  SrmRequest r;
  r.chain_base = "Torso";
  r.chain_tip = "rightHandGrasp";
  r.active_joints = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
  r.samples = samples;
  r.seed = seed;
  SrmBuildOptions o;
  o.threads = 2;
  return build_srm(world, r, o);
}

}  // namespace throwmap::test

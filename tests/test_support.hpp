// Shared helpers for the test suite: paths to test data and the shipped assets.
#pragma once

#include <filesystem>
#include <string>

#include "throwmap/model_loader.hpp"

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

}  // namespace throwmap::test

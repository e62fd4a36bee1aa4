// Shared by cmd_model.cpp and cmd_collide.cpp: picking the ACM and parsing a pose.
#pragma once

#include <iostream>
#include <string>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/model.hpp"

namespace throwmap::cli {

// The --acm file when given (must match the model), else the shipped acm.json next to
// the URDF for the mode (acm.json / acm_mesh.json) when its hash matches, else adjacent_acm with a warning on stderr.
inline AllowedCollisionMatrix select_acm(const Model& model, const std::string& acm_path,
                                         CollisionMode mode = CollisionMode::kProxy) {
  if (!acm_path.empty()) return load_acm(model, acm_path, model.hash());
  std::string why;
  if (auto acm = try_load_default_acm(model, why, mode)) return *acm;
  std::cerr << "throwmap: warning: " << why << "; checking all non-adjacent pairs (adjacent_acm)\n";
  return adjacent_acm(model);
}

}  // namespace throwmap::cli

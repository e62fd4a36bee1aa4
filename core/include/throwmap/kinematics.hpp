// Forward kinematics of all link frames. The Model is constant; KinematicsData is the
// per-thread scratch (one per thread, like mjData / pinocchio::Data).
#pragma once

#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

struct KinematicsData {
  explicit KinematicsData(const Model& model);
  std::vector<Iso3> X_WL;  // pose of every link in the world (= root) frame
  // Link frames recomputed by the last update_kinematics() call (incremental FK).
  std::vector<char> moved;
  VecX q_last;             // configuration of the last update (NaN before the first)
};

// X_WL for every link at configuration q (size model.nq(), not range-checked: limits
// are the caller's business). Recomputes only links whose ancestor joints changed
// since the previous call on the same data; `moved` tells which.
void update_kinematics(const Model& model, const VecX& q, KinematicsData& data);

// Full recompute, ignoring the cache.
void forward_kinematics(const Model& model, const VecX& q, KinematicsData& data);

// Transform of one joint's motion: X_JC(q) for a revolute (rotation about axis) or
// prismatic (translation along axis) joint; identity for fixed.
Iso3 joint_motion(const Joint& joint, double q);

}  // namespace throwmap

// Internal to the planner: the shared state of ThrowPlanner (model, map, index, limits,
// scratch) and the two methods that use it (throw_planner.cpp: the paper's;
// executable_planner.cpp: the search on the physical actuator model).
#pragma once

#include <string>

#include <chrono>

#include "throwmap/inverse_dynamics.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/throw_planner.hpp"
#include "throwmap/throw_style.hpp"

namespace throwmap::detail {

// Peak torque / limit over commands [k0, k1) of a full trajectory q (rest before the
// first and after the last command, unless rest_before / rest_after say q is a part of a
// trajectory whose commands beyond it are unknown: then the sides of the reference that
// reach beyond q are not judged), with the ball held up to release_step. Uses the same
// differences and torque model as trajectory_feasibility. limits.max_torque 0 = unknown.
double torque_ratio_window(const Model& model, const std::vector<int>& chain_q, const PointMass& ball,
                           const std::vector<VecX>& q, int k0, int k1, double T_r, int release_step, double gravity,
                           const ActuatorLimits& limits, KinematicsData& data, bool rest_before, bool rest_after);

// Moves a candidate's line, commands and report into the plan (both methods keep the best).
void adopt_candidate(ThrowPlan& out, ThrowPlan&& cand);

}  // namespace throwmap::detail

namespace throwmap {

struct ThrowPlanner::Impl {
  const CollisionWorld& world;
  const Model& model;
  const SparseReachableMap& map;
  const SrmIndex& index;
  ActuatorLimits limits;
  SrmBinding binding;
  Iso3 X_WB = Iso3::Identity();
  Vec3 mean_B = Vec3::Zero();
  ArmFrame arm;
  KinematicsData kin;
  CollisionScratch scratch;
  std::vector<int> chain_q;
  std::uint64_t model_hash = 0;  // Model::hash() hashes every mesh: once, not per plan
  std::uint64_t srm_key = 0;

  Impl(const CollisionWorld& w, const SparseReachableMap& m, const SrmIndex& i, ActuatorLimits l);

  bool pose_ok(const VecX& q) { return model.within_limits(q, 1e-9) && world.is_free(q, scratch); }
  VecX chain_part(const VecX& q) const;
  VecX with_chain(VecX q, const VecX& c) const;

  ThrowPlan plan(const ThrowRequest& in);
  // V_e's inputs from a prepared request: target, release point, launch mode, pitch, gravity.
  static ReleaseRequest nominal_release(const ThrowRequest& r);
  // Validates r, fills its defaults and the plan's bookkeeping fields.
  void prepare(ThrowRequest& r, ThrowPlan& out, int& N);
  void plan_paper(ThrowPlan& out, int N);
  void plan_executable(ThrowPlan& out, int N, std::chrono::steady_clock::time_point t0);
  // Why nothing was found, as far as the joint speed limits alone show: the line's reach
  // bound over the whole map toward r's target (line_reach_bound.hpp).
  std::string line_bound_statement(const ThrowRequest& r) const;
  // Landing point, miss and feasible from the chosen line (both methods).
  void finish(ThrowPlan& out) const;
};

}  // namespace throwmap

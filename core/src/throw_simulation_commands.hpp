// Internal: the command trajectory resolved against the model (full-model commands per
// tick) and the reference the servo tracks between ticks.
#pragma once

#include <vector>

#include "throw_simulation_bullet.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::sim {

struct Commands {
  double T_r = 0.0;
  std::vector<VecX> Q;
  std::vector<int> columns;  // q index of every commanded joint
  int grasp_link = -1;
  int release_index = -1;
};

// InputError for malformed input (see simulate_throw).
Commands resolve(const Model& model, const CommandTrajectory& tr, const SimulationOptions& o);
void check_ball(const SimulationOptions& o);
BallParameters ball_parameters(const SimulationOptions& o);

// The reference at time t.
//  q_c, qd_ref: what the position / velocity loops track (linear: the chord between the
//  ticks and its slope; zoh: the tick held, zero velocity).
//  qd_cmd: the chord slope (reported as the commanded velocity).
//  qdd_cmd: the commanded acceleration for the report, the second difference at the
//  nearest tick.
//  qdd_ff: the acceleration the inverse-dynamics feedforward uses, consistent with the
//  velocity reference: for linear interpolation the velocity step at a tick as one
//  impulse over the step of length h that starts on the tick, zero elsewhere.
struct Reference {
  VecX q_c, qd_ref, qd_cmd, qdd_cmd, qdd_ff;
  int tick = 0;  // floor(t / T_r), clamped to the last command
};
void reference(const Commands& c, Interpolation interpolation, double t, double h, Reference& r);

}  // namespace throwmap::sim

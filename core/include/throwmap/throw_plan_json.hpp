// JSON forms of throw requests and plans, shared by the CLI (`throwmap plan`) and the
// server (/api/plans). A plan written by to_json() reads back with throw_plan_from_json()
// into a ThrowPlan whose trajectory, release, feasibility report and summary are equal
// (doubles are written round-trip exact); the candidate-search counters come back too.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "throwmap/model.hpp"
#include "throwmap/throw_planner.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {

// Caps on what one request may ask for (the server's request-time bound).
struct ThrowRequestLimits {
  int max_candidates = 20000;
  int max_solutions = 64;
  int max_ik_iterations = 10000;
  // The line has t_e / T_r + 1 points, each an IK solve; the commands at T_r fill the
  // trajectory: both bound the work one request can ask for.
  int max_line_points = 1000;
  double min_T_r = 1e-4;  // [s]
  double max_budget_ms = 60000.0;  // the executable search's clock
  // The robot's floor [m] (its profile's floor_z): a target [x, y] lands there, the ball's
  // centre one ball radius up. Unset: a target needs [x, y, z].
  std::optional<double> floor_z;
};

// Fields (all optional, `base` supplies the rest): method ("paper" | "executable"),
// budget_ms, pitch_band_deg [lo, hi], release_window [lo, hi], target, release_point (null: the SRM
// mean), launch ("pitch" | "min_speed"), pitch_deg, gravity, t_e, T_r, d,
// ik {method, gain, damping, max_iterations, tolerance, max_step}, max_candidates,
// solutions, seed, style, entry, release_index, retarget, ball_mass, velocity_scale,
// acceleration_scale, q_initial {joint: rad} (over the model's home pose).
// InputError naming the field ("ik.gain", "q_initial.RSP") for unknown fields, wrong
// types, non-finite numbers and values over `limits` (T_r below min_T_r, more than
// max_line_points line points); the planner checks the rest.
ThrowRequest throw_request_from_json(const nlohmann::json& j, const Model& model, ThrowRequest base = {},
                                     const ThrowRequestLimits& limits = {});
nlohmann::json to_json(const ThrowRequest& request, const Model& model);

// The whole plan: status, request, release, line, feasibility, trajectory (chain joints
// per row; the other joints hold request.q_initial).
nlohmann::json to_json(const ThrowPlan& plan, const Model& model);
// InputError when the JSON is not a plan of this model.
ThrowPlan throw_plan_from_json(const nlohmann::json& j, const Model& model);

// t, phase, then one column per chain joint.
std::string trajectory_csv(const ThrowPlan& plan);

// What the simulation executes: the commands at T_r (chain joints), the rest pose, the
// release tick, the planned release state and the target. InputError when the plan has
// no trajectory or its ball point is not the grasp link's origin.
CommandTrajectory command_trajectory(const ThrowPlan& plan);

// The options a simulation ran with, as its result reports them ("options": the CLI's
// `simulate` output, the server's result.json): dt, interpolation, bandwidth_hz,
// damping_ratio, feedforward, ideal, armature, shutdown, implicit_velocity_loop,
// drag_coefficient, ball_radius, ball_mass, floor_z (in this order; doubles exact).
nlohmann::ordered_json simulation_options_json(const SimulationOptions& options);
// A Monte Carlo result (to_json of MonteCarloResult) followed by the perturbations it drew
// from: seed, release_jitter_s, tracking_noise_rad, gain_jitter, mass_jitter.
nlohmann::ordered_json monte_carlo_json(const MonteCarloResult& result, const MonteCarloOptions& options);

}  // namespace throwmap

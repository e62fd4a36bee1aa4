// `throwmap simulate`: execute a throw plan in the Bullet simulation (issue #5), write
// the result JSON and the joint time series CSV; optionally a Monte Carlo landing scatter.
#include <charconv>
#include <cmath>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "commands.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/error.hpp"
#include "throwmap/robot_context.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::cli {

namespace {

// Flag defaults are core's (SimulationOptions, MonteCarloOptions), as text to parse.
struct SimulateArgs {
  std::string plan;
  bool ideal = false;
  std::string dt = default_text(SimulationOptions{}.dt);
  std::string interpolation;  // default: SimulationOptions' (cubic)
  std::string bandwidth = default_text(SimulationOptions{}.bandwidth_hz);
  std::string damping = default_text(SimulationOptions{}.damping_ratio);
  std::vector<std::string> kp, kd;
  std::string feedforward;  // default: RobotContext::feedforward(ideal)
  std::string drag = default_text(SimulationOptions{}.drag_coefficient);
  std::string time_cap = default_text(SimulationOptions{}.time_cap);
  std::string record_every = std::to_string(SimulationOptions{}.record_every);
  std::string monte_carlo = "0";  // no Monte Carlo unless asked
  std::string seed = std::to_string(MonteCarloOptions{}.seed);
  std::string jitter_ms = default_text(MonteCarloOptions{}.release_jitter_s * 1e3);
  std::string noise_rad = default_text(MonteCarloOptions{}.tracking_noise_rad);
  std::string gain_jitter = default_text(MonteCarloOptions{}.gain_jitter);
  std::string mass_jitter = default_text(MonteCarloOptions{}.mass_jitter);
  bool explicit_loop = false;
  bool no_armature = false;
  bool no_shutdown = false;
  std::string actuators;
  bool series = false;
  std::string out;
  std::string csv;
};

double number(const std::string& flag, const std::string& text) {
  double v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v))
    throw InputError(flag, "'" + text + "' is not a finite number");
  return v;
}

long integer(const std::string& flag, const std::string& text) {
  long v = 0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || v < 0)
    throw InputError(flag, "'" + text + "' is not a non-negative integer");
  return v;
}

// "--kp 500" sets every joint, "--kp RSP=800" one joint; applied in order over `base`.
VecX gains(const Model& model, const std::string& flag, const std::vector<std::string>& specs, const VecX& base) {
  VecX g = base;
  for (const std::string& s : specs) {
    const auto eq = s.find('=');
    if (eq == std::string::npos) {
      g.setConstant(number(flag, s));
      continue;
    }
    const std::string name = s.substr(0, eq);
    const auto qi = model.find_q(name);
    if (!qi) throw InputError(flag, "'" + name + "' is not a movable joint");
    g[*qi] = number(flag, s.substr(eq + 1));
  }
  return g;
}

std::string read_file(const std::string& path) {
  if (path == "-") {
    std::stringstream ss;
    ss << std::cin.rdbuf();
    return ss.str();
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("--plan", "cannot open '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A `throwmap plan` output (it has "request" and "status") or a command file.
CommandTrajectory read_commands(const Model& model, const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
  if (j.is_object() && j.contains("request") && j.contains("status"))
    return command_trajectory(throw_plan_from_json(j, model));
  return command_trajectory_from_json(text);
}

void run(const SimulateArgs& a, const GlobalOptions& global) {
  const SelectedRobot& robot = load_selected_robot(global);
  const Model& model = robot.model;
  const CommandTrajectory tr = read_commands(model, read_file(a.plan));
  // The robot stands on its own floor (the profile's), where the landing is measured.
  SimulationOptions o = robot.context.simulation_options();
  o.dt = number("--dt", a.dt);
  if (!a.interpolation.empty()) o.interpolation = interpolation_from_string(a.interpolation);
  o.implicit_velocity_loop = !a.explicit_loop;
  o.armature = !a.no_armature;
  o.shutdown = !a.no_shutdown;
  o.bandwidth_hz = number("--bandwidth", a.bandwidth);
  o.damping_ratio = number("--damping", a.damping);
  o.ideal = a.ideal;
  o.feedforward = a.feedforward.empty() ? robot.context.feedforward(a.ideal) : feedforward_from_string(a.feedforward);
  o.drag_coefficient = number("--drag", a.drag);
  o.time_cap = number("--time-cap", a.time_cap);
  o.record_every = static_cast<int>(integer("--record-every", a.record_every));
  const ActuatorLimits limits =
      a.actuators.empty() ? robot.profile.actuators : load_actuator_limits(model, a.actuators);
  if (!a.kp.empty() || !a.kd.empty()) {
    // Start from the default gains, then apply the flags.
    SimulationOptions probe = o;
    probe.time_cap = o.dt;
    probe.record_every = 0;
    const SimulationResult defaults = simulate_throw(model, limits, tr, probe);
    o.kp = gains(model, "--kp", a.kp, defaults.kp);
    o.kd = gains(model, "--kd", a.kd, defaults.kd);
  }
  const SimulationResult r = simulate_throw(model, limits, tr, o);
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(to_json(r, a.series));
  j["options"] = simulation_options_json(o);
  const long runs = integer("--monte-carlo", a.monte_carlo);
  if (runs > 0) {
    MonteCarloOptions mc;
    mc.runs = static_cast<int>(std::min(runs, 1000000L));
    mc.seed = static_cast<std::uint64_t>(integer("--seed", a.seed));
    mc.release_jitter_s = number("--release-jitter-ms", a.jitter_ms) * 1e-3;
    mc.tracking_noise_rad = number("--tracking-noise-rad", a.noise_rad);
    mc.gain_jitter = number("--gain-jitter", a.gain_jitter);
    mc.mass_jitter = number("--mass-jitter", a.mass_jitter);
    mc.threads = global.threads;
    j["monte_carlo"] = monte_carlo_json(simulate_monte_carlo(model, limits, tr, o, mc), mc);
  }
  write_output(a.out, j.dump(2));
  if (!a.csv.empty()) write_output(a.csv, time_series_csv(r), "--csv");
  std::cerr << "simulate: " << to_string(r.status) << (r.message.empty() ? "" : " (" + r.message + ")");
  if (r.landed) std::cerr << ", landed at (" << r.landing_p_W.x() << ", " << r.landing_p_W.y() << ")";
  if (r.landed && tr.target_W.allFinite()) std::cerr << ", " << r.landing_error << " m from the target";
  std::cerr << ", " << r.torque_events.size() << " torque events, " << r.shutdowns.size() << " shutdowns, "
            << r.real_time_factor << "x real time\n";
  // Failed: the run went non-finite or diverged, or a released ball did not land.
  if (r.status == SimulationStatus::kNonFiniteState || r.status == SimulationStatus::kDiverged ||
      (tr.release_index >= 0 && !r.landed))
    report_failed_outcome(std::string("simulation status ") + to_string(r.status));
}

}  // namespace

void register_simulate_command(CLI::App& app, GlobalOptions& global) {
  auto args = std::make_shared<SimulateArgs>();
  CLI::App* cmd = app.add_subcommand("simulate", "Execute a throw plan in Bullet physics (PD servo, ball flight)");
  cmd->add_option("--plan", args->plan, "A `throwmap plan` output or a command trajectory JSON (docs/simulation.md), '-' for stdin")->required();
  cmd->add_flag("--ideal", args->ideal, "Unlimited torque and velocity (and inverse-dynamics feedforward by default)");
  cmd->add_option("--dt", args->dt, "Internal step [s] (default 0.001; T_r must be a multiple)");
  cmd->add_option("--interpolation", args->interpolation,
                  "Command interpolation: cubic | linear | zoh (default cubic: C1 through the ticks, streamed one tick ahead)");
  cmd->add_option("--bandwidth", args->bandwidth, "Servo natural frequency for the default gains [Hz] (default 40)");
  cmd->add_option("--damping", args->damping, "Servo damping ratio for the default gains (default 1)");
  cmd->add_option("--kp", args->kp, "Position gain [N m/rad]: VALUE for all joints or NAME=VALUE (repeatable)");
  cmd->add_option("--kd", args->kd, "Velocity gain [N m s/rad]: VALUE or NAME=VALUE (repeatable)");
  cmd->add_option("--feedforward", args->feedforward, "none | gravity | inverse_dynamics (default none; --ideal: inverse_dynamics)");
  cmd->add_option("--drag", args->drag, "Drag coefficient C_d of the ball (0 = no drag; a racquetball ~0.5)");
  cmd->add_option("--time-cap", args->time_cap, "Stop at this time [s] (default: last command + 3 s)");
  cmd->add_option("--record-every", args->record_every, "Record every N internal steps (default 1)");
  cmd->add_option("--monte-carlo", args->monte_carlo, "Also run N noisy repetitions and report the landing scatter");
  cmd->add_option("--seed", args->seed, "Monte Carlo seed (default 1)");
  cmd->add_option("--release-jitter-ms", args->jitter_ms, "Monte Carlo release-time std dev [ms] (default 2)");
  cmd->add_option("--tracking-noise-rad", args->noise_rad, "Monte Carlo command noise std dev per tick [rad] (default 0.002)");
  cmd->add_option("--gain-jitter", args->gain_jitter,
                  "Monte Carlo servo gains: kp, kd per joint x exp(S N(0,1)), the log-normal sigma S (default 0.1)");
  cmd->add_option("--mass-jitter", args->mass_jitter,
                  "Monte Carlo link masses and inertias per link x exp(S N(0,1)), the log-normal sigma S (default 0.05)");
  cmd->add_flag("--explicit-velocity-loop", args->explicit_loop,
                "Servo torque from the state at the step start (diagnostic; unstable near singular poses)");
  cmd->add_flag("--no-armature", args->no_armature, "Leave the rotors' reflected inertia out");
  cmd->add_flag("--no-shutdown", args->no_shutdown, "Report over-torque as events only, never switch a joint off");
  cmd->add_option("--actuators", args->actuators,
                  "Actuator sidecar JSON (default: the profile's: actuators.json beside the URDF, else the URDF's limits)");
  cmd->add_flag("--series", args->series, "Include the joint time series in the JSON too");
  cmd->add_option("--out", args->out, "Result JSON (default stdout)");
  cmd->add_option("--csv", args->csv, "Time series CSV");
  cmd->callback([args, &global]() { run(*args, global); });
}

}  // namespace throwmap::cli

// Subcommand registration for the `throwmap` CLI. Each cmd_*.cpp adds one group.
// Handlers throw throwmap::InputError for bad input (message + exit code 2), call
// report_failed_outcome() for a job that ran and failed (exit code 1); anything else
// escaping a handler is a bug (exit code 70). main.cpp maps them, documented in --help.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>

#include "throwmap/model.hpp"
#include "throwmap/robot_context.hpp"
#include "throwmap/robot_profile.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_planner.hpp"

namespace throwmap::cli {

// Options shared by all subcommands (accepted before or after the subcommand).
struct GlobalOptions {
  std::string model_path;  // URDF; empty = the embedded Hubo KHR-4
  std::string root_link;   // hold the robot at this link (ModelLoadOptions::root_link); empty = the URDF's root
  int threads = 0;         // 0 = all cores
  std::string robot_path;  // robot profile JSON; empty = derived (robot_profile.hpp)
  std::string floating_base = "fix";  // fix | refuse
  std::string cache_dir;   // --acm-cache: sampled ACMs; empty = default_cache_dir()
  std::string proxies = "auto";  // --proxies: published | decomposed | auto (proxy_source.hpp)
};

// Loads the model named by the global options (once per process). A floating base held
// fixed is said once on stderr.
const Model& load_selected_model(const GlobalOptions& global);

// The model with its profile (once per process): the profile file of --robot, or derived;
// the model's home pose is the profile's rest pose. Profile warnings go to stderr once.
// The robot-level defaults and policy are the context's (core, robot_context.hpp).
struct SelectedRobot {
  const RobotContext& context;
  const Model& model;           // context.model()
  const RobotProfile& profile;  // context.profile()
};
const SelectedRobot& load_selected_robot(const GlobalOptions& global);
// The ACM for a world in `mode`: `acm_path` when given, else the profile's (profile_acm:
// sampled and cached on first use); what was done is said on stderr.
AllowedCollisionMatrix robot_acm(const SelectedRobot& robot, const std::string& acm_path, CollisionMode mode);
// The chain for --chain-base / --chain-tip (either may be empty): the profile's chain for
// the tip (or its first chain), the base derived from the tree when only the tip is given.
ArmChain select_chain(const SelectedRobot& robot, const std::string& base, const std::string& tip);

void register_model_commands(CLI::App& app, GlobalOptions& global);
void register_collide_command(CLI::App& app, GlobalOptions& global);
void register_srm_commands(CLI::App& app, GlobalOptions& global);
void register_simulate_command(CLI::App& app, GlobalOptions& global);
void register_plan_command(CLI::App& app, GlobalOptions& global);
void register_render_command(CLI::App& app, GlobalOptions& global);
void register_sweep_command(CLI::App& app, GlobalOptions& global);
void register_serve_command(CLI::App& app, GlobalOptions& global);

// A core default as its flag's default text: the shortest decimal that reads back as it.
std::string default_text(double value);

// The text of an input file, or of stdin for "-". InputError naming `field` when unreadable.
std::string read_input(const std::string& path, const std::string& field);
// A throw request: the JSON of `path` (or stdin for "-") over `base` (throw_request_from_json),
// InputError naming --request for unreadable or malformed input.
ThrowRequest read_throw_request(const Model& model, const std::string& path, const ThrowRequest& base,
                                const ThrowRequestLimits& limits = {});

// Writes `text` to `path` atomically (tmp + fsync + rename), or to stdout when path is empty
// or "-". `field` names the flag in the error (a FileWriteError: exit code 2).
void write_output(const std::string& path, const std::string& text, const std::string& field = "--out");

// The command ran but its job failed (a plan that found nothing, a ball that did not land):
// the output is still written, `why` goes to stderr, and the process exits 1.
void report_failed_outcome(const std::string& why);
bool job_failed_reported();

}  // namespace throwmap::cli

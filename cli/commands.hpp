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
#include "throwmap/throw_planner.hpp"

namespace throwmap::cli {

// Options shared by all subcommands.
struct GlobalOptions {
  std::string model_path;  // URDF; empty = the embedded Hubo KHR-4
  int threads = 0;         // 0 = all cores
};

// Loads the model named by the global options (once per process).
const Model& load_selected_model(const GlobalOptions& global);

void register_model_commands(CLI::App& app, GlobalOptions& global);
void register_collide_command(CLI::App& app, GlobalOptions& global);
void register_srm_commands(CLI::App& app, GlobalOptions& global);
void register_simulate_command(CLI::App& app, GlobalOptions& global);
void register_plan_command(CLI::App& app, GlobalOptions& global);
void register_render_command(CLI::App& app, GlobalOptions& global);
void register_sweep_command(CLI::App& app, GlobalOptions& global);

// The text of an input file, or of stdin for "-". InputError naming `field` when unreadable.
std::string read_input(const std::string& path, const std::string& field);
// A throw request: the JSON of `path` (or stdin for "-") over `base` (throw_request_from_json),
// InputError naming --request for unreadable or malformed input.
ThrowRequest read_throw_request(const Model& model, const std::string& path, const ThrowRequest& base);

// Writes `text` to `path` atomically (tmp + fsync + rename), or to stdout when path is empty
// or "-". `field` names the flag in the error (a FileWriteError: exit code 2).
void write_output(const std::string& path, const std::string& text, const std::string& field = "--out");

// The command ran but its job failed (a plan that found nothing, a ball that did not land):
// the output is still written, `why` goes to stderr, and the process exits 1.
void report_failed_outcome(const std::string& why);
bool job_failed_reported();

}  // namespace throwmap::cli

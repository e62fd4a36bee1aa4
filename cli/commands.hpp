// Subcommand registration for the `throwmap` CLI. Each cmd_*.cpp adds one group.
// Handlers throw throwmap::InputError for bad input (message + exit code 2);
// anything else escaping a handler is a bug (exit code 70).
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>

#include "throwmap/model.hpp"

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

// Writes `text` to `path`, or to stdout when path is empty or "-".
void write_output(const std::string& path, const std::string& text);

}  // namespace throwmap::cli

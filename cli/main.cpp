// throwmap: plan and simulate collision-free throws. See `throwmap --help`.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <thread>

#include "commands.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/server/serve_command.hpp"

namespace throwmap::cli {

const Model& load_selected_model(const GlobalOptions& global) {
  static const Model model =
      load_model(global.model_path.empty() ? hubo_urdf_path() : std::filesystem::path(global.model_path));
  return model;
}

void write_output(const std::string& path, const std::string& text) {
  if (path.empty() || path == "-") {
    std::cout << text;
    if (!text.empty() && text.back() != '\n') std::cout << '\n';
    return;
  }
  std::ofstream out(path, std::ios::binary);
  if (!out) throw InputError("--out", "cannot open '" + path + "' for writing");
  out << text;
  if (!out) throw InputError("--out", "failed writing '" + path + "'");
}

}  // namespace throwmap::cli

int main(int argc, char** argv) {
  using namespace throwmap;
  CLI::App app{"throwmap: collision-free throwing trajectories with sparse reachable maps"};
  app.set_version_flag("--version", std::string("throwmap ") + THROWMAP_VERSION);
  app.require_subcommand(1);
  cli::GlobalOptions global;
  app.add_option("--model", global.model_path, "URDF of the robot (default: the embedded Hubo KHR-4)");
  app.add_option("--threads", global.threads, "Worker threads (0 = all cores)")->check(CLI::Range(0, 256));
  cli::register_model_commands(app, global);
  cli::register_collide_command(app, global);
  cli::register_srm_commands(app, global);
  cli::register_plan_command(app, global);
  cli::register_simulate_command(app, global);
  cli::register_render_command(app, global);
  cli::register_serve_command(app, global);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const InputError& e) {
    std::cerr << "throwmap: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "throwmap: internal error: " << e.what() << "\n";
    return 70;
  }
  return 0;
}

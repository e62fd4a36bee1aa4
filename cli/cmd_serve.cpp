// `throwmap serve`: the server's flags and entry point (server/serve_command.hpp) under the
// CLI's global options (--model, --robot, --acm-cache, --threads).
#include <memory>

#include "commands.hpp"
#include "throwmap/server/serve_command.hpp"

namespace throwmap::cli {

void register_serve_command(CLI::App& app, GlobalOptions& global) {
  auto options = std::make_shared<server::ServeOptions>();
  CLI::App* cmd = app.add_subcommand("serve", "Run the HTTP API and web front end (default 127.0.0.1:8080)");
  server::add_serve_flags(*cmd, *options, false, false);
  cmd->callback([options, &global] {
    options->app.model_path = global.model_path;
    options->app.root_link = global.root_link;
    options->app.proxies = proxy_source_from_string(global.proxies, "--proxies");
    options->app.robot_path = global.robot_path;
    options->app.acm_cache = global.cache_dir;
    options->server.threads = global.threads;
    const int rc = server::run_server(*options);
    if (rc != 0) throw CLI::RuntimeError(rc);
  });
}

}  // namespace throwmap::cli

// throwmap-server: the HTTP API and web front end on one port. See --help.
#include <CLI/CLI.hpp>

#include "throwmap/server/serve_command.hpp"

int main(int argc, char** argv) {
  CLI::App app{"throwmap-server: HTTP API and web front end for throwmap (loopback by default; use an SSH tunnel)"};
  app.set_version_flag("--version", std::string("throwmap-server ") + THROWMAP_VERSION);
  throwmap::server::ServeOptions options;
  throwmap::server::add_serve_flags(app, options);
  CLI11_PARSE(app, argc, argv);
  return throwmap::server::run_server(options);
}

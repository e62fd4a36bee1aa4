// `throwmap serve` (cli/cmd_serve.cpp) and the `throwmap-server` binary share these flags and
// this entry point.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "throwmap/server/app.hpp"
#include "throwmap/server/server.hpp"

namespace throwmap::server {

struct ServeOptions {
  AppConfig app;
  ServerConfig server;
  std::string static_dir;  // flag value; resolved into app.static_dir
  std::string port_file;   // written with the bound port once listening (for scripts, --port 0)
  std::string token_file;  // --token-file: the token's first line (keeps it out of the process list)
};

// Adds --host --port --data-dir --static-dir --token --threads --max-body ... to `cmd`.
// --model is added too unless `with_model` is false (the CLI has a global --model).
void add_serve_flags(CLI::App& cmd, ServeOptions& options, bool with_model = true, bool with_threads = true);

// Loads the model, binds, prints the URL and serves until SIGINT/SIGTERM. Returns the
// process exit code. THROWMAP_TOKEN supplies the token when --token is absent.
int run_server(ServeOptions options);

}  // namespace throwmap::server

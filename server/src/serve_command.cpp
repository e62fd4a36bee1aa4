#include "throwmap/server/serve_command.hpp"

#include <cstdio>
#include <iostream>
#include <map>
#include <new>
#include <thread>

#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"
#include "throwmap/server/jobs.hpp"
#include "throwmap/server/static_files.hpp"

namespace throwmap::server {

namespace {

int resolve_threads(int threads) {
  if (threads > 0) return threads;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

}  // namespace

void add_serve_flags(CLI::App& cmd, ServeOptions& o, bool with_model, bool with_threads) {
  cmd.add_option("--host", o.server.host, "Address to bind (a non-loopback address needs --token)")
      ->capture_default_str();
  cmd.add_option("--port", o.server.port, "TCP port (0: any free port)")->capture_default_str();
  cmd.add_option("--data-dir", o.app.data_dir, "Where jobs and their results are stored")->capture_default_str();
  cmd.add_option("--static-dir", o.static_dir, "Front-end files to serve (default: web/dist, else web/)");
  cmd.add_option("--token", o.app.token,
                 "Bearer token required on /api (also from THROWMAP_TOKEN; on the command line it is visible to "
                 "other users in the process list: prefer --token-file)")
      ->envname("THROWMAP_TOKEN");
  cmd.add_option("--token-file", o.token_file, "Read the bearer token from this file (first line; overrides --token)");
  cmd.add_option("--allowed-host", o.server.allowed_hosts,
                 "Host header the server answers to besides 127.0.0.1/localhost/[::1] (NAME or NAME:PORT; repeatable; "
                 "for a non-loopback bind)");
  if (with_model) {
    cmd.add_option("--model", o.app.model_path, "URDF of the robot (default: the embedded Hubo KHR-4)");
    cmd.add_option("--root", o.app.root_link, "Hold the robot at this link instead of the URDF's root (the Hubo: Hip)");
    cmd.add_option("--proxies", o.app.proxies,
                   "Collision proxies: published, decomposed or auto (published when an ACM for them ships beside "
                   "the URDF, else decomposed)")
        ->transform(CLI::CheckedTransformer(std::map<std::string, ProxySource>{{"published", ProxySource::kPublished},
                                                                               {"decomposed", ProxySource::kDecomposed},
                                                                               {"auto", ProxySource::kAuto}}));
    cmd.add_option("--robot", o.app.robot_path, "Robot profile JSON (default: derived from the model)");
    cmd.add_option("--acm-cache", o.app.acm_cache, "Where sampled ACMs are cached (default: the data directory, DIR/acm/)");
  }
  if (with_threads)
    cmd.add_option("--threads", o.server.threads, "HTTP worker threads (0: all cores)")
        ->check(CLI::Range(0, 256))
        ->capture_default_str();
  cmd.add_option("--job-workers", o.app.jobs.workers, "Threads running jobs")->check(CLI::Range(1, 64))->capture_default_str();
  cmd.add_option("--job-queue", o.app.jobs.queue_capacity, "Jobs waiting before submissions get 503")
      ->check(CLI::Range(1, 10000))
      ->capture_default_str();
  cmd.add_option("--max-body", o.server.max_body_bytes, "Largest request body [bytes]")
      ->check(CLI::Range(std::size_t{1024}, std::size_t{1} << 30))
      ->capture_default_str();
  cmd.add_option("--max-connections", o.server.max_connections, "Open connections before new ones get 503")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd.add_option("--max-connections-per-client", o.server.max_connections_per_client,
                 "Open connections one client address may hold")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  cmd.add_option_function<int>(
         "--request-timeout", [&o](int s) { o.server.request_timeout = std::chrono::seconds(s); },
         "Seconds to read a request body or write a response (default 30)")
      ->check(CLI::Range(1, 3600));
  cmd.add_option_function<int>(
         "--header-timeout", [&o](int s) { o.server.header_timeout = std::chrono::seconds(s); },
         "Seconds for a request's header to arrive once it starts (then 408; default 10)")
      ->check(CLI::Range(1, 3600));
  cmd.add_option_function<int>(
         "--idle-timeout", [&o](int s) { o.server.idle_timeout = std::chrono::seconds(s); },
         "Seconds a keep-alive connection may wait for its next request (default 15)")
      ->check(CLI::Range(1, 3600));
  cmd.add_option("--worker-threads", o.server.worker_threads,
                 "Threads for slow requests: plans, renders, exports (0: all cores)")
      ->check(CLI::Range(0, 256))
      ->capture_default_str();
  cmd.add_option("--max-jobs", o.app.jobs.max_stored, "Jobs kept; past it the least recently used ended one is deleted")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100000}))
      ->capture_default_str();
  cmd.add_option_function<double>(
         "--job-max-age", [&o](double h) { o.app.jobs.max_age = std::chrono::seconds(static_cast<long long>(h * 3600)); },
         "Hours an ended job is kept unused (0: no limit; default 0)")
      ->check(CLI::Range(0.0, 1e6));
  cmd.add_option_function<std::uint64_t>(
         "--job-disk-quota", [&o](std::uint64_t mib) { o.app.jobs.max_disk_bytes = mib << 20; },
         "MiB all stored jobs may use; least recently used ones go first (0: no quota; default 10240)")
      ->check(CLI::Range(std::uint64_t{0}, std::uint64_t{1} << 30));
  cmd.add_option("--max-samples", o.app.max_srm_samples, "Largest SRM build request [samples]")
      ->check(CLI::Range(std::uint64_t{1}, std::uint64_t{50'000'000}))
      ->capture_default_str();
  cmd.add_option("--compute-threads", o.app.compute_threads,
                 "Threads all SRM builds, Monte Carlo runs and PLY exports share (0: all cores)")
      ->check(CLI::Range(0, 256));
  cmd.add_option("--srm-threads", o.app.srm_threads,
                 "Most sampler threads per SRM build (0: what --compute-threads has free)")
      ->check(CLI::Range(0, 256));
  cmd.add_option("--port-file", o.port_file, "Write the bound port to this file once listening");
}

namespace {

std::string read_token_file(const std::string& path) {
  std::string text;
  try {
    text = read_file_bytes(path);
  } catch (const std::bad_alloc&) {
    throw;  // not the user's file: an internal error
  } catch (const std::exception&) {
    throw InputError("--token-file", "cannot read '" + path + "'");
  }
  const std::size_t end = text.find_first_of("\r\n");
  std::string token = text.substr(0, end);
  while (!token.empty() && (token.back() == ' ' || token.back() == '\t')) token.pop_back();
  if (token.empty()) throw InputError("--token-file", "'" + path + "' holds no token on its first line");
  return token;
}

}  // namespace

int run_server(ServeOptions o) {
  try {
    if (!o.token_file.empty()) o.app.token = read_token_file(o.token_file);
    o.server.threads = resolve_threads(o.server.threads);
    o.app.static_dir = o.static_dir.empty() ? default_static_dir(THROWMAP_WEB_DIR) : std::filesystem::path(o.static_dir);
    if (o.static_dir.empty() && o.app.static_dir.empty()) {
      // Installed (cmake --install, the container): <prefix>/bin/.. /share/throwmap/web.
      std::error_code ec;
      const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
      const auto installed = exe.parent_path().parent_path() / "share" / "throwmap" / "web";
      if (!ec && std::filesystem::is_regular_file(installed / "index.html", ec)) o.app.static_dir = installed;
    }
    // Fail on a bad host before the model load so the error is immediate.
    if (!is_loopback_host(o.server.host) && o.app.token.empty())
      throw InputError("--host", "binding the non-loopback address '" + o.server.host +
                                     "' needs a bearer token (--token or THROWMAP_TOKEN)");
    App app(o.app);
    Server server(app, o.server);
    // The user's path: a failure is theirs (InputError, exit 2), not the data directory's.
    if (!o.port_file.empty())
      throwmap::write_file_atomic(o.port_file, std::to_string(server.port()) + "\n", "--port-file");
    std::printf("throwmap-server: listening on http://%s:%u (model %s, %d joints, %d threads%s)\n",
                o.server.host.c_str(), static_cast<unsigned>(server.port()), app.model().name.c_str(), app.model().nq(),
                o.server.threads, o.app.token.empty() ? "" : ", token required");
    std::printf("throwmap-server: data in %s, front end %s\n", o.app.data_dir.c_str(),
                o.app.static_dir.empty() ? "(none)" : o.app.static_dir.c_str());
    std::fflush(stdout);
    server.run();
    std::printf("throwmap-server: stopped\n");
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "throwmap-server: error: %s\n", e.what());
    return 2;
  } catch (const StorageError& e) {  // --data-dir cannot be created or written: the user's to fix
    std::fprintf(stderr, "throwmap-server: error: --data-dir: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not the user's input: an internal error (70, EX_SOFTWARE; 1 means a failed job).
    std::fprintf(stderr, "throwmap-server: internal error: %s\n", e.what());
    return 70;
  } catch (...) {
    std::fprintf(stderr, "throwmap-server: internal error: unknown exception\n");
    return 70;
  }
}

}  // namespace throwmap::server

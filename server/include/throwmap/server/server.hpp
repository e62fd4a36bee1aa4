// The Beast HTTP/1.1 listener: async accept and sessions on an io_context run by N
// threads, keep-alive, per-request deadlines, body caps, SSE streaming, and graceful
// shutdown on SIGINT/SIGTERM (stop accepting, cancel jobs, drain, exit).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

#include "throwmap/server/app.hpp"

namespace throwmap::server {

struct ServerConfig {
  std::string host = "127.0.0.1";
  std::uint16_t port = 8080;  // 0: ephemeral (see Server::port())
  int threads = 1;            // io threads
  std::size_t max_body_bytes = 1 << 20;
  std::size_t max_header_bytes = 16 << 10;
  std::size_t max_connections = 512;
  // Deadline for reading one request (an idle keep-alive connection included) and for
  // writing one response; slow or silent clients are dropped after it.
  std::chrono::seconds request_timeout{30};
  std::chrono::seconds shutdown_grace{3};  // in-flight responses may finish within it
  bool handle_signals = true;
};

// True for 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);

class Server {
 public:
  // Binds at once (throws std::runtime_error when it cannot, or InputError for a
  // non-loopback host while the app has no token).
  Server(App& app, ServerConfig config);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  std::uint16_t port() const;
  // Runs until stop() or a signal; the calling thread is one of the io threads.
  void run();
  // Thread-safe; returns at once, run() returns once drained.
  void stop();

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace throwmap::server

// An App + Server on 127.0.0.1:0 serving on a background thread, for the tests that go
// over the wire. `exact_threads` keeps the configured I/O thread count (1 included), so
// a test can show that nothing slow runs on the only I/O thread.
#pragma once

#include <memory>
#include <thread>

#include "throwmap/server/app.hpp"
#include "throwmap/server/server.hpp"

namespace throwmap::server::test {

class LiveServer {
 public:
  explicit LiveServer(AppConfig app_config, ServerConfig config = {}, bool exact_threads = false)
      : app_(std::move(app_config)) {
    config.port = 0;
    config.handle_signals = false;
    if (!exact_threads && config.threads == 1) config.threads = 2;
    server_ = std::make_unique<Server>(app_, config);
    thread_ = std::thread([this] { server_->run(); });
  }
  ~LiveServer() { stop(); }
  LiveServer(const LiveServer&) = delete;
  LiveServer& operator=(const LiveServer&) = delete;
  void stop() {
    if (thread_.joinable()) {
      server_->stop();
      thread_.join();
    }
  }
  std::uint16_t port() const { return server_->port(); }
  App& app() { return app_; }

 private:
  App app_;
  std::unique_ptr<Server> server_;
  std::thread thread_;
};

}  // namespace throwmap::server::test

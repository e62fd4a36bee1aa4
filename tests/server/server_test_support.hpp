// Shared helpers for the server tests: a test App on the small arm, temp dirs, requests.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <random>
#include <string>

#include "throwmap/server/app.hpp"

namespace throwmap::server::test {

inline std::filesystem::path data_dir() { return THROWMAP_SERVER_TEST_DATA; }
inline std::filesystem::path arm_urdf() { return data_dir() / "arm" / "arm.urdf"; }

// A fresh directory under /tmp, removed when the object dies.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> n{0};
    path_ = std::filesystem::temp_directory_path() /
            ("throwmap-server-test-" + std::to_string(::getpid()) + "-" + std::to_string(n.fetch_add(1)) + "-" +
             std::to_string(std::random_device{}()));
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline void write_text(const std::filesystem::path& p, const std::string& s) {
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary) << s;
}

inline AppConfig arm_config(const std::filesystem::path& data) {
  AppConfig c;
  c.model_path = arm_urdf();
  c.data_dir = data;
  c.sse_poll_interval = std::chrono::milliseconds(10);
  return c;
}

inline Request make_request(Method m, std::string target, std::string body = {}) {
  Request r;
  r.method = m;
  r.target = std::move(target);
  r.body = std::move(body);
  if (!r.body.empty()) r.content_type = "application/json";  // the only body type the server takes
  return r;
}

inline nlohmann::json body_json(const Response& r) { return nlohmann::json::parse(r.body); }

// Asserts the error shape {error, detail, field} and returns the parsed body.
inline nlohmann::json expect_error(const Response& r, int status) {
  EXPECT_EQ(r.status, status) << r.body;
  EXPECT_EQ(r.content_type, "application/json");
  const auto j = nlohmann::json::parse(r.body);
  EXPECT_TRUE(j.contains("error") && j["error"].is_string()) << r.body;
  EXPECT_TRUE(j.contains("detail") && j["detail"].is_string()) << r.body;
  EXPECT_TRUE(j.contains("field")) << r.body;
  return j;
}

// Waits until the job reaches a terminal state (or fails the test after `timeout`).
inline JobInfo wait_job(JobManager& jobs, const std::string& id, std::chrono::seconds timeout = std::chrono::seconds(20)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  for (;;) {
    auto info = jobs.get(id);
    if (info && is_terminal(info->state)) return *info;
    if (std::chrono::steady_clock::now() > deadline) {
      ADD_FAILURE() << "job " << id << " did not end";
      return info.value_or(JobInfo{});
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

}  // namespace throwmap::server::test

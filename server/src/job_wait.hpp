// Private: a response that waits for a job without holding a thread (see Deferred): the
// session polls it; once the job has ended, or the wait is over, `make` builds the answer.
#pragma once

#include <chrono>
#include <functional>
#include <optional>
#include <string>
#include <utility>

#include "throwmap/server/jobs.hpp"

namespace throwmap::server {

class JobWait final : public Deferred {
 public:
  using Make = std::function<Response(const std::optional<JobInfo>& info, bool ended)>;
  JobWait(JobManager& jobs, std::string id, std::chrono::milliseconds timeout, Make make)
      : jobs_(jobs), id_(std::move(id)), deadline_(std::chrono::steady_clock::now() + timeout), make_(std::move(make)) {}

  std::optional<Response> poll(bool final) override {
    const auto info = jobs_.get(id_);
    const bool ended = !info || is_terminal(info->state);
    if (!ended && !final && std::chrono::steady_clock::now() < deadline_) return std::nullopt;
    try {
      return make_(info, ended && info.has_value());
    } catch (const ApiError& e) {
      return error_response(e);
    }
  }

 private:
  JobManager& jobs_;
  std::string id_;
  std::chrono::steady_clock::time_point deadline_;
  Make make_;
};

}  // namespace throwmap::server

// Jobs of every kind: list, status with progress and ETA, cancel, delete, artifacts,
// and a Server-Sent Events stream of progress. Kind-specific routes submit the jobs.
#include "throwmap/server/app.hpp"
#include "throwmap/server/static_files.hpp"

namespace throwmap::server {

namespace {

JobInfo require_job(App& app, const Request& req) {
  auto info = app.jobs().get(req.param("id"));
  if (!info) throw ApiError(404, "not_found", "no job '" + req.param("id") + "'", "id");
  return *info;
}

// Sends a `progress` event whenever the job changes and an `end` event when it ends.
class JobEvents final : public EventSource {
 public:
  JobEvents(JobManager& jobs, std::string id, std::chrono::steady_clock::duration heartbeat)
      : jobs_(jobs), id_(std::move(id)), heartbeat_(heartbeat), last_sent_(std::chrono::steady_clock::now()) {}

  Chunk poll() override {
    Chunk c;
    if (first_) {
      c.text = "retry: 2000\n\n";
      first_ = false;
    }
    const auto info = jobs_.get(id_);
    const auto now = std::chrono::steady_clock::now();
    if (!info) {
      c.text += "event: end\ndata: {\"id\":\"" + id_ + "\",\"state\":\"deleted\"}\n\n";
      c.done = true;
      return c;
    }
    if (info->version != last_version_ || !sent_any_) {
      last_version_ = info->version;
      sent_any_ = true;
      const bool end = is_terminal(info->state);
      c.text += std::string("event: ") + (end ? "end" : "progress") + "\nid: " + std::to_string(info->version) +
                "\ndata: " + info->to_json(false).dump() + "\n\n";
      c.done = end;
      last_sent_ = now;
    } else if (now - last_sent_ >= heartbeat_) {
      c.text += ": keep-alive\n\n";  // comment line: keeps proxies and tunnels from timing out
      last_sent_ = now;
    }
    return c;
  }

 private:
  JobManager& jobs_;
  std::string id_;
  std::chrono::steady_clock::duration heartbeat_;
  std::chrono::steady_clock::time_point last_sent_;
  std::uint64_t last_version_ = 0;
  bool first_ = true;
  bool sent_any_ = false;
};

}  // namespace

void add_job_routes(App& app, Router& r) {
  r.add(Method::kGet, "/api/jobs", "All jobs (newest first), optionally of one kind", [&app](Request& req) {
    const std::string kind = req.query_value("kind").value_or("");
    nlohmann::json jobs = nlohmann::json::array();
    for (const auto& j : app.jobs().list(kind)) jobs.push_back(j.to_json(false));
    return Response::json({{"jobs", std::move(jobs)}});
  });

  r.add(Method::kGet, "/api/jobs/{id}", "One job: state, progress, ETA and, when done, its result",
        [&app](Request& req) { return Response::json(require_job(app, req).to_json(true)); });

  r.add(Method::kPost, "/api/jobs/{id}/cancel", "Cancel a queued or running job", [&app](Request& req) {
    if (!app.jobs().cancel(req.param("id"))) throw ApiError(404, "not_found", "no job '" + req.param("id") + "'", "id");
    return Response::json(require_job(app, req).to_json(false), 202);
  });

  r.add(Method::kDelete, "/api/jobs/{id}", "Delete an ended job and its stored files", [&app](Request& req) {
    if (!app.jobs().remove(req.param("id"))) throw ApiError(404, "not_found", "no job '" + req.param("id") + "'", "id");
    return Response::bytes({}, "application/json", 204);
  });

  r.add(Method::kGet, "/api/jobs/{id}/events", "Progress as Server-Sent Events until the job ends",
        [&app](Request& req) {
          const JobInfo info = require_job(app, req);
          Response res;
          res.content_type = "text/event-stream";
          res.headers.emplace_back("Cache-Control", "no-cache");
          res.events = std::make_shared<JobEvents>(app.jobs(), info.id, app.config().sse_heartbeat);
          return res;
        });

  r.add(Method::kGet, "/api/jobs/{id}/artifacts/{name}", "A file a finished job produced", [&app](Request& req) {
    require_job(app, req);
    const auto path = app.jobs().artifact(req.param("id"), req.param("name"));
    if (!path) throw ApiError(404, "not_found", "the job has no artifact '" + req.param("name") + "'", "name");
    Response res = Response::bytes(read_file_bytes(*path), mime_type(req.param("name")));
    res.headers.emplace_back("Content-Disposition", "attachment; filename=\"" + req.param("name") + "\"");
    return res;
  });
}

}  // namespace throwmap::server

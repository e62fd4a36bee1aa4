// Generic asynchronous jobs: a bounded queue, N worker threads, progress with ETA,
// cancellation through std::stop_token, and persistence of finished jobs in the data
// directory. A job kind (SRM build, plan, simulation) is a name plus a function that
// runs on a worker, reports progress, writes artifacts and returns a JSON result.
//
// On disk: <data_dir>/jobs/<id>/job.json (+ artifact files). A job's directory is
// assembled as <id>.tmp and renamed into place when the job ends, so a crash or
// SIGKILL leaves either the whole result or nothing (stale *.tmp are removed at start).
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <stop_token>
#include <string>
#include <thread>
#include <vector>

namespace throwmap::server {

enum class JobState { kQueued, kRunning, kDone, kFailed, kCancelled };
const char* to_string(JobState s);
bool is_terminal(JobState s);

// Thrown by JobContext::throw_if_cancelled(); the worker records the job as cancelled.
struct JobCancelled {};

class JobContext {
 public:
  JobContext(std::stop_token stop, std::filesystem::path staging_dir, std::function<void(double, std::string)> progress)
      : stop_(std::move(stop)), staging_(std::move(staging_dir)), progress_(std::move(progress)) {}
  const std::stop_token& stop_token() const { return stop_; }
  bool stop_requested() const { return stop_.stop_requested(); }
  void throw_if_cancelled() const {
    if (stop_.stop_requested()) throw JobCancelled{};
  }
  // fraction in [0, 1] (clamped); `stage` is a short human-readable phase name.
  void progress(double fraction, std::string stage = {}) const { progress_(fraction, std::move(stage)); }
  // Writes an artifact of this job (name: [A-Za-z0-9._-], no leading dot). Published
  // with the job directory when the job ends.
  void write_artifact(const std::string& name, std::string_view data) const;
  std::filesystem::path artifact_path(const std::string& name) const;

 private:
  std::stop_token stop_;
  std::filesystem::path staging_;
  std::function<void(double, std::string)> progress_;
};

using JobFn = std::function<nlohmann::json(JobContext&)>;

struct JobLimits {
  int workers = 2;  // a short simulation can run beside a long SRM build
  std::size_t queue_capacity = 16;  // queued (not yet running) jobs
  std::size_t max_stored = 256;     // jobs kept (any state); the client deletes old ones
};

// A snapshot of one job, safe to hand out.
struct JobInfo {
  std::string id;
  std::string kind;
  JobState state = JobState::kQueued;
  double progress = 0.0;
  std::string stage;
  std::string error;  // failed: what went wrong
  nlohmann::json params;
  nlohmann::json result;  // done: the job's result
  std::vector<std::string> artifacts;
  double created_unix = 0.0;
  double started_unix = 0.0;
  double finished_unix = 0.0;
  double elapsed_s = 0.0;
  std::optional<double> eta_s;  // running with progress > 0
  std::uint64_t version = 0;    // bumps on every change (SSE streams poll it)

  nlohmann::json to_json(bool with_result) const;
};

class JobManager {
 public:
  // Creates <data_dir>/jobs, removes stale staging directories and loads finished jobs.
  JobManager(std::filesystem::path data_dir, JobLimits limits);
  ~JobManager();  // shutdown()
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  // Queues a job and returns its id at once. ApiError 503 (Retry-After) when the queue
  // or the store is full, 503 when shutting down.
  std::string submit(const std::string& kind, nlohmann::json params, JobFn fn);

  std::optional<JobInfo> get(const std::string& id) const;
  // Blocks until the job has ended or `timeout` passed; its snapshot then (nullopt when unknown).
  std::optional<JobInfo> wait_for_end(const std::string& id, std::chrono::milliseconds timeout) const;
  // Newest first; `kind` filters when non-empty.
  std::vector<JobInfo> list(const std::string& kind = {}) const;
  // Requests a stop: queued jobs become cancelled at once, running ones at their next
  // check. false when the job is unknown; ApiError 409 when it has already ended.
  bool cancel(const std::string& id);
  // Removes an ended job and its files. false when unknown; ApiError 409 while queued/running.
  bool remove(const std::string& id);
  // Absolute path of an artifact of a finished job, nullopt when absent.
  std::optional<std::filesystem::path> artifact(const std::string& id, const std::string& name) const;

  std::size_t queued() const;
  std::size_t running() const;
  const std::filesystem::path& jobs_dir() const { return jobs_dir_; }

  // Cancels everything, waits for the workers, persists the ends. Idempotent.
  void shutdown();

  // Job ids are 16 lower-case hex digits; anything else is refused before any lookup.
  static bool valid_id(std::string_view id);
  static bool valid_artifact_name(std::string_view name);

 private:
  struct Job;
  void worker_loop();
  void run_job(const std::shared_ptr<Job>& job);
  void finish(const std::shared_ptr<Job>& job, JobState state, nlohmann::json result, std::string error);
  void persist(const JobInfo& info);
  void load_existing();
  JobInfo snapshot(const Job& job) const;
  std::string new_id();

  std::filesystem::path jobs_dir_;
  JobLimits limits_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  mutable std::condition_variable ended_;  // notified when a job reaches a terminal state
  std::map<std::string, std::shared_ptr<Job>> jobs_;
  std::deque<std::shared_ptr<Job>> queue_;
  std::vector<std::thread> workers_;
  std::size_t running_ = 0;
  std::atomic<bool> stopping_{false};
  std::uint64_t id_state_ = 0;
};

// Writes `data` to `path` via a temporary file in the same directory, fsync and rename:
// readers see the old file or the new one, never a torn one.
void write_file_atomic(const std::filesystem::path& path, std::string_view data);
std::string read_file_bytes(const std::filesystem::path& path);

}  // namespace throwmap::server

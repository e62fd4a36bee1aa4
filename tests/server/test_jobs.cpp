// The generic job system: queue bounds, progress and ETA, cancel, delete, persistence
// across restarts, atomic publication, SSE streaming, and the job routes.
#include <gtest/gtest.h>

#include <thread>

#include "server_test_support.hpp"
#include "throwmap/error.hpp"

namespace throwmap::server {
namespace {

using namespace std::chrono_literals;
using test::body_json;
using test::expect_error;
using test::make_request;

JobLimits limits(int workers, std::size_t queue, std::size_t stored) {
  JobLimits l;
  l.workers = workers;
  l.queue_capacity = queue;
  l.max_stored = stored;
  return l;
}

// Runs until cancelled or `steps` x 2 ms, reporting progress; writes one artifact.
JobFn counting_job(int steps, std::atomic<int>* started = nullptr) {
  return [steps, started](JobContext& ctx) {
    if (started) started->fetch_add(1);
    for (int i = 0; i < steps; ++i) {
      ctx.throw_if_cancelled();
      ctx.progress(static_cast<double>(i) / steps, "counting");
      std::this_thread::sleep_for(2ms);
    }
    ctx.write_artifact("out.txt", "counted " + std::to_string(steps));
    return nlohmann::json{{"count", steps}};
  };
}

TEST(Jobs, RunsReportsProgressAndPersistsAcrossRestart) {
  test::TempDir dir;
  std::string id;
  {
    JobManager jobs(dir.path(), JobLimits{});
    id = jobs.submit("count", {{"steps", 50}}, counting_job(50));
    EXPECT_TRUE(JobManager::valid_id(id));
    // Mid-run: progress and an ETA.
    for (int i = 0; i < 2000; ++i) {
      const auto info = jobs.get(id);
      if (info->state == JobState::kRunning && info->progress > 0.2) {
        EXPECT_TRUE(info->eta_s.has_value());
        EXPECT_EQ(info->stage, "counting");
        break;
      }
      std::this_thread::sleep_for(1ms);
    }
    const JobInfo done = test::wait_job(jobs, id);
    EXPECT_EQ(done.state, JobState::kDone);
    EXPECT_DOUBLE_EQ(done.progress, 1.0);
    EXPECT_EQ(done.result["count"], 50);
    EXPECT_EQ(done.artifacts, std::vector<std::string>{"out.txt"});
    EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / (id + ".tmp")));
  }
  // Crash leftovers: a staging dir and a temp file are swept at start.
  std::filesystem::create_directories(dir.path() / "jobs" / "00000000deadbeef.tmp");
  test::write_text(dir.path() / "jobs" / ".x.json.tmp-1-2", "partial");
  JobManager again(dir.path(), JobLimits{});
  const auto info = again.get(id);
  ASSERT_TRUE(info);
  EXPECT_EQ(info->state, JobState::kDone);
  EXPECT_EQ(info->result["count"], 50);
  EXPECT_EQ(info->params["steps"], 50);
  const auto path = again.artifact(id, "out.txt");
  ASSERT_TRUE(path);
  EXPECT_EQ(read_file_bytes(*path), "counted 50");
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / "00000000deadbeef.tmp"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / ".x.json.tmp-1-2"));
  EXPECT_FALSE(again.artifact(id, "../job.json"));
  EXPECT_FALSE(again.artifact(id, "job.json"));
}

TEST(Jobs, CancelQueuedAndRunningNeverPublishesPartialArtifacts) {
  test::TempDir dir;
  JobManager jobs(dir.path(), limits(1, 4, 100));
  std::atomic<int> started{0};
  const auto running = jobs.submit("count", {}, counting_job(100000, &started));
  const auto queued = jobs.submit("count", {}, counting_job(10));
  while (started.load() == 0) std::this_thread::sleep_for(1ms);
  EXPECT_TRUE(jobs.cancel(queued));
  EXPECT_EQ(jobs.get(queued)->state, JobState::kCancelled);
  EXPECT_TRUE(jobs.cancel(running));
  const auto info = test::wait_job(jobs, running);
  EXPECT_EQ(info.state, JobState::kCancelled);
  EXPECT_TRUE(info.artifacts.empty());
  EXPECT_FALSE(jobs.artifact(running, "out.txt"));
  // Cancel after the end and delete while running are conflicts; unknown ids are absent.
  EXPECT_THROW(jobs.cancel(running), ApiError);
  EXPECT_FALSE(jobs.cancel("0123456789abcdef"));
  EXPECT_FALSE(jobs.cancel("../../etc"));
  const auto long_job = jobs.submit("count", {}, counting_job(100000));
  try {
    jobs.remove(long_job);
    FAIL();
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), 409);
  }
  EXPECT_TRUE(jobs.remove(running));
  EXPECT_FALSE(jobs.get(running));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / running));
  jobs.shutdown();  // cancels long_job at its next check
  EXPECT_EQ(jobs.get(long_job)->state, JobState::kCancelled);
  JobManager reloaded(dir.path(), JobLimits{});
  EXPECT_EQ(reloaded.get(long_job)->state, JobState::kCancelled);
  EXPECT_FALSE(reloaded.get(running));  // deleted stays deleted
}

TEST(Jobs, FullQueueIs503AndFailuresAreRecorded) {
  test::TempDir dir;
  JobManager jobs(dir.path(), limits(1, 2, 100));
  std::atomic<int> started{0};
  jobs.submit("count", {}, counting_job(100000, &started));
  while (started.load() == 0) std::this_thread::sleep_for(1ms);
  jobs.submit("count", {}, counting_job(1));
  jobs.submit("count", {}, counting_job(1));
  try {
    jobs.submit("count", {}, counting_job(1));
    FAIL();
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), 503);
    ASSERT_FALSE(e.headers.empty());
    EXPECT_EQ(e.headers[0].first, "Retry-After");
  }
  jobs.shutdown();

  test::TempDir dir2;
  JobManager jobs2(dir2.path(), limits(1, 4, 3));
  const auto bad_input = jobs2.submit("x", {}, [](JobContext&) -> nlohmann::json { throw InputError("seed", "no"); });
  const auto bug = jobs2.submit("x", {}, [](JobContext&) -> nlohmann::json { throw std::logic_error("oops"); });
  EXPECT_EQ(test::wait_job(jobs2, bad_input).state, JobState::kFailed);
  EXPECT_EQ(test::wait_job(jobs2, bad_input).error, "seed: no");
  EXPECT_EQ(test::wait_job(jobs2, bug).state, JobState::kFailed);
  // The store holds 3: ended jobs make room; only when all 3 are unfinished is it 429.
  test::wait_job(jobs2, jobs2.submit("x", {}, counting_job(1)));
  EXPECT_EQ(jobs2.stored(), 3u);
  test::TempDir dir3;
  JobManager jobs3(dir3.path(), limits(1, 4, 3));
  for (int i = 0; i < 3; ++i) jobs3.submit("x", {}, counting_job(100000));
  try {
    jobs3.submit("x", {}, counting_job(1));
    FAIL();
  } catch (const ApiError& e) {
    EXPECT_EQ(e.status(), 429);
  }
  jobs3.shutdown();
}

TEST(Jobs, AtomicWriteReplacesWholeFiles) {
  test::TempDir dir;
  const auto p = dir.path() / "f.json";
  write_file_atomic(p, "one");
  write_file_atomic(p, "two two");
  EXPECT_EQ(read_file_bytes(p), "two two");
  std::size_t files = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1u);
}

class JobRoutes : public ::testing::Test {
 protected:
  JobRoutes() : app_(test::arm_config(dir_.path())) {}
  Response call(Method m, const std::string& target) {
    Request r = make_request(m, target);
    return Response::settle(app_.router().dispatch(r));
  }
  test::TempDir dir_;
  App app_;
};

TEST_F(JobRoutes, StatusListCancelDeleteArtifactsAndEvents) {
  const auto id = app_.jobs().submit("count", {{"steps", 20}}, counting_job(20));
  auto ev = call(Method::kGet, "/api/jobs/" + id + "/events");
  ASSERT_EQ(ev.status, 200);
  ASSERT_TRUE(ev.events);
  EXPECT_EQ(ev.content_type, "text/event-stream");
  // Poll the stream as the session would until it ends.
  std::string stream;
  for (int i = 0; i < 5000; ++i) {
    const auto chunk = ev.events->poll();
    stream += chunk.text;
    if (chunk.done) break;
    std::this_thread::sleep_for(1ms);
  }
  EXPECT_NE(stream.find("retry: 2000"), std::string::npos);
  EXPECT_NE(stream.find("event: progress"), std::string::npos);
  EXPECT_NE(stream.find("event: end"), std::string::npos);
  EXPECT_NE(stream.find("\"state\":\"done\""), std::string::npos);

  auto r = call(Method::kGet, "/api/jobs/" + id);
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(body_json(r)["result"]["count"], 20);
  r = call(Method::kGet, "/api/jobs?kind=count");
  EXPECT_EQ(body_json(r)["jobs"].size(), 1u);
  EXPECT_EQ(body_json(call(Method::kGet, "/api/jobs?kind=other"))["jobs"].size(), 0u);
  r = call(Method::kGet, "/api/jobs/" + id + "/artifacts/out.txt");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.body, "counted 20");
  EXPECT_EQ(r.content_type, "text/plain; charset=utf-8");
  expect_error(call(Method::kGet, "/api/jobs/" + id + "/artifacts/job.json"), 404);
  expect_error(call(Method::kGet, "/api/jobs/" + id + "/artifacts/..%2Fjob.json"), 404);
  expect_error(call(Method::kGet, "/api/jobs/" + id + "/artifacts/nope.bin"), 404);
  expect_error(call(Method::kPost, "/api/jobs/" + id + "/cancel"), 409);
  EXPECT_EQ(call(Method::kDelete, "/api/jobs/" + id).status, 204);
  expect_error(call(Method::kGet, "/api/jobs/" + id), 404);
  expect_error(call(Method::kDelete, "/api/jobs/" + id), 404);
  expect_error(call(Method::kGet, "/api/jobs/not-a-job-id"), 404);
  expect_error(call(Method::kPost, "/api/jobs/0123456789abcdef/cancel"), 404);

  const auto long_id = app_.jobs().submit("count", {}, counting_job(100000));
  expect_error(call(Method::kDelete, "/api/jobs/" + long_id), 409);
  EXPECT_EQ(call(Method::kPost, "/api/jobs/" + long_id + "/cancel").status, 202);
  EXPECT_EQ(test::wait_job(app_.jobs(), long_id).state, JobState::kCancelled);
}

}  // namespace
}  // namespace throwmap::server

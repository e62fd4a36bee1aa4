// A server left running on a lab machine (issue 14): browser-attack checks (content
// type, Origin, Sec-Fetch-Site, Host), connection handling (eviction of idle sockets,
// HEAD on a stream), nothing slow on an I/O thread, job retention and crash safety,
// storage faults and corrupt data in the right error class, range checks, tokens.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <thread>

#include "http_client.hpp"
#include "live_server.hpp"
#include "server_test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/srm_export.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap::server {
namespace {

using namespace std::chrono_literals;
using boost::beast::http::verb;
using test::body_json;
using test::expect_error;
using test::HttpClient;
using test::LiveServer;
using test::make_request;

nlohmann::json json_of(const test::HttpResult& r) { return nlohmann::json::parse(r.body); }

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// A job that runs until cancelled.
JobFn blocking_job(std::atomic<bool>* started = nullptr) {
  return [started](JobContext& ctx) {
    if (started) *started = true;
    while (!ctx.stop_requested()) std::this_thread::sleep_for(1ms);
    ctx.throw_if_cancelled();
    return nlohmann::json{};
  };
}

// ---- 1. Browser-attack safety ----------------------------------------------------

class BodyTypes : public ::testing::Test {
 protected:
  BodyTypes() : app_(test::arm_config(dir_.path())) {}
  Response post(const std::string& target, const std::string& body, const std::string& type) {
    Request r = make_request(Method::kPost, target, body);
    r.content_type = type;
    return Response::settle(app_.router().dispatch(r));
  }
  test::TempDir dir_;
  App app_;
};

TEST_F(BodyTypes, OnlyApplicationJsonBodiesAreRead) {
  const std::string fk = R"({"q": [0, 0, 0]})";
  // What a cross-site form or fetch can send without a CORS preflight: refused.
  for (const char* type : {"", "application/x-www-form-urlencoded", "text/plain", "text/plain; charset=utf-8",
                           "multipart/form-data; boundary=x", "text/json", "application/jsonx"}) {
    const auto e = expect_error(post("/api/robot/fk", fk, type), 415);
    EXPECT_EQ(e["field"], "Content-Type") << type;
    EXPECT_EQ(e["error"], "unsupported_media_type");
  }
  // Media types are case-insensitive; parameters are allowed.
  for (const char* type : {"application/json", "Application/JSON", "application/json; charset=UTF-8",
                           " application/json ;charset=utf-8"})
    EXPECT_EQ(post("/api/robot/fk", fk, type).status, 200) << type;
  // No job is created by a form post.
  const auto srm = R"({"chain_base": "base", "chain_tip": "tool", "samples": 10})";
  expect_error(post("/api/srm", srm, "application/x-www-form-urlencoded"), 415);
  EXPECT_EQ(app_.jobs().list().size(), 0u);
}

TEST(RequestSource, HostOriginAndFetchMetadata) {
  HostPolicy loop{"127.0.0.1", 8123, {}};
  auto req = [](std::string host, std::string origin = {}, std::string site = {}, std::string mode = {},
                Method m = Method::kPost, std::string target = "/api/srm") {
    Request r;
    r.method = m;
    r.target = std::move(target);
    r.host = std::move(host);
    r.origin = std::move(origin);
    r.sec_fetch_site = std::move(site);
    r.sec_fetch_mode = std::move(mode);
    return r;
  };
  auto status = [](const std::optional<ApiError>& e) { return e ? e->status() : 0; };
  for (const char* ok : {"127.0.0.1:8123", "localhost:8123", "LOCALHOST:8123", "[::1]:8123"})
    EXPECT_FALSE(check_request_source(req(ok), loop)) << ok;
  // DNS rebinding: the attacker's name resolving to 127.0.0.1.
  for (const char* bad : {"attacker.example", "attacker.example:8123", "127.0.0.1:9999", "localhost", "0.0.0.0:8123",
                          "127.0.0.1.attacker.example:8123"}) {
    const auto e = check_request_source(req(bad), loop);
    ASSERT_TRUE(e) << bad;
    EXPECT_EQ(e->status(), 403) << bad;
    EXPECT_EQ(e->field(), "Host");
  }
  EXPECT_EQ(status(check_request_source(req(""), loop)), 400);
  // Origin: only the server's own.
  EXPECT_FALSE(check_request_source(req("127.0.0.1:8123", "http://127.0.0.1:8123"), loop));
  EXPECT_FALSE(check_request_source(req("localhost:8123", "http://localhost:8123"), loop));
  EXPECT_EQ(status(check_request_source(req("127.0.0.1:8123", "http://evil.example"), loop)), 403);
  EXPECT_EQ(status(check_request_source(req("127.0.0.1:8123", "null"), loop)), 403);
  EXPECT_EQ(status(check_request_source(req("127.0.0.1:8123", "http://localhost:8123"), loop)), 403);
  // Fetch metadata: cross-site refused, except opening the page from a link.
  EXPECT_EQ(status(check_request_source(req("127.0.0.1:8123", "", "cross-site", "no-cors"), loop)), 403);
  EXPECT_EQ(status(check_request_source(req("127.0.0.1:8123", "", "cross-site", "navigate", Method::kGet, "/api/srm"), loop)),
            403);
  EXPECT_FALSE(check_request_source(req("127.0.0.1:8123", "", "cross-site", "navigate", Method::kGet, "/"), loop));
  EXPECT_FALSE(check_request_source(req("127.0.0.1:8123", "", "same-origin", "cors"), loop));
  // A non-loopback bind: its own address, the configured names, nothing else.
  HostPolicy lan{"0.0.0.0", 8080, {"lab.example", "proxy.example:443"}};
  EXPECT_FALSE(check_request_source(req("lab.example:8080"), lan));
  EXPECT_FALSE(check_request_source(req("lab.example"), lan));
  EXPECT_FALSE(check_request_source(req("proxy.example:443"), lan));
  EXPECT_EQ(status(check_request_source(req("proxy.example:8080"), lan)), 403);
  EXPECT_EQ(status(check_request_source(req("0.0.0.0:8080"), lan)), 403);
  EXPECT_EQ(status(check_request_source(req("evil.example:8080"), lan)), 403);
  // A tunnel on another local port is named explicitly.
  HostPolicy tunnel{"127.0.0.1", 8080, {"localhost:9000"}};
  EXPECT_FALSE(check_request_source(req("localhost:9000"), tunnel));
  EXPECT_FALSE(check_request_source(req("localhost:8080"), tunnel));
  EXPECT_EQ(status(check_request_source(req("localhost:9001"), tunnel)), 403);
  HostPolicy ip{"192.168.1.4", 8080, {}};
  EXPECT_FALSE(check_request_source(req("192.168.1.4:8080"), ip));
  EXPECT_EQ(status(check_request_source(req("192.168.1.5:8080"), ip)), 403);
}

class OverTheWire : public ::testing::Test {
 protected:
  OverTheWire() {
    test::write_text(web_.path() / "index.html", "<!doctype html><title>throwmap</title>");
    AppConfig c = test::arm_config(data_.path());
    c.static_dir = web_.path();
    server_ = std::make_unique<LiveServer>(c);
  }
  test::TempDir data_;
  test::TempDir web_;
  std::unique_ptr<LiveServer> server_;
};

TEST_F(OverTheWire, CrossSiteAndRebindingRequestsAreRefused) {
  HttpClient c(server_->port());
  const std::string srm = R"({"chain_base": "base", "chain_tip": "tool", "samples": 10})";
  auto r = c.request(verb::post, "/api/srm", srm, {{"Origin", "http://evil.example"}});
  EXPECT_EQ(r.status, 403) << r.body;
  EXPECT_EQ(json_of(r)["field"], "Origin");
  HttpClient c2(server_->port());
  r = c2.request(verb::post, "/api/srm", srm, {{"Sec-Fetch-Site", "cross-site"}, {"Sec-Fetch-Mode", "no-cors"}});
  EXPECT_EQ(r.status, 403) << r.body;
  HttpClient c3(server_->port());
  r = c3.request(verb::get, "/api/health", {}, {{"Host", "attacker.example:" + std::to_string(server_->port())}});
  EXPECT_EQ(r.status, 403) << r.body;
  EXPECT_EQ(json_of(r)["field"], "Host");
  EXPECT_TRUE(server_->app().jobs().list().empty());  // nothing was created
  // The page itself: same origin works, and it may not be framed.
  HttpClient ok(server_->port());
  r = ok.request(verb::post, "/api/srm", srm,
                 {{"Origin", "http://" + ok.host()}, {"Sec-Fetch-Site", "same-origin"}});
  EXPECT_EQ(r.status, 202) << r.body;
  r = ok.request(verb::get, "/", {}, {{"Sec-Fetch-Site", "cross-site"}, {"Sec-Fetch-Mode", "navigate"}});
  EXPECT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["X-Frame-Options"], "DENY");
  EXPECT_EQ(r.headers["Content-Security-Policy"], "frame-ancestors 'none'");
}

// ---- 2. Connection handling ------------------------------------------------------

TEST(Connections, SixHundredIdleSocketsDoNotStopANormalClient) {
  rlimit lim{};
  ::getrlimit(RLIMIT_NOFILE, &lim);
  if (lim.rlim_cur < 2048 && lim.rlim_max >= 2048) {
    lim.rlim_cur = 2048;
    ::setrlimit(RLIMIT_NOFILE, &lim);
  }
  ASSERT_GE(lim.rlim_cur, 2048u) << "the test needs 2048 file descriptors (client and server sockets)";
  test::TempDir data;
  LiveServer s(test::arm_config(data.path()));  // the default cap: 512 connections
  boost::asio::io_context ioc;
  std::vector<std::unique_ptr<boost::asio::ip::tcp::socket>> idle;
  const auto ep = boost::asio::ip::tcp::endpoint(boost::asio::ip::make_address("127.0.0.1"), s.port());
  for (int i = 0; i < 600; ++i) {
    auto sock = std::make_unique<boost::asio::ip::tcp::socket>(ioc);
    boost::system::error_code ec;
    sock->connect(ep, ec);
    if (!ec) idle.push_back(std::move(sock));
  }
  EXPECT_GE(idle.size(), 590u);
  std::this_thread::sleep_for(200ms);  // the server has accepted them all
  const auto t0 = std::chrono::steady_clock::now();
  HttpClient c(s.port());
  const auto r = c.request(verb::get, "/api/health");
  EXPECT_EQ(r.status, 200);
  EXPECT_LT(seconds_since(t0), 1.0);
}

TEST(Connections, OneClientAddressHoldsAtMostItsShare) {
  test::TempDir data;
  ServerConfig sc;
  sc.max_connections_per_client = 3;
  LiveServer s(test::arm_config(data.path()), sc);
  std::vector<std::unique_ptr<HttpClient>> clients;
  for (int i = 0; i < 3; ++i) {
    clients.push_back(std::make_unique<HttpClient>(s.port()));
    EXPECT_EQ(clients.back()->request(verb::get, "/api/health").status, 200);
    // The server marks a session idle after its reply is written, which on a loaded
    // machine may come after the client has read it: space the requests so "oldest idle"
    // is clients[0] for certain.
    std::this_thread::sleep_for(50ms);
  }
  // A fourth connection from the same address takes the place of its oldest idle one.
  HttpClient fourth(s.port());
  EXPECT_EQ(fourth.request(verb::get, "/api/health").status, 200);
  std::this_thread::sleep_for(100ms);
  EXPECT_EQ(clients[0]->raw(""), "");  // closed by the server
  EXPECT_EQ(clients[2]->request(verb::get, "/api/health").status, 200);
}

TEST(Connections, HeadOnAnEventStreamSendsNoBody) {
  test::TempDir data;
  LiveServer s(test::arm_config(data.path()));
  const auto id = s.app().jobs().submit("wait", {}, blocking_job());
  HttpClient c(s.port());
  const auto t0 = std::chrono::steady_clock::now();
  const std::string out = c.raw("HEAD /api/jobs/" + id + "/events HTTP/1.1\r\nHost: " + c.host() + "\r\n\r\n");
  EXPECT_LT(seconds_since(t0), 2.0);  // answered and closed, not streamed
  EXPECT_NE(out.find("200 OK"), std::string::npos) << out;
  EXPECT_NE(out.find("text/event-stream"), std::string::npos) << out;
  EXPECT_EQ(out.find("retry:"), std::string::npos) << out;
  EXPECT_EQ(out.find("event:"), std::string::npos) << out;
  EXPECT_EQ(out.substr(out.find("\r\n\r\n") + 4), "");
  s.app().jobs().cancel(id);
}

// ---- 3. Nothing slow on an I/O thread ----------------------------------------------

AppConfig hubo_config(const std::filesystem::path& data) {
  AppConfig c;
  c.data_dir = data;
  c.default_srm_samples = 30'000;
  c.srm_threads = 2;
  c.jobs.workers = 1;
  return c;
}

TEST(NonBlocking, ATenSecondSimulationWaitDoesNotDelayHealth) {
  test::TempDir data;
  ServerConfig sc;
  sc.threads = 1;  // the only I/O thread
  LiveServer s(hubo_config(data.path()), sc, true);
  HttpClient c(s.port());
  auto r = c.request(verb::post, "/api/plans", R"({"preset": "paper", "request": {"retarget": true}})");
  ASSERT_EQ(r.status, 201) << r.body;
  const std::string plan = json_of(r)["id"];
  // The one job worker is busy, so the simulation stays queued and the POST waits 10 s.
  const auto blocker = s.app().jobs().submit("wait", {}, blocking_job());
  std::atomic<bool> posted{false};
  test::HttpResult sim;
  std::thread waiter([&] {
    HttpClient w(s.port());
    posted = true;
    sim = w.request(verb::post, "/api/simulations", R"({"plan": ")" + plan + R"(", "wait_ms": 10000})");
  });
  while (!posted) std::this_thread::sleep_for(1ms);
  std::this_thread::sleep_for(300ms);  // the POST is in and waiting
  HttpClient h(s.port());
  double worst = 0;
  for (int i = 0; i < 20; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_EQ(h.request(verb::get, "/api/health").status, 200);
    worst = std::max(worst, seconds_since(t0));
    std::this_thread::sleep_for(20ms);
  }
  EXPECT_LT(worst, 0.05);
  s.app().jobs().cancel(blocker);  // the simulation runs now and the POST answers
  waiter.join();
  EXPECT_TRUE(sim.status == 201 || sim.status == 202) << sim.body;
}

TEST(NonBlocking, PointsCsvIsStreamedAndEqualsCoresExport) {
  test::TempDir data;
  LiveServer s(test::arm_config(data.path()));
  HttpClient c(s.port());
  auto r = c.request(verb::post, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 60000, "seed": 3})");
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = json_of(r)["id"];
  ASSERT_EQ(test::wait_job(s.app().jobs(), id).state, JobState::kDone);
  r = c.request(verb::get, "/api/srm/" + id + "/points.csv");
  ASSERT_EQ(r.status, 200);
  EXPECT_EQ(r.headers["Transfer-Encoding"], "chunked");  // written as it is made, not held whole
  EXPECT_EQ(r.headers.count("Content-Length"), 0u);
  const auto map = load_srm(data.path() / "jobs" / id / "map.srm");
  ASSERT_GT(map.size(), 20000u);  // more than one piece
  EXPECT_EQ(r.body, srm_csv(map));
  EXPECT_TRUE(r.keep_alive);
  EXPECT_EQ(c.request(verb::get, "/api/health").status, 200);  // the connection goes on
  // That read came from the file; once a slice has the map decoded in memory, the CSV comes
  // from there: the same bytes.
  ASSERT_EQ(c.request(verb::get, "/api/srm/" + id + "/slice?axis=z&min=-1&max=1").status, 200);
  const auto again = c.request(verb::get, "/api/srm/" + id + "/points.csv");
  ASSERT_EQ(again.status, 200);
  EXPECT_EQ(again.body, r.body);
}

// ---- 4. Jobs: retention, crash safety, cancellation ----------------------------------

JobFn tiny_job(int n) {
  return [n](JobContext& ctx) {
    ctx.write_artifact("out.txt", std::string(static_cast<std::size_t>(n), 'x'));
    return nlohmann::json{{"n", n}};
  };
}

TEST(Retention, LeastRecentlyUsedEndedJobsMakeRoomAndKeptOnesStay) {
  test::TempDir dir;
  JobLimits limits;
  limits.max_stored = 3;
  JobManager jobs(dir.path(), limits);
  jobs.set_keep([](const JobInfo& j) { return j.params.is_object() && j.params.value("default", false); });
  const auto kept = jobs.submit("x", {{"default", true}}, tiny_job(1));
  test::wait_job(jobs, kept);
  const auto a = jobs.submit("x", {}, tiny_job(1));
  test::wait_job(jobs, a);
  const auto b = jobs.submit("x", {}, tiny_job(1));
  test::wait_job(jobs, b);
  std::this_thread::sleep_for(20ms);
  ASSERT_TRUE(jobs.get(a));  // a is used now: b is the least recently used
  const auto c = jobs.submit("x", {}, tiny_job(1));
  test::wait_job(jobs, c);
  EXPECT_TRUE(jobs.get(kept));
  EXPECT_TRUE(jobs.get(a));
  EXPECT_FALSE(jobs.get(b));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "jobs" / b));
  // Pinned (in use) jobs stay too.
  {
    const auto pin = jobs.pin(a);
    for (int i = 0; i < 5; ++i) test::wait_job(jobs, jobs.submit("x", {}, tiny_job(1)));
    EXPECT_TRUE(jobs.get(a));
    EXPECT_TRUE(jobs.get(kept));
  }
  EXPECT_LE(jobs.stored(), 3u);
}

TEST(Retention, DiskQuotaAndAge) {
  test::TempDir dir;
  JobLimits limits;
  limits.max_disk_bytes = 10000;
  JobManager jobs(dir.path(), limits);
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    ids.push_back(jobs.submit("x", {}, tiny_job(3000)));
    test::wait_job(jobs, ids.back());
  }
  EXPECT_LE(jobs.disk_bytes(), 10000u);
  EXPECT_FALSE(jobs.get(ids[0]));
  EXPECT_TRUE(jobs.get(ids[5]));
  test::TempDir dir2;
  JobLimits aged;
  aged.max_age = std::chrono::seconds(1);
  JobManager old(dir2.path(), aged);
  const auto first = old.submit("x", {}, tiny_job(1));
  test::wait_job(old, first);
  std::this_thread::sleep_for(1200ms);
  test::wait_job(old, old.submit("x", {}, tiny_job(1)));
  EXPECT_FALSE(old.get(first));
}

TEST(Retention, ThreeHundredSequentialSrmJobsNeverGet429) {
  test::TempDir dir;
  App app(test::arm_config(dir.path()));  // the default store: 256 jobs
  for (int i = 0; i < 300; ++i) {
    Request r = make_request(Method::kPost, "/api/srm",
                             R"({"chain_base": "base", "chain_tip": "tool", "samples": 20, "seed": )" + std::to_string(i) + "}");
    const Response res = app.router().dispatch(r);
    ASSERT_EQ(res.status, 202) << i << ": " << res.body;
    test::wait_job(app.jobs(), body_json(res)["id"]);
  }
  EXPECT_LE(app.jobs().stored(), 256u);
}

TEST(CrashSafety, JobJsonIsWrittenAtSubmissionAndEachStateChange) {
  test::TempDir dir;
  JobLimits limits;
  limits.workers = 1;
  JobManager jobs(dir.path(), limits);
  std::atomic<bool> started{false};
  const auto running = jobs.submit("x", {}, blocking_job(&started));
  const auto queued = jobs.submit("x", {}, tiny_job(1));
  while (!started) std::this_thread::sleep_for(1ms);
  auto state_on_disk = [&](const std::string& id) {
    return nlohmann::json::parse(read_file_bytes(dir.path() / "jobs" / id / "job.json"))["state"].get<std::string>();
  };
  for (int i = 0; i < 500 && state_on_disk(running) != "running"; ++i) std::this_thread::sleep_for(1ms);
  EXPECT_EQ(state_on_disk(running), "running");
  EXPECT_EQ(state_on_disk(queued), "queued");
  jobs.cancel(running);
  test::wait_job(jobs, queued);
  EXPECT_EQ(state_on_disk(running), "cancelled");
  EXPECT_EQ(state_on_disk(queued), "done");
}

// The real binary, killed with SIGKILL mid-job: the restart reports the job interrupted.
pid_t start_binary(const std::filesystem::path& dir, const std::vector<std::string>& extra = {}) {
  const auto port_file = dir / "port";
  std::filesystem::remove(port_file);
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<std::string> args = {"throwmap-server", "--model", test::arm_urdf().string(), "--port", "0",
                                     "--data-dir", (dir / "data").string(), "--port-file", port_file.string(),
                                     "--job-workers", "1", "--max-samples", "50000000"};
    args.insert(args.end(), extra.begin(), extra.end());
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    if (!std::freopen((dir / "server.log").c_str(), "w", stdout) ||
        !std::freopen((dir / "server.err").c_str(), "w", stderr))
      ::_exit(125);
    ::execv(THROWMAP_SERVER_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_port(const std::filesystem::path& dir) {
  for (int i = 0; i < 1000; ++i) {
    std::error_code ec;
    if (std::filesystem::file_size(dir / "port", ec) > 0 && !ec) return std::stoi(read_file_bytes(dir / "port"));
    std::this_thread::sleep_for(10ms);
  }
  return -1;
}

TEST(CrashSafety, KillNineMidJobThenRestartReportsTheJobInterrupted) {
  test::TempDir dir;
  const pid_t pid = start_binary(dir.path());
  ASSERT_GT(pid, 0);
  const int port = wait_port(dir.path());
  ASSERT_GT(port, 0);
  std::string running, queued;
  {
    HttpClient c(static_cast<std::uint16_t>(port));
    const std::string big = R"({"chain_base": "base", "chain_tip": "tool", "samples": 40000000})";
    auto r = c.request(verb::post, "/api/srm", big);
    ASSERT_EQ(r.status, 202) << r.body;
    running = json_of(r)["id"];
    r = c.request(verb::post, "/api/srm", big);
    ASSERT_EQ(r.status, 202) << r.body;
    queued = json_of(r)["id"];
    for (int i = 0; i < 500; ++i) {
      if (json_of(c.request(verb::get, "/api/jobs/" + running))["state"] == "running") break;
      std::this_thread::sleep_for(10ms);
    }
    ASSERT_EQ(json_of(c.request(verb::get, "/api/jobs/" + running))["state"], "running");
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, nullptr, 0);
  App again(test::arm_config(dir.path() / "data"));
  for (const auto& id : {running, queued}) {
    const auto info = again.jobs().get(id);
    ASSERT_TRUE(info) << id << " is gone after the restart";
    EXPECT_EQ(info->state, JobState::kInterrupted);
    EXPECT_NE(info->error.find("interrupted"), std::string::npos) << info->error;
    EXPECT_TRUE(info->artifacts.empty());
  }
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "data" / "jobs" / (running + ".tmp")));
}

TEST(Cancellation, ConcurrentCancelsOfAQueuedJobFinishItOnce) {
  for (int round = 0; round < 20; ++round) {
    test::TempDir dir;
    JobLimits limits;
    limits.workers = 1;
    JobManager jobs(dir.path(), limits);
    std::atomic<bool> started{false};
    const auto blocker = jobs.submit("x", {}, blocking_job(&started));
    while (!started) std::this_thread::sleep_for(1ms);
    const auto queued = jobs.submit("x", {}, tiny_job(1));
    std::atomic<int> accepted{0}, refused{0};
    std::vector<std::thread> threads;
    for (int t = 0; t < 8; ++t)
      threads.emplace_back([&] {
        try {
          if (jobs.cancel(queued)) ++accepted;
        } catch (const ApiError& e) {
          EXPECT_EQ(e.status(), 409);
          ++refused;
        }
      });
    for (auto& t : threads) t.join();
    EXPECT_EQ(accepted.load(), 1);
    EXPECT_EQ(refused.load(), 7);
    EXPECT_EQ(jobs.get(queued)->state, JobState::kCancelled);
    jobs.cancel(blocker);
  }
}

// ---- 5. Errors in the right class ----------------------------------------------------

TEST(StorageFaults, ReadOnlyDataDirGives503And507NotBugsAndHealthSaysDegraded) {
  test::TempDir dir;
  const auto data = dir.path() / "data";
  std::filesystem::create_directories(data);
  std::vector<std::string> extra;
  const bool root = ::geteuid() == 0;
  // root writes through permissions: run the server as nobody so chmod means read-only.
  if (root) {
    ASSERT_EQ(::chown(dir.path().c_str(), 65534, 65534), 0);
    ASSERT_EQ(::chown(data.c_str(), 65534, 65534), 0);
  }
  const auto port_file = dir.path() / "port";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    if (root && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(126);
    if (!std::freopen((dir.path() / "server.err").c_str(), "w", stderr) || !std::freopen("/dev/null", "w", stdout))
      ::_exit(125);
    ::execl(THROWMAP_SERVER_BINARY, "throwmap-server", "--model", test::arm_urdf().c_str(), "--port", "0", "--data-dir",
            data.c_str(), "--port-file", port_file.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  const int port = wait_port(dir.path());
  ASSERT_GT(port, 0) << read_file_bytes(dir.path() / "server.err");
  HttpClient c(static_cast<std::uint16_t>(port));
  EXPECT_EQ(json_of(c.request(verb::get, "/api/health"))["status"], "ok");
  for (const auto& p : {data / "jobs", data / "plans", data}) ::chmod(p.c_str(), 0555);
  const auto r = c.request(verb::post, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 10})");
  EXPECT_TRUE(r.status == 503 || r.status == 507) << r.status << " " << r.body;
  EXPECT_TRUE(json_of(r)["error"] == "storage_unavailable" || json_of(r)["error"] == "insufficient_storage") << r.body;
  EXPECT_EQ(r.body.find(data.string()), std::string::npos) << r.body;  // no server paths
  const auto health = json_of(c.request(verb::get, "/api/health"));
  EXPECT_EQ(health["status"], "degraded") << health.dump();
  EXPECT_TRUE(health["reason"].is_string()) << health.dump();
  for (const auto& p : {data, data / "jobs", data / "plans"}) ::chmod(p.c_str(), 0755);
  ::kill(pid, SIGTERM);
  ::waitpid(pid, nullptr, 0);
}

class CorruptData : public ::testing::Test {
 protected:
  CorruptData() {
    App app(test::arm_config(dir_.path()));
    Request r = make_request(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 500})");
    id_ = body_json(app.router().dispatch(r))["id"];
    EXPECT_EQ(test::wait_job(app.jobs(), id_).state, JobState::kDone);
  }
  Response get(App& app, const std::string& target) {
    Request r = make_request(Method::kGet, target);
    return app.router().dispatch(r);
  }
  void truncate(const std::string& name) {
    const auto p = dir_.path() / "jobs" / id_ / name;
    std::filesystem::resize_file(p, std::filesystem::file_size(p) / 2);
  }
  test::TempDir dir_;
  std::string id_;
};

TEST_F(CorruptData, ATruncatedMapIsDataCorruptWithoutAPath) {
  truncate("map.srm");
  App app(test::arm_config(dir_.path()));
  for (const char* route : {"/points.csv", "/points.ply", "/slice?axis=z&min=-1&max=1"}) {
    const auto r = get(app, "/api/srm/" + id_ + route);
    const auto e = expect_error(r, 500);
    EXPECT_EQ(e["error"], "data_corrupt") << route;
    EXPECT_EQ(r.body.find(dir_.path().string()), std::string::npos) << r.body;
    EXPECT_TRUE(e["field"].is_null()) << r.body;
  }
}

TEST_F(CorruptData, AFlippedBitInTheMapIsDataCorruptBeforeAnyRowIsSent) {
  const auto p = dir_.path() / "jobs" / id_ / "map.srm";
  std::string bytes = read_file_bytes(p);
  bytes[bytes.size() - 12] = static_cast<char>(bytes[bytes.size() - 12] ^ 4);  // the last joint value
  write_file_atomic(p, bytes);
  App app(test::arm_config(dir_.path()));
  const auto e = expect_error(get(app, "/api/srm/" + id_ + "/points.csv"), 500);
  EXPECT_EQ(e["error"], "data_corrupt");
}

TEST_F(CorruptData, ATruncatedPointBufferIsNotServed) {
  truncate("points.f32");
  App app(test::arm_config(dir_.path()));
  const auto e = expect_error(get(app, "/api/srm/" + id_ + "/points"), 500);
  EXPECT_EQ(e["error"], "data_corrupt");
}

TEST(RangeChecks, ImpossibleTargetsAndForeignJointsAreRefusedBeforeAnythingIsAccepted) {
  test::TempDir dir;
  App app(test::arm_config(dir.path()));
  auto post = [&](const std::string& target, const std::string& body) {
    Request r = make_request(Method::kPost, target, body);
    return Response::settle(app.router().dispatch(r));
  };
  auto e = expect_error(post("/api/plans", R"({"request": {"target": [1e155, 0, 0]}})"), 422);
  EXPECT_EQ(e["field"], "request.target[0]");
  e = expect_error(post("/api/plans", R"({"request": {"target": [3, 0, -1], "release_point": [0, -2000, 0]}})"), 422);
  EXPECT_EQ(e["field"], "request.release_point[1]");
  // A joint outside base -> tip would give a degenerate map.
  e = expect_error(post("/api/srm", R"({"chain_base": "link1", "chain_tip": "tool", "active_joints": ["j1"], "samples": 10})"),
                   422);
  EXPECT_EQ(e["field"], "active_joints[0]");
  EXPECT_TRUE(app.jobs().list().empty());
}

// ---- 6. Tokens ------------------------------------------------------------------------

TEST(Tokens, QueryTokensOnlyWhereABrowserCannotSendHeaders) {
  test::TempDir dir;
  AppConfig c = test::arm_config(dir.path());
  c.token = "s3cret-token";
  App app(c);
  const auto id = app.jobs().submit("x", {}, tiny_job(3));
  test::wait_job(app.jobs(), id);
  auto get = [&](const std::string& target) {
    Request r = make_request(Method::kGet, target);
    return app.router().dispatch(r, app.config().token);
  };
  const auto e = expect_error(get("/api/robot?access_token=s3cret-token"), 401);
  EXPECT_EQ(e["field"], "access_token");
  expect_error(get("/api/jobs/" + id + "?access_token=s3cret-token"), 401);
  EXPECT_EQ(get("/api/jobs/" + id + "/artifacts/out.txt?access_token=s3cret-token").status, 200);
  EXPECT_EQ(get("/api/jobs/" + id + "/events?access_token=s3cret-token").status, 200);
  expect_error(get("/api/jobs/" + id + "/artifacts/out.txt?access_token=wrong"), 401);
  // render.png (an <img src>) takes it instead of refusing an unknown parameter.
  const auto png = get("/api/render.png?width=64&height=64&access_token=s3cret-token");
  EXPECT_TRUE(png.status == 200 || png.status == 503) << png.status << " " << png.body;
  // Every download and stream route takes it; the flags live in one table (app.cpp).
  for (const auto& route : app.router().routes()) {
    if (route.query_token) {
      EXPECT_EQ(route.method, Method::kGet) << route.pattern;
    }
  }
}

TEST(Tokens, TokenFileWorksAndTheTokenIsNeverPrinted) {
  test::TempDir dir;
  test::write_text(dir.path() / "token", "file-token-42\n");
  const pid_t pid = start_binary(dir.path(), {"--token-file", (dir.path() / "token").string()});
  const int port = wait_port(dir.path());
  ASSERT_GT(port, 0);
  {
    HttpClient c(static_cast<std::uint16_t>(port));
    EXPECT_EQ(c.request(verb::get, "/api/robot").status, 401);
    EXPECT_EQ(c.request(verb::get, "/api/robot", {}, {{"Authorization", "Bearer file-token-42"}}).status, 200);
  }
  ::kill(pid, SIGTERM);
  ::waitpid(pid, nullptr, 0);
  EXPECT_EQ(read_file_bytes(dir.path() / "server.log").find("file-token-42"), std::string::npos);
  EXPECT_EQ(read_file_bytes(dir.path() / "server.err").find("file-token-42"), std::string::npos);
  // An empty token file is a usage error, not a server without auth.
  test::write_text(dir.path() / "empty", "\n");
  const pid_t bad = start_binary(dir.path(), {"--token-file", (dir.path() / "empty").string()});
  int status = 0;
  ::waitpid(bad, &status, 0);
  EXPECT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
}

}  // namespace
}  // namespace throwmap::server

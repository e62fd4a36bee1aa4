// SRM routes on the small arm: build as a job, data downloads, errors, cancel, restart.
#include <gtest/gtest.h>

#include <cstring>

#include "server_test_support.hpp"
#include "throwmap/srm_file.hpp"

namespace throwmap::server {
namespace {

using test::body_json;
using test::expect_error;
using test::make_request;

class SrmRoutes : public ::testing::Test {
 protected:
  SrmRoutes() : app_(config()) {}
  AppConfig config() {
    AppConfig c = test::arm_config(dir_.path());
    c.max_srm_samples = 2'000'000;
    c.srm_threads = 2;
    return c;
  }
  Response call(Method m, const std::string& target, const std::string& body = {}) {
    Request r = make_request(m, target, body);
    return Response::settle(app_.router().dispatch(r));
  }
  std::string build(std::uint64_t samples) {
    const auto r = call(Method::kPost, "/api/srm",
                        R"({"chain_base": "base", "chain_tip": "tool", "samples": )" + std::to_string(samples) +
                            R"(, "seed": 7})");
    EXPECT_EQ(r.status, 202) << r.body;
    return body_json(r)["id"];
  }
  test::TempDir dir_;
  App app_;
};

TEST_F(SrmRoutes, BuildsAndServesPointsPlyCsvAndSlices) {
  const std::string id = build(4000);
  const JobInfo info = test::wait_job(app_.jobs(), id);
  ASSERT_EQ(info.state, JobState::kDone) << info.error;
  const auto meta = body_json(call(Method::kGet, "/api/srm/" + id));
  const std::size_t n = meta["result"]["points"];
  EXPECT_GT(n, 1000u);
  EXPECT_EQ(meta["result"]["tried"], 4000);
  EXPECT_EQ(meta["links"]["points"], "/api/srm/" + id + "/points");

  const auto pts = call(Method::kGet, "/api/srm/" + id + "/points");
  ASSERT_EQ(pts.status, 200);
  ASSERT_EQ(pts.payload().size(), n * 12);
  // Same floats as the stored map.
  const SparseReachableMap map = load_srm(*app_.jobs().artifact(id, "map.srm"));
  ASSERT_EQ(map.size(), n);
  EXPECT_EQ(std::memcmp(pts.payload().data(), map.p_BE.data(), pts.payload().size()), 0);

  const auto ply = call(Method::kGet, "/api/srm/" + id + "/points.ply?color=joint_margin");
  ASSERT_EQ(ply.status, 200) << ply.body;
  EXPECT_EQ(ply.body.rfind("ply\n", 0), 0u);
  expect_error(call(Method::kGet, "/api/srm/" + id + "/points.ply?color=rainbow"), 422);
  const auto csv = call(Method::kGet, "/api/srm/" + id + "/points.csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.rfind("x,y,z,", 0), 0u);

  const auto slice = call(Method::kGet, "/api/srm/" + id + "/slice?axis=z&min=0.2&max=0.3");
  ASSERT_EQ(slice.status, 200) << slice.body;
  const auto sj = body_json(slice);
  const auto sb = call(Method::kGet, "/api/srm/" + id + "/slice?axis=2&min=0.2&max=0.3&format=f32");
  EXPECT_EQ(sb.body.size(), sj["count"].get<std::size_t>() * 12);
  for (const auto& p : sj["points"]) {
    EXPECT_GE(p[2].get<double>(), 0.2 - 1e-6);
    EXPECT_LE(p[2].get<double>(), 0.3 + 1e-6);
  }
  expect_error(call(Method::kGet, "/api/srm/" + id + "/slice?axis=w&min=0&max=1"), 422);
  expect_error(call(Method::kGet, "/api/srm/" + id + "/slice?min=1&max=0"), 422);
  expect_error(call(Method::kGet, "/api/srm/" + id + "/slice?min=a&max=1"), 400);
  expect_error(call(Method::kGet, "/api/srm/" + id + "/slice?min=nan&max=1"), 422);
  expect_error(call(Method::kGet, "/api/srm/" + id + "/slice?max=1"), 400);
  EXPECT_EQ(body_json(call(Method::kGet, "/api/srm"))["maps"].size(), 1u);

  // A second server on the same data directory serves the same map.
  {
    test::TempDir other;
    AppConfig c = config();
    App again(c);
    Request r = make_request(Method::kGet, "/api/srm/" + id + "/points");
    EXPECT_EQ(again.router().dispatch(r).payload(), pts.payload());
  }
  EXPECT_EQ(call(Method::kDelete, "/api/srm/" + id).status, 204);
  expect_error(call(Method::kGet, "/api/srm/" + id), 404);
}

TEST_F(SrmRoutes, RequestErrorsAndCancellation) {
  auto e = expect_error(call(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "nope", "samples": 10})"), 422);
  EXPECT_EQ(e["field"], "chain_tip");
  e = expect_error(call(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 0})"), 422);
  EXPECT_EQ(e["field"], "samples");
  e = expect_error(call(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 3000000})"), 422);
  EXPECT_EQ(e["field"], "samples");
  e = expect_error(call(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 1.5})"), 400);
  e = expect_error(call(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "sample": 10})"), 400);
  EXPECT_EQ(e["field"], "sample");
  e = expect_error(call(Method::kPost, "/api/srm",
                        R"({"chain_base": "base", "chain_tip": "tool", "samples": 10, "static_values": {"j1": 1e999}})"),
                   422);
  e = expect_error(call(Method::kPost, "/api/srm",
                        R"({"chain_base": "base", "chain_tip": "tool", "samples": 10, "active_joints": ["j1", "j1"]})"),
                   422);
  EXPECT_EQ(e["field"], "active_joints");
  e = expect_error(call(Method::kPost, "/api/srm", R"({"chain_base": "base", "chain_tip": "tool", "samples": 10, "p_TE": [0, 0]})"), 400);
  expect_error(call(Method::kGet, "/api/srm/0123456789abcdef"), 404);

  // A long build: 409 for its data while it runs, then cancel through the job route.
  const std::string id = build(2'000'000);
  expect_error(call(Method::kGet, "/api/srm/" + id + "/points"), 409);
  expect_error(call(Method::kDelete, "/api/srm/" + id), 409);
  EXPECT_EQ(call(Method::kPost, "/api/jobs/" + id + "/cancel").status, 202);
  const JobInfo info = test::wait_job(app_.jobs(), id);
  EXPECT_EQ(info.state, JobState::kCancelled);
  EXPECT_TRUE(info.artifacts.empty());
  EXPECT_FALSE(std::filesystem::exists(dir_.path() / "jobs" / id / "map.srm"));
}

}  // namespace
}  // namespace throwmap::server

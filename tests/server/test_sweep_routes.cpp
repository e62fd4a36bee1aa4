// /api/sweeps on the Hubo: a small grid as a job, its rows as JSON and CSV equal to core's
// table of the same definition, a cell re-planned to exactly its row, and the error classes.
#include <gtest/gtest.h>

#include <chrono>

#include "server_test_support.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/srm_file.hpp"
#include "throwmap/srm_index.hpp"
#include "throwmap/sweep.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap::server {
namespace {

// A sweep plans and simulates every target on the App's compute threads; on a loaded
// 2-core machine that takes tens of seconds. The wait only guards against a hang.
constexpr std::chrono::seconds kSweepWait{120};

using test::body_json;
using test::expect_error;
using test::make_request;

class SweepRoutes : public ::testing::Test {
 protected:
  SweepRoutes() {
    AppConfig c;
    c.data_dir = dir_.path();
    c.default_srm_samples = 30'000;
    c.srm_threads = 2;
    app_ = std::make_unique<App>(c);
  }
  Response call(Method m, const std::string& target, const std::string& body = {}) {
    Request r = make_request(m, target, body);
    return Response::settle(app_->router().dispatch(r));
  }
  std::string built_map() {
    const auto r = call(Method::kPost, "/api/srm",
                        R"({"chain_base": "Torso", "chain_tip": "rightHandGrasp", "samples": 30000, "seed": 1})");
    EXPECT_EQ(r.status, 202) << r.body;
    const std::string id = body_json(r)["id"];
    EXPECT_EQ(test::wait_job(app_->jobs(), id, kSweepWait).state, JobState::kDone);
    return id;
  }
  test::TempDir dir_;
  std::unique_ptr<App> app_;
};

TEST_F(SweepRoutes, AGridIsAJobWhoseRowsAreCoresTableAndWhoseCellsReplanToTheirRows) {
  const std::string srm = built_map();
  const std::string body = R"({"x": [1.5, 2.0, 2], "y": [-0.2, 0.2, 2], "seed": 5, "srm": ")" + srm +
                           R"(", "request": {"max_candidates": 150}})";
  const auto r = call(Method::kPost, "/api/sweeps", body);
  ASSERT_EQ(r.status, 202) << r.body;
  const auto job = body_json(r);
  const std::string id = job["id"];
  EXPECT_EQ(job["kind"], "sweep");
  EXPECT_EQ(job["links"]["results"], "/api/sweeps/" + id + "/results");
  ASSERT_EQ(test::wait_job(app_->jobs(), id, kSweepWait).state, JobState::kDone);

  const auto done = body_json(call(Method::kGet, "/api/sweeps/" + id));
  EXPECT_EQ(done["state"], "done");
  EXPECT_EQ(done["result"]["definition"]["seed"], 5);
  const auto results = body_json(call(Method::kGet, "/api/sweeps/" + id + "/results"));
  ASSERT_EQ(results["rows"].size(), 4u);
  EXPECT_EQ(results["columns"].size(), sweep_columns().size());

  // The oracle: core's sweep of the same definition on the same map, run here.
  const Model& model = app_->model();
  const auto map = load_srm(dir_.path() / "jobs" / srm / "map.srm");
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  const CollisionWorld world(model, CollisionOptions{}, load_default_acm(model));
  SweepDefinition d;
  d.grid = make_sweep_grid({1.5, 2.0, 2}, {-0.2, 0.2, 2});
  d.request = sweep_base_request(app_->profile().floor_z + SimulationOptions{}.ball_radius);
  d.request = throw_request_from_json(nlohmann::json::parse(R"({"max_candidates": 150})"), model, d.request);
  d.seed = 5;
  SweepContext c;
  c.model = &model;
  c.world = &world;
  c.map = &map;
  c.index = &index;
  c.limits = app_->profile().actuators;
  c.floor_z = app_->profile().floor_z;
  const auto rows = run_sweep(c, d, {0, 1, 2, 3});
  std::string csv = sweep_csv_header();
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(nlohmann::json::parse(rows[i].dump()), results["rows"][i]) << i;
    csv += sweep_csv_line(rows[i]);
  }
  const auto csv_res = call(Method::kGet, "/api/sweeps/" + id + "/results.csv");
  ASSERT_EQ(csv_res.status, 200);
  EXPECT_EQ(csv_res.payload(), csv);

  // A cell re-planned: the plan of its row (same request, same seed).
  for (int i = 0; i < 4; ++i) {
    const auto p = call(Method::kPost, "/api/sweeps/" + id + "/cells/" + std::to_string(i) + "/plan");
    ASSERT_EQ(p.status, 201) << p.body;
    const auto plan = body_json(p);
    EXPECT_EQ(plan["status"], results["rows"][static_cast<std::size_t>(i)]["status"]) << i;
    EXPECT_EQ(plan["candidates_tried"], results["rows"][static_cast<std::size_t>(i)]["candidates_tried"]) << i;
    if (plan["status"] == "ok") {
      EXPECT_EQ(plan["limit_ratio"], results["rows"][static_cast<std::size_t>(i)]["limit_ratio"]);
    }
    EXPECT_EQ(body_json(call(Method::kGet, plan["links"]["self"].get<std::string>()))["id"], plan["id"]);
  }
  EXPECT_EQ(body_json(call(Method::kGet, "/api/sweeps"))["sweeps"].size(), 1u);
}

TEST_F(SweepRoutes, BadInputIsRefusedBeforeAnythingIsQueued) {
  struct Case {
    const char* body;
    int status;
    const char* field;
  };
  const Case cases[] = {
      {R"({"x": [1.5, 2.0, 0], "y": [0, 0, 1]})", 422, "x"},
      {R"({"x": [2.0, 1.5, 3], "y": [0, 0, 1]})", 422, "x"},
      {R"({"x": [1.5, 2.0, 2]})", 400, "y"},
      {R"({"x": [1.5, 2.0], "y": [0, 0, 1]})", 400, "x"},
      {R"({"x": [1.5, 2.0, 100], "y": [-1, 1, 100]})", 422, "x"},
      {R"({"targets": []})", 400, "targets"},
      {R"({"targets": [[1.5, 0], [2.0]]})", 400, "targets[1]"},
      {R"({"targets": [[1.5, 0]], "x": [1, 1, 1]})", 400, "targets"},
      {R"({"targets": [[1.5, 0]], "monte_carlo": -1})", 422, "monte_carlo"},
      {R"({"targets": [[1.5, 0]], "radius": 0})", 422, "radius"},
      {R"({"targets": [[1.5, 0]], "request": {"max_candidates": 0}})", 422, "request.max_candidates"},
      {R"({"targets": [[1.5, 0]], "shards": 2})", 400, "shards"},
      {R"({"targets": [[1.5, 0]], "srm": "0123456789abcdef"})", 404, "srm"},
      {R"({"targets": [[1.5, 0]]})", 409, "srm"},  // no default map built yet
  };
  for (const Case& k : cases) {
    const auto e = expect_error(call(Method::kPost, "/api/sweeps", k.body), k.status);
    EXPECT_EQ(e["field"], k.field) << k.body;
  }
  EXPECT_TRUE(app_->jobs().list("sweep").empty());
  expect_error(call(Method::kGet, "/api/sweeps/0123456789abcdef"), 404);
  expect_error(call(Method::kPost, "/api/sweeps/0123456789abcdef/cells/0/plan"), 404);
}

TEST_F(SweepRoutes, CellsMustExistAndOtherJobsAreNotSweeps) {
  const std::string srm = built_map();
  const auto r = call(Method::kPost, "/api/sweeps", R"({"targets": [[1.5, 0.0]], "srm": ")" + srm + R"("})");
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = body_json(r)["id"];
  ASSERT_EQ(test::wait_job(app_->jobs(), id, kSweepWait).state, JobState::kDone);
  // The planner's own rules on the template come back before a job is queued.
  const auto bad = expect_error(
      call(Method::kPost, "/api/sweeps", R"({"targets": [[1.5, 0.0]], "request": {"t_e": -1}, "srm": ")" + srm + R"("})"),
      422);
  EXPECT_EQ(bad["field"], "request.t_e");
  EXPECT_EQ(app_->jobs().list("sweep").size(), 1u);
  expect_error(call(Method::kPost, "/api/sweeps/" + id + "/cells/1/plan"), 404);
  expect_error(call(Method::kPost, "/api/sweeps/" + id + "/cells/-1/plan"), 404);
  expect_error(call(Method::kPost, "/api/sweeps/" + id + "/cells/0x/plan"), 404);
  // A job of another kind is not a sweep.
  expect_error(call(Method::kGet, "/api/sweeps/" + srm + "/results"), 404);
}

}  // namespace
}  // namespace throwmap::server

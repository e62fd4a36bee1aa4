// Simulation routes on the Hubo: a plan simulated as a job (waiting in the POST and
// polling), the time series with limits, measured poses per frame with the ball, Monte
// Carlo, downloads, delete, and the error classes.
#include <gtest/gtest.h>

#include "server_test_support.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap::server {
namespace {

using test::body_json;
using test::expect_error;
using test::make_request;

class SimulationRoutes : public ::testing::Test {
 protected:
  SimulationRoutes() : app_(config()) {
    const auto r = call(Method::kPost, "/api/plans", R"({"preset": "paper", "request": {"retarget": true}})");
    EXPECT_EQ(r.status, 201) << r.body;
    plan_ = body_json(r)["id"];
  }
  AppConfig config() {
    AppConfig c;
    c.data_dir = dir_.path();
    c.default_srm_samples = 30'000;
    c.srm_threads = 2;
    return c;
  }
  Response call(Method m, const std::string& target, const std::string& body = {}) {
    Request r = make_request(m, target, body);
    return Response::settle(app_.router().dispatch(r));
  }
  test::TempDir dir_;
  App app_;
  std::string plan_;
};

TEST_F(SimulationRoutes, SimulatesAPlanAndServesItsSeriesAndPoses) {
  const auto r = call(Method::kPost, "/api/simulations", R"({"plan": ")" + plan_ + R"(", "wait_ms": 10000})");
  ASSERT_EQ(r.status, 201) << r.body;
  const auto sim = body_json(r);
  ASSERT_EQ(sim["state"], "done") << sim.dump();
  const std::string id = sim["id"];
  const auto& res = sim["result"];
  EXPECT_EQ(res["plan"], plan_);
  EXPECT_EQ(res["status"], "landed");
  EXPECT_TRUE(res["release"]["released"].get<bool>());
  EXPECT_TRUE(res["landing"]["error"].is_number());
  EXPECT_FALSE(res.contains("series"));  // the summary; the series has its own route
  EXPECT_EQ(body_json(call(Method::kGet, "/api/simulations/" + id))["result"], res);

  const auto series = body_json(call(Method::kGet, "/api/simulations/" + id + "/series?every=10"));
  const auto full = body_json(call(Method::kGet, "/api/simulations/" + id + "/series"));
  const std::size_t n = full["t"].size();
  ASSERT_GT(n, 100u);
  EXPECT_EQ(series["t"].size(), (n + 9) / 10);
  ASSERT_EQ(series["joints"].size(), 7u);
  for (const auto& j : series["joints"]) {
    EXPECT_EQ(j["q"].size(), series["t"].size());
    EXPECT_EQ(j["q_cmd"].size(), series["t"].size());
    EXPECT_GT(j["limits"]["torque"].get<double>(), 0.0) << j["name"];
  }
  EXPECT_EQ(series["joints"][0]["q"][1], full["joints"][0]["q"][10]);
  EXPECT_EQ(series["records"], n);
  const auto capped = body_json(call(Method::kGet, "/api/simulations/" + id + "/series?max_frames=100"));
  EXPECT_LE(capped["t"].size(), 100u);
  EXPECT_GT(capped["t"].size(), 50u);
  expect_error(call(Method::kGet, "/api/simulations/" + id + "/series?max_frames=100&every=2"), 400);

  // Measured poses: the grasp link follows the measured joints; the ball is in the hand
  // before the release.
  const auto poses = body_json(call(Method::kGet, "/api/simulations/" + id + "/poses?every=50"));
  const Model& m = app_.model();
  const std::size_t grasp = *m.find_link("rightHandGrasp");
  ASSERT_EQ(poses["frames"].size(), (n + 49) / 50);
  const auto& f0 = poses["frames"][0];
  for (int a = 0; a < 3; ++a)
    EXPECT_NEAR(f0["ball"][static_cast<std::size_t>(a)].get<double>(), f0["poses"][grasp][static_cast<std::size_t>(a)].get<double>(),
                1e-6);
  EXPECT_TRUE(poses["landing"]["landed"].get<bool>());
  EXPECT_EQ(f0["phase"], "setup");
  // The ball lands during the stop phase or after the last command.
  EXPECT_TRUE(poses["frames"].back()["phase"] == "hold" || poses["frames"].back()["phase"] == "stop");

  const auto csv = call(Method::kGet, "/api/simulations/" + id + "/series.csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(csv.body.rfind("t,", 0), 0u);
  ASSERT_EQ(call(Method::kGet, "/api/simulations/" + id + "/result.json").status, 200);
  EXPECT_EQ(body_json(call(Method::kGet, "/api/simulations"))["simulations"].size(), 1u);
  ASSERT_EQ(call(Method::kDelete, "/api/simulations/" + id).status, 204);
  expect_error(call(Method::kGet, "/api/simulations/" + id), 404);
}

TEST_F(SimulationRoutes, WithoutWaitingItIsAJobToFollow) {
  const auto r = call(Method::kPost, "/api/simulations",
                      R"({"plan": ")" + plan_ + R"(", "monte_carlo": {"runs": 8, "seed": 5}})");
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string id = body_json(r)["id"];
  ASSERT_EQ(test::wait_job(app_.jobs(), id, std::chrono::seconds(60)).state, JobState::kDone);
  expect_error(call(Method::kGet, "/api/simulations/" + id + "/series?every=0"), 422);
  const auto sim = body_json(call(Method::kGet, "/api/simulations/" + id));
  const auto& mc = sim["result"]["monte_carlo"];
  EXPECT_EQ(mc["runs"], 8);
  EXPECT_EQ(mc["seed"], 5);
  EXPECT_EQ(mc["samples"].size(), 8u);
  // The perturbations drawn from and the options run with, as the CLI reports them
  // (core's monte_carlo_json / simulation_options_json): the defaults where not given.
  EXPECT_EQ(mc["gain_jitter"].get<double>(), MonteCarloOptions{}.gain_jitter);
  EXPECT_EQ(mc["mass_jitter"].get<double>(), MonteCarloOptions{}.mass_jitter);
  const auto& options = sim["result"]["options"];
  EXPECT_EQ(options["floor_z"].get<double>(), app_.profile().floor_z);
  EXPECT_EQ(options["feedforward"], "none");
  EXPECT_TRUE(options["armature"].get<bool>());
  EXPECT_TRUE(options["implicit_velocity_loop"].get<bool>());
}

TEST_F(SimulationRoutes, ErrorsNameTheField) {
  const auto field = [&](const std::string& body, int status) {
    return expect_error(call(Method::kPost, "/api/simulations", body), status)["field"].get<std::string>();
  };
  const std::string p = R"({"plan": ")" + plan_ + R"(", )";
  EXPECT_EQ(field(R"({"plan": "0123456789abcdef"})", 404), "plan");
  EXPECT_EQ(field(R"({"options": {}})", 400), "plan");
  EXPECT_EQ(field(p + R"("options": {"dt": 0.003}})", 422), "options.dt");
  EXPECT_EQ(field(p + R"("options": {"dt": 1}})", 422), "options.dt");
  EXPECT_EQ(field(p + R"("options": {"feedforward": "magic"}})", 422), "options.feedforward");
  EXPECT_EQ(field(p + R"("options": {"ideal": "yes"}})", 400), "options.ideal");
  EXPECT_EQ(field(p + R"("options": {"dtt": 1}})", 400), "dtt");
  EXPECT_EQ(field(p + R"("monte_carlo": {"runs": 100000}})", 422), "monte_carlo.runs");
  EXPECT_EQ(field(p + R"("wait_ms": 600000})", 422), "wait_ms");
  expect_error(call(Method::kGet, "/api/simulations/0123456789abcdef/series"), 404);
  EXPECT_TRUE(body_json(call(Method::kGet, "/api/simulations"))["simulations"].empty());
}

}  // namespace
}  // namespace throwmap::server

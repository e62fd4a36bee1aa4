// Plan routes on the Hubo: the paper preset planned over HTTP, its trajectory, per-frame
// link poses (checked against core FK of the plan's own rows), the feasibility report,
// plans on a built SRM, persistence across a restart, and every error class.
#include <gtest/gtest.h>

#include "server_test_support.hpp"
#include "throwmap/kinematics.hpp"

namespace throwmap::server {
namespace {

using test::body_json;
using test::expect_error;
using test::make_request;

AppConfig hubo_config(const std::filesystem::path& data) {
  AppConfig c;
  c.data_dir = data;
  c.default_srm_samples = 30'000;
  c.srm_threads = 2;
  return c;
}

class PlanRoutes : public ::testing::Test {
 protected:
  PlanRoutes() : app_(std::make_unique<App>(hubo_config(dir_.path()))) {}
  Response call(Method m, const std::string& target, const std::string& body = {}) {
    Request r = make_request(m, target, body);
    return Response::settle(app_->router().dispatch(r));
  }
  nlohmann::json plan_preset(const std::string& extra = R"("retarget": true)") {
    const auto r = call(Method::kPost, "/api/plans", R"({"preset": "paper", "request": {)" + extra + "}}");
    EXPECT_EQ(r.status, 201) << r.body;
    return body_json(r);
  }
  test::TempDir dir_;
  std::unique_ptr<App> app_;
};

TEST_F(PlanRoutes, PresetPlanTrajectoryPosesAndReport) {
  const auto plan = plan_preset();
  ASSERT_EQ(plan["status"], "ok") << plan.dump();
  const std::string id = plan["id"];
  // The default map is an ordinary SRM resource, marked default.
  const auto map = body_json(call(Method::kGet, "/api/srm/" + plan["srm"].get<std::string>()));
  EXPECT_EQ(map["state"], "done");
  EXPECT_TRUE(map["params"]["default"].get<bool>());
  EXPECT_EQ(map["result"]["points"], plan["srm_samples"]);
  EXPECT_LT(plan["landing_miss_m"].get<double>(), 0.01);  // retargeted: lands on the target
  EXPECT_EQ(plan["links"]["poses"], "/api/plans/" + id + "/poses");

  const auto again = body_json(call(Method::kGet, "/api/plans/" + id));
  EXPECT_EQ(again["trajectory"], plan["trajectory"]);
  const auto list = body_json(call(Method::kGet, "/api/plans"));
  ASSERT_EQ(list["plans"].size(), 1u);
  EXPECT_EQ(list["plans"][0]["id"], id);

  const auto traj = body_json(call(Method::kGet, "/api/plans/" + id + "/trajectory"));
  const std::size_t n = plan["trajectory"].size();
  ASSERT_EQ(traj["q"].size(), n);
  ASSERT_EQ(traj["phase"].size(), n);
  EXPECT_EQ(traj["phase"][0], "setup");
  EXPECT_EQ(traj["phase"][traj["release_step"].get<std::size_t>()], "velocity");
  EXPECT_EQ(traj["phase"][n - 1], "stop");
  EXPECT_EQ(traj["joints"], plan["joints"]);

  const auto csv = call(Method::kGet, "/api/plans/" + id + "/trajectory.csv");
  ASSERT_EQ(csv.status, 200);
  EXPECT_EQ(std::count(csv.body.begin(), csv.body.end(), '\n'), static_cast<long>(n + 1));

  // Poses: every third row; the grasp point of each frame is core FK of that row, and on
  // the velocity line it is the line's point.
  const auto poses = body_json(call(Method::kGet, "/api/plans/" + id + "/poses?every=3"));
  ASSERT_EQ(poses["frames"].size(), (n + 2) / 3);
  const Model& m = app_->model();
  ASSERT_EQ(poses["links"].size(), m.links.size());
  const std::size_t grasp = *m.find_link("rightHandGrasp");
  KinematicsData data(m);
  VecX q = m.home_configuration();
  for (const auto& [name, v] : plan["request"]["q_initial"].items()) q[*m.find_q(name)] = v.get<double>();
  for (const auto& f : poses["frames"]) {
    const std::size_t k = f["k"];
    ASSERT_EQ(k % 3, 0u);
    const auto& row = plan["trajectory"][k]["q"];
    for (std::size_t c = 0; c < row.size(); ++c) q[*m.find_q(plan["joints"][c])] = row[c].get<double>();
    forward_kinematics(m, q, data);
    const auto& pose = f["poses"][grasp];
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(pose[static_cast<std::size_t>(i)].get<double>(), data.X_WL[grasp].translation()[i], 1e-12);
  }
  const std::size_t start = plan["line_start_step"];
  const auto full = body_json(call(Method::kGet, "/api/plans/" + id + "/poses"));
  for (std::size_t i = 0; i < plan["line"].size(); ++i)
    for (int a = 0; a < 3; ++a)
      EXPECT_NEAR(full["ee"][start + i][static_cast<std::size_t>(a)].get<double>(),
                  plan["line"][i]["p_W"][static_cast<std::size_t>(a)].get<double>(), 2e-3)
          << "line point " << i;

  // The report: a violation row for each limit a joint exceeds, none otherwise.
  const auto rep = body_json(call(Method::kGet, "/api/plans/" + id + "/feasibility"));
  std::size_t flagged = 0;
  for (const auto& j : rep["joints"])
    flagged += !j["velocity_ok"].get<bool>() + !j["acceleration_ok"].get<bool>() + !j["torque_ok"].get<bool>();
  EXPECT_EQ(rep["violations"].size(), flagged);
  EXPECT_EQ(rep["feasible"].get<bool>(), flagged == 0);
  for (const auto& v : rep["violations"]) EXPECT_GT(v["peak"].get<double>(), v["limit"].get<double>());

  ASSERT_EQ(call(Method::kDelete, "/api/plans/" + id).status, 204);
  expect_error(call(Method::kGet, "/api/plans/" + id), 404);
}

TEST_F(PlanRoutes, PlansSurviveARestart) {
  const auto plan = plan_preset();
  const std::string id = plan["id"];
  app_.reset();
  app_ = std::make_unique<App>(hubo_config(dir_.path()));
  const auto r = call(Method::kGet, "/api/plans/" + id);
  ASSERT_EQ(r.status, 200) << r.body;
  auto back = body_json(r);
  back.erase("links");
  auto expected = plan;
  expected.erase("links");
  EXPECT_EQ(back, expected);
  EXPECT_EQ(body_json(call(Method::kGet, "/api/plans/" + id + "/trajectory"))["q"].size(), plan["trajectory"].size());
  // The default map came back too: the next plan uses it rather than building another.
  EXPECT_EQ(plan_preset()["srm"], plan["srm"]);
  EXPECT_EQ(body_json(call(Method::kGet, "/api/srm"))["maps"].size(), 1u);
}

TEST_F(PlanRoutes, PlansOnABuiltMap) {
  const auto r = call(Method::kPost, "/api/srm",
                      R"({"chain_base": "Torso", "chain_tip": "rightHandGrasp", "samples": 20000, "seed": 3})");
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string srm = body_json(r)["id"];
  ASSERT_EQ(test::wait_job(app_->jobs(), srm, std::chrono::seconds(60)).state, JobState::kDone);
  const auto p = call(Method::kPost, "/api/plans",
                      R"({"preset": "paper", "srm": ")" + srm + R"(", "request": {"retarget": true}})");
  ASSERT_EQ(p.status, 201) << p.body;
  EXPECT_EQ(body_json(p)["srm"], srm);
  EXPECT_EQ(body_json(p)["srm_samples"], body_json(call(Method::kGet, "/api/srm/" + srm))["result"]["points"]);
  // Once the map is deleted, plans can no longer name it.
  ASSERT_EQ(call(Method::kDelete, "/api/srm/" + srm).status, 204);
  const auto gone = expect_error(call(Method::kPost, "/api/plans", R"({"srm": ")" + srm + R"("})"), 404);
  EXPECT_EQ(gone["field"], "srm");
}

TEST_F(PlanRoutes, APlanOnAMapWithStaticJointsStartsFromThem) {
  // The left shoulder held off its rest value: a request without q_initial starts from the
  // rest pose with the map's static joints (core's RobotContext::initial_pose, as the CLI).
  const auto r = call(Method::kPost, "/api/srm",
                      R"({"chain_base": "Torso", "chain_tip": "rightHandGrasp", "samples": 20000, "seed": 3,
                          "static_values": {"LSP": 0.3}})");
  ASSERT_EQ(r.status, 202) << r.body;
  const std::string srm = body_json(r)["id"];
  ASSERT_EQ(test::wait_job(app_->jobs(), srm, std::chrono::seconds(60)).state, JobState::kDone);
  const auto p = call(Method::kPost, "/api/plans",
                      R"({"preset": "paper", "srm": ")" + srm + R"(", "request": {"retarget": true}})");
  ASSERT_EQ(p.status, 201) << p.body;
  const auto q = body_json(p)["request"]["q_initial"];
  EXPECT_DOUBLE_EQ(q["LSP"].get<double>(), 0.3);
  const Model& m = app_->model();
  EXPECT_DOUBLE_EQ(q["RSP"].get<double>(), m.home_configuration()[*m.find_q("RSP")]);
}

TEST_F(PlanRoutes, FailedSearchIsAPlanWithAStatus) {
  // d = 1 um: no line stays that close to the samples; an expected outcome, not an error.
  const auto plan = plan_preset(R"("d": 1e-6, "max_candidates": 20)");
  EXPECT_EQ(plan["status"], "no_candidate");
  EXPECT_EQ(plan["candidates_tried"], 20);
  const std::string id = plan["id"];
  expect_error(call(Method::kGet, "/api/plans/" + id + "/trajectory"), 409);
  expect_error(call(Method::kGet, "/api/plans/" + id + "/poses"), 409);
  const auto sim = expect_error(call(Method::kPost, "/api/simulations", R"({"plan": ")" + id + R"("})"), 409);
  EXPECT_EQ(sim["field"], "plan");
}

TEST_F(PlanRoutes, ErrorsNameTheField) {
  const auto field = [&](const std::string& body, int status) {
    return expect_error(call(Method::kPost, "/api/plans", body), status)["field"].get<std::string>();
  };
  EXPECT_EQ(field(R"({"preset": "paper", "request": {"t_e": 0.105}})", 422), "request.t_e");
  EXPECT_EQ(field(R"({"request": {"T_r": -1}})", 422), "request.T_r");
  EXPECT_EQ(field(R"({"request": {"T_r": 0.00001}})", 422), "request.T_r");
  EXPECT_EQ(field(R"({"request": {"t_e": 100}})", 422), "request.t_e");
  EXPECT_EQ(field(R"({"request": {"target": [1, "a", 0]}})", 422), "request.target");
  EXPECT_EQ(field(R"({"request": {"ik": {"gain": "x"}}})", 422), "request.ik.gain");
  EXPECT_EQ(field(R"({"request": {"max_candidates": 6000}})", 422), "request.max_candidates");
  EXPECT_EQ(field(R"({"request": {"q_initial": {"RSP": 9}}})", 422), "request.q_initial");
  EXPECT_EQ(field(R"({"request": {"bogus": 1}})", 422), "request.bogus");
  EXPECT_EQ(field(R"({"preset": "juggle"})", 422), "preset");
  EXPECT_EQ(field(R"({"srm": "0123456789abcdef"})", 404), "srm");
  EXPECT_EQ(field(R"({"srm": "../etc"})", 404), "srm");
  EXPECT_EQ(field(R"({"requests": {}})", 400), "requests");
  EXPECT_EQ(field(R"({"request": [1]})", 400), "request");
  expect_error(call(Method::kPost, "/api/plans", "{"), 400);
  expect_error(call(Method::kGet, "/api/plans/0123456789abcdef"), 404);
  expect_error(call(Method::kGet, "/api/plans/not-an-id/poses"), 404);
  expect_error(call(Method::kPut, "/api/plans"), 405);
  const auto preset = body_json(call(Method::kGet, "/api/presets/plan"));
  EXPECT_EQ(preset["paper"]["t_e"], 0.1);
  EXPECT_EQ(preset["paper"]["T_r"], 0.01);
  EXPECT_EQ(preset["paper"]["pitch_deg"], 45.0);
}

TEST_F(PlanRoutes, PoseFramesAreCapped) {
  const auto plan = plan_preset();
  const std::string id = plan["id"];
  const auto e = expect_error(call(Method::kGet, "/api/plans/" + id + "/poses?every=0"), 422);
  EXPECT_EQ(e["field"], "every");
  expect_error(call(Method::kGet, "/api/plans/" + id + "/poses?every=x"), 400);
}

}  // namespace
}  // namespace throwmap::server

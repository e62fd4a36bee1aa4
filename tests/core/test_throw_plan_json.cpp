// JSON forms of requests and plans: a planned throw survives to_json -> from_json ->
// to_json unchanged, request fields are parsed and refused by name, and the command
// trajectory handed to the simulation is the plan's chain columns.
#include <gtest/gtest.h>

#include "test_support.hpp"
#include "throwmap/actuator_limits.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/error.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap {
namespace {

using nlohmann::json;

struct Planned {
  const Model& model = test::hubo();
  std::unique_ptr<CollisionWorld> world;
  SparseReachableMap map;
  std::unique_ptr<SrmIndex> index;
  ThrowPlan plan;
  Planned() {
    world = std::make_unique<CollisionWorld>(model, CollisionOptions{}, load_default_acm(model));
    map = test::hubo_right_arm_srm(*world, 30000);
    index = std::make_unique<SrmIndex>(map, SrmIndexKind::kVoxelHash);
    ThrowPlanner planner(*world, map, *index, default_actuator_limits(model));
    ThrowRequest req = paper_preset_request();
    req.retarget = true;
    plan = planner.plan(req);
  }
};

const Planned& planned() {
  static const Planned p;
  return p;
}

TEST(ThrowPlanJson, PlanRoundTripsExactly) {
  const Planned& P = planned();
  ASSERT_EQ(P.plan.status, PlanStatus::kOk);
  const json j = to_json(P.plan, P.model);
  const ThrowPlan back = throw_plan_from_json(json::parse(j.dump()), P.model);
  EXPECT_EQ(to_json(back, P.model), j);
  ASSERT_EQ(back.q.size(), P.plan.q.size());
  for (std::size_t k = 0; k < back.q.size(); ++k) EXPECT_EQ(back.q[k], P.plan.q[k]) << "row " << k;
  EXPECT_EQ(back.phase, P.plan.phase);
  EXPECT_EQ(back.line_q.size(), P.plan.line_q.size());
  EXPECT_EQ(back.release.V_W, P.plan.release.V_W);
  EXPECT_EQ(back.chain_q, P.plan.chain_q);
  EXPECT_EQ(back.grasp_link, "rightHandGrasp");
  EXPECT_EQ(back.feasible, P.plan.feasible);
  ASSERT_EQ(back.feasibility.size(), P.plan.feasibility.size());
  for (std::size_t i = 0; i < back.feasibility.size(); ++i)
    EXPECT_EQ(back.feasibility[i].peak_torque, P.plan.feasibility[i].peak_torque);
}

TEST(ThrowPlanJson, PlanOfAnotherModelIsRefused) {
  const Planned& P = planned();
  json j = to_json(P.plan, P.model);
  j["model_hash"] = "0000000000000000";
  try {
    throw_plan_from_json(j, P.model);
    FAIL() << "accepted a foreign plan";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "plan.model_hash");
  }
  j = to_json(P.plan, P.model);
  j["trajectory"][0]["q"] = json::array({1.0});
  EXPECT_THROW(throw_plan_from_json(j, P.model), InputError);
}

TEST(ThrowPlanJson, RequestFieldsParseOverTheBase) {
  const Model& m = test::hubo();
  const ThrowRequest r = throw_request_from_json(
      json::parse(R"({"target": [2, 0.5, -1], "pitch_deg": 30, "t_e": 0.2, "style": "overhand", "entry": "moving",
                      "ik": {"method": "dls", "damping": 0.05}, "q_initial": {"RSP": -0.3}, "seed": 7})"),
      m, paper_preset_request());
  EXPECT_EQ(r.p_WT, Vec3(2, 0.5, -1));
  EXPECT_NEAR(*r.pitch, 30 * M_PI / 180, 1e-15);
  EXPECT_EQ(r.t_e, 0.2);
  EXPECT_EQ(r.T_r, paper_preset_request().T_r);  // from the base
  EXPECT_EQ(r.style, ThrowStyle::kOverhand);
  EXPECT_EQ(r.entry, EntryMode::kMoving);
  EXPECT_EQ(r.ik.method, IkMethod::kDampedLeastSquares);
  EXPECT_EQ(r.ik.damping, 0.05);
  EXPECT_EQ(r.seed, 7u);
  ASSERT_EQ(r.q_initial.size(), m.nq());
  VecX expected = m.home_configuration();
  expected[*m.find_q("RSP")] = -0.3;
  EXPECT_EQ(r.q_initial, expected);
  // The request's own JSON reads back to the same request.
  const ThrowRequest again = throw_request_from_json(to_json(r, m), m);
  EXPECT_EQ(to_json(again, m), to_json(r, m));
}

void expect_field(const std::string& body, const std::string& field) {
  try {
    throw_request_from_json(json::parse(body), test::hubo());
    ADD_FAILURE() << body << " was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), field) << body << ": " << e.what();
  }
}

TEST(ThrowPlanJson, BadRequestFieldsAreNamed) {
  expect_field(R"({"targett": [1, 0, 0]})", "targett");
  expect_field(R"({"target": [1, 0]})", "target");
  expect_field(R"({"t_e": "0.1"})", "t_e");
  expect_field(R"({"style": "backhand"})", "style");
  expect_field(R"({"ik": {"gain": null}})", "ik.gain");
  expect_field(R"({"ik": {"speed": 1}})", "ik.speed");
  expect_field(R"({"q_initial": {"XYZ": 0}})", "q_initial.XYZ");
  expect_field(R"({"max_candidates": 1000000})", "max_candidates");
  expect_field(R"({"solutions": 0})", "solutions");
  expect_field(R"({"seed": -1})", "seed");
  expect_field(R"({"retarget": 1})", "retarget");
  expect_field(R"([1, 2])", "request");
  expect_field(R"({"T_r": 0.00001})", "T_r");
  expect_field(R"({"T_r": 0.0001, "t_e": 1.0})", "t_e");  // 10,001 line points
}

TEST(ThrowPlanJson, CommandTrajectoryIsTheChainColumns) {
  const Planned& P = planned();
  const CommandTrajectory tr = command_trajectory(P.plan);
  EXPECT_EQ(tr.T_r, P.plan.request.T_r);
  EXPECT_EQ(tr.joint_names, P.plan.joint_names);
  ASSERT_EQ(tr.q.size(), P.plan.q.size());
  for (std::size_t k = 0; k < tr.q.size(); ++k)
    for (std::size_t c = 0; c < P.plan.chain_q.size(); ++c)
      EXPECT_EQ(tr.q[k][static_cast<Eigen::Index>(c)], P.plan.q[k][P.plan.chain_q[c]]);
  EXPECT_EQ(tr.q_rest, P.plan.request.q_initial);
  EXPECT_EQ(tr.release_index, P.plan.release_step);
  EXPECT_EQ(tr.planned_release_p_W, P.plan.p_WR_actual);
  EXPECT_EQ(tr.planned_release_v_W, P.plan.release.V_W);
  EXPECT_EQ(tr.target_W, P.plan.request.p_WT);
  EXPECT_EQ(tr.grasp_link, "rightHandGrasp");
  ThrowPlan failed = P.plan;
  failed.status = PlanStatus::kNoCandidate;
  EXPECT_THROW(command_trajectory(failed), InputError);
}

}  // namespace
}  // namespace throwmap

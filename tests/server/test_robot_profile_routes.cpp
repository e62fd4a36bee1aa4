// A third-party humanoid served as its vendor ships it (issue 13): tests/data/vendor_humanoid
// with nothing beside its URDF plans and simulates through /api/plans and /api/simulations,
// the ACM sampled once into the data directory, the landing on the robot's own floor.
#include <gtest/gtest.h>

#include "server_test_support.hpp"

namespace throwmap::server {
namespace {

using test::body_json;
using test::make_request;

std::filesystem::path vendor_urdf() {
  return test::data_dir() / ".." / ".." / "data" / "vendor_humanoid" / "vendor_humanoid.urdf";
}

TEST(RobotProfileRoutes, AVendorHumanoidPlansAndSimulatesOnItsOwnFloor) {
  test::TempDir dir;
  AppConfig c;
  c.data_dir = dir.path();
  c.model_path = vendor_urdf();
  c.default_srm_samples = 30'000;
  c.srm_threads = 2;
  App app(c);
  EXPECT_NEAR(app.profile().floor_z, -0.80, 1e-6);
  EXPECT_EQ(app.profile().chains.at(0).tip, "r_hand");
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "acm"));  // sampled once, cached in the data dir
  auto call = [&](Method m, const std::string& target, const std::string& body) {
    Request r = make_request(m, target, body);
    return Response::settle(app.router().dispatch(r));
  };
  // GET /api/robot carries the profile (what `throwmap model profile` writes).
  const auto robot = body_json(call(Method::kGet, "/api/robot", ""));
  EXPECT_NEAR(robot["profile"]["floor_z"].get<double>(), -0.80, 1e-6) << robot["profile"].dump();
  EXPECT_EQ(robot["profile"]["floor_source"], "feet");
  // No ACM ships beside its URDF: its proxies are the convex parts of its meshes (auto).
  EXPECT_EQ(robot["proxies"], "decomposed");
  // The default map is the profile's first arm (chest -> r_hand); [x, y] is on its floor.
  const auto p = call(Method::kPost, "/api/plans", R"({"request": {"target": [2.0, 0.0], "budget_ms": 0}})");
  ASSERT_EQ(p.status, 201) << p.body;
  const auto plan = body_json(p);
  ASSERT_EQ(plan["status"], "ok") << plan.dump();
  EXPECT_EQ(plan["grasp_link"], "r_hand");
  EXPECT_NEAR(plan["request"]["target"][2].get<double>(), -0.80 + 0.0285, 1e-9);
  const auto s = call(Method::kPost, "/api/simulations",
                      R"({"plan": ")" + plan["id"].get<std::string>() + R"(", "wait_ms": 10000})");
  ASSERT_EQ(s.status, 201) << s.body;
  const auto sim = body_json(s);
  ASSERT_EQ(sim["state"], "done") << sim.dump();
  EXPECT_EQ(sim["result"]["status"], "landed");
  EXPECT_NEAR(sim["result"]["landing"]["p"][2].get<double>(), -0.80 + 0.0285, 2e-3);
  // URDF-only actuators track with computed torque (RobotContext::feedforward): the ball
  // lands near its target (the pure PD servo misses this robot's targets by decimetres).
  EXPECT_LT(sim["result"]["landing"]["error"].get<double>(), 0.10) << sim["result"]["landing"].dump();
}

}  // namespace
}  // namespace throwmap::server

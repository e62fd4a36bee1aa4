// The robot-level defaults and policy both front ends call (robot_context.hpp): the
// default map of the Hubo is the right-arm map the CLI and the server built before they
// shared it, ideal actuators get computed-torque feedforward unless told otherwise, the
// robot's floor goes into requests, simulations and sweeps, the ACM choice says where it
// came from; and the JSON of the simulation options and the Monte Carlo metadata.
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/chain.hpp"
#include "throwmap/model_loader.hpp"
#include "throwmap/robot_context.hpp"
#include "throwmap/throw_style.hpp"
#include "throwmap/throw_plan_json.hpp"

namespace throwmap {
namespace {

namespace fs = std::filesystem;

// The Hubo ships its ACMs, so no cache is needed (nothing is sampled).
const RobotContext& hubo() {
  static const RobotContext context(test::hubo(), "", ProfileOptions{});
  return context;
}

TEST(RobotContext, LoadsTheEmbeddedHuboWhenNoUrdfIsGiven) {
  ModelLoadOptions o;
  o.load_visual_meshes = false;
  o.load_collision_meshes = false;
  const Model m = load_robot_model("", o);
  EXPECT_EQ(m.name, test::hubo().name);
  EXPECT_EQ(m.nq(), test::hubo().nq());
  EXPECT_THROW(load_robot_model(test::data_dir() / "no_such_robot.urdf"), InputError);
}

TEST(RobotContext, TheModelStandsAtTheProfilesRestPose) {
  const RobotContext& c = hubo();
  EXPECT_EQ(c.profile().rest_source, "home");
  EXPECT_TRUE(c.model().home_configuration() == c.profile().rest);
  EXPECT_EQ(c.model().hash(), test::hubo().hash());
}

TEST(RobotContext, IdealActuatorsTrackWithComputedTorqueUnlessTold) {
  EXPECT_EQ(hubo().feedforward(true), Feedforward::kInverseDynamics);
  EXPECT_EQ(hubo().feedforward(false), Feedforward::kNone);
  // The Hubo's own actuators: the simulator's own default, a pure PD servo.
  EXPECT_EQ(hubo().feedforward(SimulationOptions{}.ideal), SimulationOptions{}.feedforward);
  EXPECT_EQ(hubo().simulation_options().feedforward, Feedforward::kNone);
  // Actuators known only from a URDF: computed torque, in the simulation defaults too.
  ProfileOptions o;
  o.acm_samples = 500;
  o.cache_dir = fs::temp_directory_path() / ("throwmap-test-feedforward-" + std::to_string(::getpid()));
  const RobotContext vendor(load_model(test::data_dir() / "vendor_humanoid" / "vendor_humanoid.urdf"), "", o);
  fs::remove_all(o.cache_dir);
  ASSERT_EQ(vendor.profile().actuators_source, "urdf");
  EXPECT_EQ(vendor.feedforward(false), Feedforward::kInverseDynamics);
  EXPECT_EQ(vendor.simulation_options().feedforward, Feedforward::kInverseDynamics);
}

TEST(RobotContext, TheHuboDefaultMapIsTheRightArmMapBothFrontEndsBuilt) {
  const auto r = hubo().default_map_request();
  ASSERT_TRUE(r);
  // What `throwmap plan` (no --srm) and the server's "default" map built before: the
  // chain Torso -> rightHandGrasp, its seven joints active, 100k samples, seed 1.
  EXPECT_EQ(r->chain_base, "Torso");
  EXPECT_EQ(r->chain_tip, "rightHandGrasp");
  const std::vector<std::string> arm = {"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"};
  EXPECT_EQ(r->active_joints, arm);
  EXPECT_EQ(r->samples, 100000u);
  EXPECT_EQ(r->seed, 1u);
  EXPECT_TRUE(r->static_values.empty());
  EXPECT_TRUE(r->p_TE.isZero());
  // A server with another sample count keeps the rest.
  const auto small = hubo().default_map_request(5000);
  ASSERT_TRUE(small);
  EXPECT_EQ(small->samples, 5000u);
  EXPECT_EQ(small->active_joints, arm);
}

TEST(RobotContext, ChainsComeFromTheProfileOrTheTree) {
  const RobotContext& c = hubo();
  const auto right = c.chain("", "");
  ASSERT_TRUE(right);
  EXPECT_EQ(right->name, "right");
  EXPECT_EQ(right->base, "Torso");
  EXPECT_EQ(right->tip, "rightHandGrasp");
  const auto left = c.chain("", "leftHandGrasp");
  ASSERT_TRUE(left);
  EXPECT_EQ(left->name, "left");
  // A base given replaces the profile's.
  const auto shorter = c.chain("Body_RSP", "rightHandGrasp");
  ASSERT_TRUE(shorter);
  EXPECT_EQ(shorter->base, "Body_RSP");
  EXPECT_EQ(shorter->tip, "rightHandGrasp");
  // A link that is not a profile arm: the base from the tree, errors under the caller's name.
  try {
    (void)c.chain("", "noSuchLink", "--chain-tip");
    FAIL() << "an unknown tip was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "--chain-tip");
  }
  // The map of an arm: its joints active, the sample count and seed as asked.
  const SrmRequest m = c.map_request(*left, 2000, 7);
  EXPECT_EQ(m.chain_tip, "leftHandGrasp");
  EXPECT_EQ(m.active_joints.size(), 7u);
  EXPECT_EQ(m.samples, 2000u);
  EXPECT_EQ(m.seed, 7u);
}

TEST(RobotContext, AProfileWithoutArmsHasNoDefaultMap) {
  const fs::path file = fs::temp_directory_path() / ("throwmap_context_noarm_" + std::to_string(::getpid()) + ".json");
  std::ofstream(file) << R"({"chains": []})";
  const RobotContext c(test::hubo(), file, ProfileOptions{});
  fs::remove(file);
  EXPECT_FALSE(c.default_map_request());
  EXPECT_FALSE(c.chain("", ""));
  // A tip still works: its base comes from the tree.
  const auto arm = c.chain("", "rightHandGrasp");
  ASSERT_TRUE(arm);
  EXPECT_EQ(arm->base, "Torso");
}

TEST(RobotContext, TheRobotsFloorGoesIntoRequestsSimulationsAndSweeps) {
  const RobotContext& c = hubo();
  const double floor = c.profile().floor_z;
  ThrowRequestLimits caps;
  caps.max_candidates = 5000;
  caps.max_budget_ms = 5000;
  const ThrowRequestLimits l = c.request_limits(caps);
  ASSERT_TRUE(l.floor_z);
  EXPECT_EQ(*l.floor_z, floor);
  EXPECT_EQ(l.max_candidates, 5000);  // the caps stay
  EXPECT_EQ(l.max_budget_ms, 5000);
  EXPECT_EQ(l.max_solutions, ThrowRequestLimits{}.max_solutions);

  const SimulationOptions o = c.simulation_options();
  EXPECT_EQ(o.floor_z, floor);
  const SimulationOptions d;
  EXPECT_EQ(o.dt, d.dt);
  EXPECT_EQ(o.bandwidth_hz, d.bandwidth_hz);
  EXPECT_EQ(o.feedforward, d.feedforward);

  const ThrowRequest s = c.sweep_request();
  EXPECT_EQ(s.p_WT.z(), floor + d.ball_radius);
  EXPECT_EQ(s.budget_ms, kSweepDefaultBudgetMs);
  EXPECT_EQ(s.max_candidates, kSweepDefaultMaxCandidates);
}

TEST(RobotContext, TheAcmSaysWhereItCameFrom) {
  const RobotContext& c = hubo();
  const RobotAcm proxy = c.acm(CollisionMode::kProxy);
  EXPECT_EQ(proxy.source, "acm.json");
  EXPECT_TRUE(proxy.note.empty());
  EXPECT_EQ(proxy.acm.mode, "proxy");
  // The profile checked its rest pose with the same matrix.
  ASSERT_TRUE(c.profile().proxy_acm);
  EXPECT_EQ(acm_to_json(proxy.acm, c.model()), acm_to_json(*c.profile().proxy_acm, c.model()));
  const RobotAcm mesh = c.acm(CollisionMode::kMesh);
  EXPECT_EQ(mesh.source, "acm_mesh.json");
  EXPECT_EQ(mesh.acm.mode, "mesh");
}

TEST(RobotContext, PresetsArePlacedOnTheRobotsOwnFloorAndShoulder) {
  // The Hubo's are the paper's numbers, bit for bit.
  for (const std::string& name : preset_names()) {
    const ThrowRequest placed = hubo().preset_request(name), paper = preset_request(name);
    EXPECT_EQ(placed.p_WT, paper.p_WT) << name;
    EXPECT_EQ(placed.p_WR, paper.p_WR) << name;
    EXPECT_EQ(placed.pitch, paper.pitch) << name;
    EXPECT_EQ(placed.method, paper.method) << name;
  }
  // Another robot: its floor (the ball resting on it) and its first arm's shoulder.
  ProfileOptions o;
  o.acm_samples = 500;
  o.cache_dir = fs::temp_directory_path() / ("throwmap-test-presets-" + std::to_string(::getpid()));
  const RobotContext vendor(load_model(test::data_dir() / "vendor_humanoid" / "vendor_humanoid.urdf"), "", o);
  fs::remove_all(o.cache_dir);
  const ThrowRequest r = vendor.preset_request("paper-executable");
  const double floor = vendor.profile().floor_z;
  EXPECT_NEAR(r.p_WT.z(), floor + 0.0285, 1e-12);
  EXPECT_EQ(r.p_WT.x(), 3.0);
  ASSERT_TRUE(r.p_WR);
  EXPECT_NEAR(r.p_WR->z(), floor + 0.8, 1e-12);
  const auto arm = vendor.profile().chain_for_tip("");
  ASSERT_TRUE(arm);
  // Its shoulder's first three axes: the reference point lies within 5 cm aside of the
  // shoulder joint, on the arm's side of the body.
  const ArmFrame frame = arm_frame(vendor.model(), make_chain(vendor.model(), arm->base, arm->tip), vendor.profile().rest);
  EXPECT_NEAR(r.p_WR->y(), frame.p_WS.y(), 0.05);
  EXPECT_GT(r.p_WR->y() * frame.side, 0.0);
  EXPECT_NE(r.p_WR->y(), preset_request("paper").p_WR->y());
  EXPECT_THROW(vendor.preset_request("nope", "--preset"), InputError);
}

TEST(RobotContext, ASweepContextCarriesTheRobotsActuatorsAndFloor) {
  const RobotContext& c = hubo();
  const CollisionWorld world(c.model(), CollisionOptions{}, c.acm(CollisionMode::kProxy).acm);
  const SparseReachableMap map = test::hubo_right_arm_srm(world, 2000);
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  const SweepContext s = c.sweep_context(world, map, index);
  EXPECT_EQ(s.model, &c.model());
  EXPECT_EQ(s.world, &world);
  EXPECT_EQ(s.map, &map);
  EXPECT_EQ(s.index, &index);
  EXPECT_EQ(s.floor_z, c.profile().floor_z);
  EXPECT_TRUE(s.limits.max_torque == c.profile().actuators.max_torque);
  EXPECT_EQ(s.feedforward, c.feedforward(false));
}

TEST(RobotContext, APlanStartsAtTheRestPoseWithItsMapsStaticJoints) {
  const RobotContext& c = hubo();
  const CollisionWorld world(c.model(), CollisionOptions{}, c.acm(CollisionMode::kProxy).acm);
  SrmRequest r = *c.default_map_request(500);
  r.static_values["LSP"] = 0.3;  // the left shoulder off its rest value
  SrmBuildOptions o;
  o.threads = 1;
  const SparseReachableMap map = build_srm(world, r, o);
  const VecX q = c.initial_pose(map.header);
  const VecX rest = c.model().home_configuration();
  ASSERT_EQ(q.size(), rest.size());
  for (int i = 0; i < c.model().nq(); ++i) {
    const std::string& name = c.model().q_joint(i).name;
    if (name == "LSP")
      EXPECT_DOUBLE_EQ(q[i], 0.3);
    else
      EXPECT_EQ(q[i], rest[i]) << name;  // the chain's joints too: the plan moves them from rest
  }
}

TEST(SimulationOptionsJson, EveryFieldInOrderAndExact) {
  SimulationOptions o;
  o.dt = 0.002;
  o.interpolation = Interpolation::kLinear;
  o.bandwidth_hz = 33.3;
  o.damping_ratio = 0.7;
  o.feedforward = Feedforward::kGravity;
  o.ideal = true;
  o.armature = false;
  o.shutdown = false;
  o.implicit_velocity_loop = false;
  o.drag_coefficient = 0.45;
  o.ball_radius = 0.03;
  o.ball_mass = 0.05;
  o.floor_z = -0.8123456789;
  const nlohmann::ordered_json j = simulation_options_json(o);
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  const std::vector<std::string> want = {"dt", "interpolation", "bandwidth_hz", "damping_ratio", "feedforward",
                                         "ideal", "armature", "shutdown", "implicit_velocity_loop",
                                         "drag_coefficient", "ball_radius", "ball_mass", "floor_z"};
  EXPECT_EQ(keys, want);
  // Written and read back, every value is the one the run used.
  const nlohmann::json back = nlohmann::json::parse(j.dump());
  EXPECT_EQ(back["dt"].get<double>(), o.dt);
  EXPECT_EQ(interpolation_from_string(back["interpolation"].get<std::string>()), o.interpolation);
  EXPECT_EQ(back["bandwidth_hz"].get<double>(), o.bandwidth_hz);
  EXPECT_EQ(back["damping_ratio"].get<double>(), o.damping_ratio);
  EXPECT_EQ(feedforward_from_string(back["feedforward"].get<std::string>()), o.feedforward);
  EXPECT_EQ(back["ideal"].get<bool>(), o.ideal);
  EXPECT_EQ(back["armature"].get<bool>(), o.armature);
  EXPECT_EQ(back["shutdown"].get<bool>(), o.shutdown);
  EXPECT_EQ(back["implicit_velocity_loop"].get<bool>(), o.implicit_velocity_loop);
  EXPECT_EQ(back["drag_coefficient"].get<double>(), o.drag_coefficient);
  EXPECT_EQ(back["ball_radius"].get<double>(), o.ball_radius);
  EXPECT_EQ(back["ball_mass"].get<double>(), o.ball_mass);
  EXPECT_EQ(back["floor_z"].get<double>(), o.floor_z);
}

TEST(MonteCarloJson, TheResultThenThePerturbationsItDrewFrom) {
  MonteCarloResult r;
  r.landed = 3;
  r.cep50 = 0.0123;
  r.runs.resize(3);
  MonteCarloOptions m;
  m.seed = 42;
  m.release_jitter_s = 0.0031;
  m.tracking_noise_rad = 0.0017;
  m.gain_jitter = 0.2;
  m.mass_jitter = 0.07;
  const nlohmann::ordered_json j = monte_carlo_json(r, m);
  // Every field of the result's own JSON comes first, unchanged.
  const nlohmann::ordered_json result = nlohmann::ordered_json::parse(to_json(r));
  std::size_t i = 0;
  for (const auto& [k, v] : result.items()) {
    ASSERT_LT(i, j.size());
    EXPECT_EQ(std::next(j.begin(), static_cast<std::ptrdiff_t>(i)).key(), k);
    EXPECT_EQ(j.at(k), v) << k;
    ++i;
  }
  std::vector<std::string> tail;
  for (auto it = std::next(j.begin(), static_cast<std::ptrdiff_t>(result.size())); it != j.end(); ++it)
    tail.push_back(it.key());
  const std::vector<std::string> want = {"seed", "release_jitter_s", "tracking_noise_rad", "gain_jitter", "mass_jitter"};
  EXPECT_EQ(tail, want);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 42u);
  EXPECT_EQ(j["release_jitter_s"].get<double>(), m.release_jitter_s);
  EXPECT_EQ(j["tracking_noise_rad"].get<double>(), m.tracking_noise_rad);
  EXPECT_EQ(j["gain_jitter"].get<double>(), m.gain_jitter);
  EXPECT_EQ(j["mass_jitter"].get<double>(), m.mass_jitter);
}

}  // namespace
}  // namespace throwmap

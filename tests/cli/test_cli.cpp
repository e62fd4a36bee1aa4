// The real `throwmap` binary: exit codes (0 ok, 1 failed job, 2 usage error or bad input; the
// help text that documents 70 for internal errors), its outputs, bad input, atomic output files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_runner.hpp"

namespace throwmap::test {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("throwmap_cli_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void put(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

// Hidden temporaries (".name.tmp-...") left in `dir`.
int temporaries(const fs::path& dir) {
  int n = 0;
  for (const auto& e : fs::directory_iterator(dir)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
  return n;
}

#define EXPECT_EXIT_CODE(run, code) EXPECT_EQ((run).exit_code, (code)) << describe(run)

// ---- usage errors: exit 2, a message on stderr, nothing on stdout ----

TEST(CliUsage, HelpAndVersionSucceedAndDocumentTheExitCodes) {
  const CliRun help = run_cli({"--help"});
  EXPECT_EXIT_CODE(help, 0);
  EXPECT_NE(help.out.find("Exit codes"), std::string::npos) << help.out;
  for (const char* code : {"0 success", "1 the job ran but failed", "2 usage error", "70 internal error"})
    EXPECT_NE(help.out.find(code), std::string::npos) << code;
  const CliRun version = run_cli({"--version"});
  EXPECT_EXIT_CODE(version, 0);
  EXPECT_NE(version.out.find("throwmap "), std::string::npos);
  EXPECT_EXIT_CODE(run_cli({"plan", "--help"}), 0);
}

TEST(CliUsage, EveryParseErrorExitsTwo) {
  const std::vector<std::vector<std::string>> cases = {
      {},                                           // no subcommand
      {"frobnicate"},                               // unknown subcommand
      {"--threads", "999", "model", "info"},        // out of range
      {"--threads", "-1", "model", "info"},
      {"--threads", "two", "model", "info"},        // not a number
      {"--threads"},                                // missing value
      {"plan", "--model", "x.urdf"},                // a global option after the subcommand: a missing file
      {"--floating-base", "maybe", "model", "info"},
      {"simulate"},                                 // --plan is required
      {"srm", "slice"},                             // positional file and --min/--max required
      {"srm", "info"},
      {"model", "acm", "--samples", "0"},           // PositiveNumber
      {"plan", "--preset", "paper", "--srm-samples", "0"},
      {"plan", "--preset", "paper", "--srm-samples", "99999999999"},
      {"plan", "--no-such-flag"},
      {"model"},                                    // a group without its subcommand
  };
  for (const auto& args : cases) {
    const CliRun r = run_cli(args);
    std::string line;
    for (const auto& a : args) line += a + " ";
    EXPECT_EQ(r.exit_code, 2) << "throwmap " << line << "\n" << describe(r);
    EXPECT_FALSE(r.err.empty()) << line;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << line << r.err;
  }
}

TEST(CliUsage, GlobalOptionsWorkBeforeAndAfterTheSubcommand) {
  const CliRun after = run_cli({"collide", "--threads", "2", "--q", "{}"});
  EXPECT_EXIT_CODE(after, 0);
  const CliRun before = run_cli({"--threads", "2", "collide", "--q", "{}"});
  EXPECT_EXIT_CODE(before, 0);
  EXPECT_EQ(after.out, before.out);
  EXPECT_EXIT_CODE(run_cli({"model", "info", "--threads", "2"}), 0);
  // Still a usage error when the value is bad, wherever the flag stands.
  EXPECT_EXIT_CODE(run_cli({"model", "info", "--threads", "-1"}), 2);
}

TEST(CliUsage, MissingRequiredOptionNamesIt) {
  const CliRun r = run_cli({"simulate"});
  EXPECT_EXIT_CODE(r, 2);
  EXPECT_NE(r.err.find("--plan"), std::string::npos) << r.err;
}

// ---- bad input: exit 2 with the offending flag or field named ----

TEST(CliBadInput, PoseJsonThatIsNotAPose) {
  struct Case {
    std::string q, field;
  };
  const std::vector<Case> cases = {
      {"", "--q"},                       // empty
      {"{", "--q"},                      // truncated
      {"[1, 2]", ""},                    // not an object
      {"{\"RSP\": NaN}", "--q"},         // NaN is not JSON
      {"{\"RSP\": 1e400}", ""},          // overflows a double
      {"{\"RSP\": \"fast\"}", "RSP"},    // not a number
      {"{\"NOPE\": 0.1}", "NOPE"},       // no such joint
      {"{\"RSP\": 1e300}", "RSP"},       // beyond the joint's range
  };
  for (const auto& c : cases) {
    const CliRun r = run_cli({"collide", "--q", c.q});
    EXPECT_EQ(r.exit_code, 2) << "--q '" << c.q << "'\n" << describe(r);
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << r.err;
    if (!c.field.empty()) {
      EXPECT_NE(r.err.find(c.field), std::string::npos) << "--q '" << c.q << "': " << r.err;
    }
    EXPECT_TRUE(r.out.empty()) << r.out;
  }
}

TEST(CliBadInput, RequestFilesEmptyMalformedHugeOrMissing) {
  const fs::path d = scratch("bad_request");
  put(d / "empty.json", "");
  put(d / "malformed.json", "{\"target\": [3, 0,");
  put(d / "nan.json", "{\"target\": [NaN, 0, -1]}");
  put(d / "array.json", "[1, 2, 3]");
  put(d / "wrong_type.json", "{\"target\": \"far\"}");
  put(d / "unknown.json", "{\"tagret\": [3, 0, -1]}");
  // 16 MiB of nesting / junk: refused as JSON, not a crash or a stack overflow.
  put(d / "deep.json", std::string(1 << 20, '[') + std::string(1 << 20, ']'));
  put(d / "junk.bin", std::string(16 << 20, '\x01'));
  // The message names the flag for a file that is not JSON, the field for JSON that breaks a rule.
  for (const auto& [f, named] : std::vector<std::pair<std::string, std::string>>{
           {"empty.json", "--request"}, {"malformed.json", "--request"}, {"nan.json", "--request"},
           {"junk.bin", "--request"}, {"missing.json", "--request"}, {"array.json", "request"},
           {"deep.json", "request"}, {"wrong_type.json", "target"}, {"unknown.json", "tagret"}}) {
    const CliRun r = run_cli({"plan", "--request", (d / f).string(), "--srm-samples", "10"});
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << describe(r);
    EXPECT_NE(r.err.find(named + ":"), std::string::npos) << f << ": " << r.err.substr(0, 300);
  }
  // Malformed JSON on stdin too.
  CliOptions o;
  o.stdin_text = "{not json";
  EXPECT_EXIT_CODE(run_cli({"plan", "--request", "-"}, o), 2);
  fs::remove_all(d);
}

TEST(CliBadInput, NonFiniteAndOutOfRangeFlagValues) {
  for (const auto& args : std::vector<std::vector<std::string>>{
           {"simulate", "--plan", "-", "--dt", "nan"},
           {"simulate", "--plan", "-", "--dt", "inf"},
           {"simulate", "--plan", "-", "--dt", "1e999"},
           {"simulate", "--plan", "-", "--monte-carlo", "-3"},
           {"srm", "build", "--samples", "0"},
           {"srm", "build", "--samples", "1e30"},
           {"srm", "build", "--samples", "-5"},
           {"srm", "build", "--samples", "50000001"},
           {"srm", "build", "--samples", "10", "--inflation", "nan"},
           {"srm", "build", "--samples", "10", "--chain-tip", "noSuchLink"},
           {"srm", "slice", "x.srm", "--min", "nan", "--max", "1"},
           {"model", "check", "--mode", "wireframe"},
       }) {
    CliOptions o;
    o.stdin_text = "{}";
    const CliRun r = run_cli(args, o);
    std::string line;
    for (const auto& a : args) line += a + " ";
    EXPECT_EQ(r.exit_code, 2) << line << "\n" << describe(r);
  }
}

TEST(CliBadInput, CorruptMapFilesAreRefused) {
  const fs::path d = scratch("bad_srm");
  const CliRun built = run_cli({"srm", "build", "--samples", "300", "--seed", "4", "--out", (d / "m.srm").string()});
  ASSERT_EQ(built.exit_code, 0) << describe(built);
  const std::string bytes = slurp(d / "m.srm");
  put(d / "truncated.srm", bytes.substr(0, bytes.size() / 2));
  std::string flipped = bytes;
  flipped[flipped.size() - 20] = static_cast<char>(flipped[flipped.size() - 20] ^ 0x55);
  put(d / "flipped.srm", flipped);
  put(d / "empty.srm", "");
  put(d / "text.srm", "this is not a map\n");
  for (const char* f : {"truncated.srm", "flipped.srm", "empty.srm", "text.srm", "missing.srm"}) {
    const CliRun r = run_cli({"srm", "info", (d / f).string(), "--json"});
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << describe(r);
    EXPECT_NE(r.err.find(f), std::string::npos) << r.err;
  }
  fs::remove_all(d);
}

TEST(CliBadInput, BrokenModelsAndAcmFilesAreRefused) {
  const fs::path data = THROWMAP_TEST_DATA_DIR;
  for (const char* f : {"missing_mesh.urdf", "nan_origin.urdf", "not_xml.urdf", "unknown_joint_type.urdf", "absent.urdf"}) {
    const CliRun r = run_cli({"--model", (data / "bad" / f).string(), "model", "info"});
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << describe(r);
    EXPECT_FALSE(r.err.empty());
  }
  const fs::path d = scratch("bad_acm");
  put(d / "truncated.json", "{\"model\": \"hubo_khr4\", \"pairs\": [");
  put(d / "empty.json", "");
  put(d / "wrong.json", "{\"pairs\": 3}");
  for (const char* f : {"truncated.json", "empty.json", "wrong.json", "absent.json"}) {
    const CliRun r = run_cli({"collide", "--q", "{}", "--acm", (d / f).string()});
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << describe(r);
    EXPECT_NE(r.err.find("acm"), std::string::npos) << f << ": " << r.err;
  }
  fs::remove_all(d);
}

// ---- outputs ----

TEST(CliOutput, ModelInfoAndCollideAreJson) {
  const CliRun info = run_cli({"model", "info", "--json"});
  ASSERT_EQ(info.exit_code, 0) << describe(info);
  const json j = json::parse(info.out);
  EXPECT_FALSE(j.dump().find("RSP") == std::string::npos);
  const CliRun c = run_cli({"collide", "--q", "{\"RSP\": -0.5, \"REP\": -2.0}"});
  ASSERT_EQ(c.exit_code, 0) << describe(c);
  const json cj = json::parse(c.out);
  ASSERT_TRUE(cj.contains("free"));
  EXPECT_TRUE(cj["free"].is_boolean());
  EXPECT_TRUE(cj["contacts"].is_array());
}

TEST(CliOutput, SrmBuildInfoExportAndSliceAgree) {
  const fs::path d = scratch("srm_roundtrip");
  const CliRun b = run_cli({"--threads", "2", "srm", "build", "--samples", "2000", "--seed", "7", "--out",
                            (d / "m.srm").string(), "--json"});
  ASSERT_EQ(b.exit_code, 0) << describe(b);
  const json summary = json::parse(b.out);
  const CliRun i = run_cli({"srm", "info", (d / "m.srm").string(), "--json"});
  ASSERT_EQ(i.exit_code, 0) << describe(i);
  EXPECT_EQ(json::parse(i.out), summary);
  const CliRun csv = run_cli({"srm", "export", (d / "m.srm").string(), "--format", "csv", "--out", (d / "m.csv").string()});
  ASSERT_EQ(csv.exit_code, 0) << describe(csv);
  const std::string text = slurp(d / "m.csv");
  const long lines = std::count(text.begin(), text.end(), '\n');
  EXPECT_EQ(summary["counts"]["tried"], 2000);
  EXPECT_EQ(lines, summary["counts"]["kept"].get<long>() + 1) << "one header line and one line per point";
  const CliRun ply = run_cli({"srm", "export", (d / "m.srm").string(), "--format", "ply", "--out", (d / "m.ply").string()});
  ASSERT_EQ(ply.exit_code, 0) << describe(ply);
  EXPECT_EQ(slurp(d / "m.ply").rfind("ply\n", 0), 0u);
  EXPECT_EQ(temporaries(d), 0);
  fs::remove_all(d);
}

TEST(CliOutput, SrmReachBoundsTheLineAndRefusesBadFlags) {
  const fs::path d = scratch("srm_reach");
  const std::string m = (d / "m.srm").string(), probe = (d / "p.srm").string();
  ASSERT_EQ(run_cli({"--threads", "2", "srm", "build", "--samples", "20000", "--seed", "1", "--out", m}).exit_code, 0);
  ASSERT_EQ(run_cli({"--threads", "2", "srm", "build", "--samples", "5000", "--seed", "2", "--out", probe}).exit_code, 0);
  // The paper's 3 m needs 4.85 m/s; 1 m ahead needs about 2 m/s.
  const CliRun far = run_cli({"srm", "reach", m, "--target", "3,0,-1.045953", "--style", "underhand", "--probe", probe,
                              "--json"});
  ASSERT_EQ(far.exit_code, 0) << describe(far);
  const json f = json::parse(far.out);
  EXPECT_GT(f["pointwise_speed"].get<double>(), f["line_speed"].get<double>());
  EXPECT_NEAR(f["line_length"].get<double>(), 0.1 * f["line_speed"].get<double>(), 0.02);
  EXPECT_FALSE(f["target_reached"].get<bool>());
  EXPECT_TRUE(f["target_speed"].is_null());
  EXPECT_GT(f["probe_covered"].get<double>(), 0.9);
  const CliRun near = run_cli({"srm", "reach", m, "--target", "1,0,-1.045953", "--json"});
  ASSERT_EQ(near.exit_code, 0) << describe(near);
  EXPECT_TRUE(json::parse(near.out)["target_reached"].get<bool>());
  // The capability LP is linear in the speed limits: at half of them every sample's
  // capability halves, and a line must then be slower.
  const CliRun half = run_cli({"srm", "reach", m, "--target", "3,0,-1.045953", "--speed-share", "0.5", "--json"});
  ASSERT_EQ(half.exit_code, 0) << describe(half);
  const json h = json::parse(half.out);
  EXPECT_DOUBLE_EQ(h["speed_share"].get<double>(), 0.5);
  EXPECT_NEAR(h["pointwise_speed"].get<double>(), 0.5 * f["pointwise_speed"].get<double>(),
              1e-4 * f["pointwise_speed"].get<double>());
  EXPECT_LT(h["line_speed"].get<double>(), f["line_speed"].get<double>());
  const CliRun text = run_cli({"srm", "reach", m});
  ASSERT_EQ(text.exit_code, 0) << describe(text);
  EXPECT_NE(text.out.find("line:"), std::string::npos) << text.out;
  for (const std::vector<std::string>& args : std::vector<std::vector<std::string>>{
           {"srm", "reach", m, "--pitch", "95"},
           {"srm", "reach", m, "--cover", "1.5"},
           {"srm", "reach", m, "--cell", "0"},
           {"srm", "reach", m, "--cell", "1e-5"},
           {"srm", "reach", m, "--cell", "nan"},
           {"srm", "reach", m, "--yaw", ""},
           {"srm", "reach", m, "--line-time", "-1"},
           {"srm", "reach", m, "--style", "lob"},
           {"srm", "reach", m, "--target", "1,2"},
           {"srm", "reach", m, "--speed-share", "0"},
           {"srm", "reach", m, "--speed-share", "1.5"},
           {"srm", "reach", m, "--speed-share", "nan"},
           {"srm", "reach", m, "--probe", (d / "missing.srm").string()},
           {"srm", "reach", (d / "missing.srm").string()}}) {
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << args.back() << "\n" << describe(r);
  }
  fs::remove_all(d);
}

// One real plan and simulation for the tests below (a 100,000-sample map, cached).
class CliPlan : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = scratch("plan");
    const CliRun r = run_cli({"--threads", "2", "plan", "--preset", "paper", "--srm-cache", (dir_ / "cache").string(),
                              "--out", (dir_ / "plan.json").string(), "--csv", (dir_ / "plan.csv").string()});
    plan_run_ = new CliRun(r);
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_);
    delete plan_run_;
  }
  static fs::path dir_;
  static CliRun* plan_run_;
};
fs::path CliPlan::dir_;
CliRun* CliPlan::plan_run_ = nullptr;

TEST_F(CliPlan, ThePaperPresetPlansAndSimulatesWithExitZero) {
  ASSERT_EQ(plan_run_->exit_code, 0) << describe(*plan_run_);
  const json plan = json::parse(slurp(dir_ / "plan.json"));
  EXPECT_EQ(plan["status"], "ok");
  const std::string csv = slurp(dir_ / "plan.csv");
  EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 10);
  const CliRun sim = run_cli({"simulate", "--plan", (dir_ / "plan.json").string(), "--out", (dir_ / "sim.json").string(),
                              "--csv", (dir_ / "sim.csv").string()});
  ASSERT_EQ(sim.exit_code, 0) << describe(sim);
  const json s = json::parse(slurp(dir_ / "sim.json"));
  EXPECT_EQ(s["status"], "landed");
  EXPECT_NE(sim.err.find("landed at"), std::string::npos) << sim.err;
  EXPECT_EQ(temporaries(dir_), 0);
}

TEST_F(CliPlan, APlanThatFindsNothingExitsOneAndStillWritesItsOutput) {
  // Two candidate draws from a 30-sample map: no line survives.
  const fs::path d = dir_ / "no_candidate";
  fs::create_directories(d);
  put(d / "req.json", "{\"max_candidates\": 2}");
  const CliRun r = run_cli({"plan", "--preset", "paper", "--request", (d / "req.json").string(), "--srm-samples", "30",
                            "--out", (d / "plan.json").string()});
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_NE(r.err.find("job failed"), std::string::npos) << r.err;
  const json plan = json::parse(slurp(d / "plan.json"));
  EXPECT_NE(plan["status"], "ok");
}

TEST_F(CliPlan, ASimulationWhoseBallDoesNotLandExitsOne) {
  ASSERT_EQ(plan_run_->exit_code, 0) << describe(*plan_run_);
  // Stopped 0.05 s in: the ball is still in the hand.
  const CliRun r = run_cli({"simulate", "--plan", (dir_ / "plan.json").string(), "--time-cap", "0.05"});
  EXPECT_EXIT_CODE(r, 1);
  EXPECT_EQ(json::parse(r.out)["status"], "time_cap");
  EXPECT_NE(r.err.find("job failed"), std::string::npos) << r.err;
}

TEST_F(CliPlan, SimulateRejectsPlansThatAreNotPlans) {
  const fs::path d = dir_ / "bad_plans";
  fs::create_directories(d);
  json plan = json::parse(slurp(dir_ / "plan.json"));
  plan["request"]["target"] = {"NaN", 0, 0};
  put(d / "bad_target.json", plan.dump());
  put(d / "empty.json", "");
  put(d / "null.json", "null");
  put(d / "truncated.json", slurp(dir_ / "plan.json").substr(0, 500));
  for (const char* f : {"bad_target.json", "empty.json", "null.json", "truncated.json"}) {
    const CliRun r = run_cli({"simulate", "--plan", (d / f).string()});
    EXPECT_EQ(r.exit_code, 2) << f << "\n" << describe(r);
  }
}

// ---- a third-party humanoid as its vendor ships it (issue 13) ----

// tests/data/vendor_humanoid: nothing beside its URDF but its meshes (no actuators.json,
// acm.json or poses.json), a floating base, no Torso, hands without collision geometry.
class CliVendorRobot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { dir_ = scratch("vendor"); }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static std::string urdf() { return (fs::path(THROWMAP_TEST_DATA_DIR) / "vendor_humanoid" / "vendor_humanoid.urdf").string(); }
  static std::string cache() { return (dir_ / "cache").string(); }
  static fs::path dir_;
};
fs::path CliVendorRobot::dir_;

TEST_F(CliVendorRobot, TheProfileIsDerivedAndWrittenOut) {
  const CliRun r = run_cli({"--model", urdf(), "--acm-cache", cache(), "--threads", "2", "model", "profile", "--out",
                            (dir_ / "profile.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const json p = json::parse(slurp(dir_ / "profile.json"));
  EXPECT_EQ(p["chains"][0]["base"], "chest");
  EXPECT_EQ(p["chains"][0]["tip"], "r_hand");
  EXPECT_NEAR(p["floor_z"].get<double>(), -0.80, 1e-6);
  EXPECT_EQ(p["actuators"]["joints"]["r_elbow_joint"]["max_torque_Nm"], 80.0);
  // The floating base is said once; the ACM was sampled (and cached) on first use.
  const std::string note = "floating joint 'floating_base_joint'";
  ASSERT_NE(r.err.find(note), std::string::npos) << r.err;
  EXPECT_EQ(r.err.find(note, r.err.find(note) + 1), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("sampled"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::is_empty(dir_ / "cache" / "acm"));
  // Refusing the floating base is a usage error naming the joint.
  const CliRun refuse = run_cli({"--model", urdf(), "--floating-base", "refuse", "model", "info"});
  EXPECT_EXIT_CODE(refuse, 2);
  EXPECT_NE(refuse.err.find("floating_base_joint"), std::string::npos) << refuse.err;
  // The written profile is read back with --robot.
  const CliRun again = run_cli({"--model", urdf(), "--robot", (dir_ / "profile.json").string(), "--acm-cache", cache(),
                                "model", "profile"});
  ASSERT_EQ(again.exit_code, 0) << describe(again);
  EXPECT_EQ(json::parse(again.out)["floor_z"], p["floor_z"]);
  put(dir_ / "bad_profile.json", "{\"floor_z\": \"low\"}");
  const CliRun bad = run_cli({"--model", urdf(), "--robot", (dir_ / "bad_profile.json").string(), "model", "profile"});
  EXPECT_EXIT_CODE(bad, 2);
  EXPECT_NE(bad.err.find("floor_z"), std::string::npos) << bad.err;
}

TEST_F(CliVendorRobot, TheIssueCommandPlansWithAStatusNotACrash) {
  // The acceptance command as written (a 100 ms search clock: its result depends on the
  // machine): a plan with a status, exit 0 (ok) or 1 (nothing executable found).
  const CliRun r = run_cli({"--model", urdf(), "plan", "--chain-tip", "r_hand", "--request", R"({"target": [2.0, 0.0]})",
                            "--acm-cache", cache(), "--threads", "2", "--out", (dir_ / "issue_plan.json").string()});
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << describe(r);
  const json plan = json::parse(slurp(dir_ / "issue_plan.json"));
  EXPECT_TRUE(plan["status"] == "ok" || plan["status"] == "no_candidate") << plan["status"];
  // [x, y] is on the robot's floor, the ball's centre one radius up.
  EXPECT_NEAR(plan["request"]["target"][2].get<double>(), -0.80 + 0.0285, 1e-9);
}

TEST_F(CliVendorRobot, AShortThrowPlansAndSimulatesLandingOnItsOwnFloor) {
  // No clock: the same plan on every machine.
  const CliRun r = run_cli({"--model", urdf(), "--acm-cache", cache(), "--threads", "2", "plan", "--chain-tip", "r_hand",
                            "--request", R"({"target": [2.0, 0.0], "budget_ms": 0})", "--out",
                            (dir_ / "plan.json").string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  const json plan = json::parse(slurp(dir_ / "plan.json"));
  ASSERT_EQ(plan["status"], "ok");
  EXPECT_TRUE(plan["feasible"].get<bool>()) << plan["why"];
  const CliRun sim = run_cli({"--model", urdf(), "--acm-cache", cache(), "simulate", "--plan", (dir_ / "plan.json").string(),
                              "--out", (dir_ / "sim.json").string()});
  ASSERT_EQ(sim.exit_code, 0) << describe(sim);
  const json s = json::parse(slurp(dir_ / "sim.json"));
  EXPECT_EQ(s["status"], "landed");
  // Measured on the robot's own floor (z = -0.80), not the Hubo's (-1.074453): the ball's
  // centre touches down one radius above it, and the target is on that plane too.
  EXPECT_NEAR(s["options"]["floor_z"].get<double>(), -0.80, 1e-6);
  EXPECT_NEAR(s["landing"]["p"][2].get<double>(), -0.80 + 0.0285, 2e-3);
  EXPECT_TRUE(s["landing"]["error"].is_number()) << s["landing"].dump();
  // The default servo is a pure PD (the Hubo's); its gains come from each joint's least
  // inertia over the throw, which for this arm's shoulder yaw (a thin upper arm, a heavy
  // bent forearm) is far below the inertia it moves, so it lags. With the inverse-dynamics
  // feedforward the same plan lands within 10 cm.
  const CliRun ff = run_cli({"--model", urdf(), "--acm-cache", cache(), "simulate", "--plan", (dir_ / "plan.json").string(),
                             "--feedforward", "inverse_dynamics", "--out", (dir_ / "sim_ff.json").string()});
  ASSERT_EQ(ff.exit_code, 0) << describe(ff);
  const json f = json::parse(slurp(dir_ / "sim_ff.json"));
  EXPECT_EQ(f["status"], "landed");
  EXPECT_NEAR(f["landing"]["p"][2].get<double>(), -0.80 + 0.0285, 2e-3);
  EXPECT_LT(f["landing"]["error"].get<double>(), 0.10) << f["landing"].dump();
}

TEST_F(CliVendorRobot, PlanFlagsNameTheirChainAndBadOnesExitTwo) {
  const std::string req = R"({"target": [1.5, 0.5], "budget_ms": 0})";
  // The left arm with the waist turned: the initial pose holds the static value.
  const CliRun left = run_cli({"--model", urdf(), "--acm-cache", cache(), "plan", "--chain-tip", "l_hand", "--static",
                               R"({"waist_yaw_joint": 0.2})", "--request", req, "--out", (dir_ / "left.json").string()});
  ASSERT_TRUE(left.exit_code == 0 || left.exit_code == 1) << describe(left);
  const json plan = json::parse(slurp(dir_ / "left.json"));
  EXPECT_EQ(plan["grasp_link"], "l_hand");
  EXPECT_EQ(plan["request"]["q_initial"]["waist_yaw_joint"], 0.2);
  struct Case {
    std::vector<std::string> args;
    std::string flag;
  };
  const std::vector<Case> bad = {
      {{"--request", req, "--chain-tip", "no_such_link"}, "--chain-tip"},
      {{"--request", req, "--chain-tip", "l_hand", "--static", R"({"l_elbow_joint": 0.1})"}, "--static"},
      {{"--request", req, "--chain-tip", "l_hand", "--static", "[1]"}, "--static"},
      {{"--request", req, "--srm", (dir_ / "missing.srm").string()}, "--srm"},
      {{"--request", R"({"target": [1.5]})"}, "target"},
      {{"--request", R"({"target": [1.5, 0.5], "budget_ms": 0)"}, "--request"},  // not valid JSON
  };
  for (const Case& c : bad) {
    std::vector<std::string> args = {"--model", urdf(), "--acm-cache", cache(), "plan"};
    args.insert(args.end(), c.args.begin(), c.args.end());
    const CliRun r = run_cli(args);
    EXPECT_EXIT_CODE(r, 2);
    EXPECT_NE(r.err.find(c.flag), std::string::npos) << c.flag << "\n" << r.err;
  }
}

TEST_F(CliVendorRobot, AMapWhoseProxiesAlwaysCollideIsEmptyAndSaysWhy) {
  // With the URDF's own proxies (one hull per mesh), the sampled ACM allows the
  // shoulder-roll link inside the chest's hull (it is there in every sample); with that
  // pair checked again nothing is kept, and the warning and the JSON name the pair.
  const fs::path acm = dir_ / "acm_checked.json";
  const CliRun sampled =
      run_cli({"--model", urdf(), "--proxies", "published", "model", "acm", "--samples", "2000", "--threads", "2"});
  ASSERT_EQ(sampled.exit_code, 0) << describe(sampled);
  json a = json::parse(sampled.out);
  json kept = json::array();
  for (const json& pair : a["pairs"])
    if (!(pair["a"] == "chest" && pair["b"] == "r_shoulder_roll_link")) kept.push_back(pair);
  ASSERT_LT(kept.size(), a["pairs"].size()) << "the sampled ACM does not allow chest-r_shoulder_roll_link";
  a["pairs"] = kept;
  put(acm, a.dump());
  const CliRun r = run_cli({"--model", urdf(), "--proxies", "published", "--acm-cache", cache(), "srm", "build",
                            "--chain-tip", "r_hand", "--acm", acm.string(), "--samples", "200", "--out",
                            (dir_ / "empty.srm").string(), "--json"});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  EXPECT_NE(r.err.find("chest-r_shoulder_roll_link (100%)"), std::string::npos) << r.err;
  const json j = json::parse(r.out);
  ASSERT_TRUE(j["warnings"].is_array());
  ASSERT_EQ(j["warnings"].size(), 2u) << j["warnings"];
  EXPECT_NE(j["warnings"][0].get<std::string>().find("empty"), std::string::npos) << j["warnings"];
  EXPECT_NE(j["warnings"][1].get<std::string>().find("chest-r_shoulder_roll_link"), std::string::npos) << j["warnings"];
}

TEST_F(CliVendorRobot, DecomposedProxiesDoNotSwallowTheShoulder) {
  // The default for a robot without a shipped ACM: the chest's convex parts leave the
  // shoulder free, so the sampled ACM checks the pair the single hull made always-colliding.
  const CliRun sampled = run_cli({"--model", urdf(), "model", "acm", "--samples", "2000", "--threads", "2"});
  ASSERT_EQ(sampled.exit_code, 0) << describe(sampled);
  for (const json& pair : json::parse(sampled.out)["pairs"])
    EXPECT_FALSE(pair["a"] == "chest" && pair["b"] == "r_shoulder_roll_link") << pair;
  const CliRun bad = run_cli({"--model", urdf(), "--proxies", "hulls", "model", "info"});
  EXPECT_EXIT_CODE(bad, 2);
  EXPECT_NE(bad.err.find("--proxies"), std::string::npos) << bad.err;
}

// ---- atomic output files ----

TEST(CliAtomicWrite, AFailedWriteLeavesTheOldFileWholeAndNoTemporary) {
  const fs::path d = scratch("atomic_efbig");
  const fs::path out = d / "m.srm";
  ASSERT_EQ(run_cli({"srm", "build", "--samples", "200", "--seed", "1", "--out", out.string()}).exit_code, 0);
  const std::string old = slurp(out);
  // A 4 KiB file-size limit: the new, larger map cannot be written (EFBIG, as on a full disk).
  CliOptions o;
  o.file_size_limit = 4096;
  const CliRun r = run_cli({"srm", "build", "--samples", "5000", "--seed", "2", "--out", out.string()}, o);
  EXPECT_EXIT_CODE(r, 2);
  EXPECT_NE(r.err.find("m.srm"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(out), old) << "the old map must survive a failed write";
  EXPECT_EQ(temporaries(d), 0);
  EXPECT_EQ(run_cli({"srm", "info", out.string()}).exit_code, 0);
  fs::remove_all(d);
}

TEST(CliAtomicWrite, KilledMidWriteTheOldFileIsStillWhole) {
  const fs::path d = scratch("atomic_killed");
  const fs::path out = d / "acm.json";
  const CliRun first = run_cli({"model", "acm", "--samples", "50", "--seed", "1", "--out", out.string()});
  ASSERT_EQ(first.exit_code, 0) << describe(first);
  const std::string old = slurp(out);
  ASSERT_GT(old.size(), 2000u);
  // SIGXFSZ not ignored: the process dies in the middle of writing its output.
  CliOptions o;
  o.file_size_limit = 1000;
  o.ignore_sigxfsz = false;
  const CliRun r = run_cli({"model", "acm", "--samples", "60", "--seed", "2", "--out", out.string()}, o);
  EXPECT_EQ(r.signal, SIGXFSZ) << describe(r);
  EXPECT_EQ(slurp(out), old) << "a killed writer must not leave a torn file";
  EXPECT_TRUE(json::accept(slurp(out)));
  fs::remove_all(d);
}

TEST(CliAtomicWrite, UnwritableDestinationsExitTwoAndNameTheFlag) {
  const fs::path d = scratch("atomic_unwritable");
  put(d / "file", "x");
  for (const auto& [flag, path] : std::vector<std::pair<std::string, fs::path>>{
           {"--out", d / "missing" / "plan.json"}, {"--out", d / "file" / "plan.json"}, {"--out", d}}) {
    const CliRun r = run_cli({"collide", "--q", "{}"});  // stdout case works
    ASSERT_EQ(r.exit_code, 0);
    const CliRun w = run_cli({"model", "acm", "--samples", "5", flag, path.string()});
    EXPECT_EQ(w.exit_code, 2) << path << "\n" << describe(w);
    EXPECT_NE(w.err.find(flag), std::string::npos) << w.err;
  }
  // A read-only directory: refused for ordinary users; root may write, and then completely.
  const fs::path ro = d / "ro";
  fs::create_directories(ro);
  put(ro / "acm.json", "old");
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  const CliRun w = run_cli({"model", "acm", "--samples", "5", "--out", (ro / "acm.json").string()});
  fs::permissions(ro, fs::perms::owner_all);
  if (::geteuid() != 0) {
    EXPECT_EQ(w.exit_code, 2) << describe(w);
    EXPECT_EQ(slurp(ro / "acm.json"), "old");
  } else {
    EXPECT_EQ(w.exit_code, 0) << describe(w);
    EXPECT_TRUE(json::accept(slurp(ro / "acm.json")));
  }
  EXPECT_EQ(temporaries(ro), 0);
  // Streams are written in place.
  EXPECT_EQ(run_cli({"collide", "--q", "{}", "--mode", "proxy"}).exit_code, 0);
  const CliRun dev = run_cli({"model", "acm", "--samples", "5", "--out", "/dev/stdout"});
  EXPECT_EQ(dev.exit_code, 0) << describe(dev);
  EXPECT_TRUE(json::accept(dev.out));
  fs::remove_all(d);
}

// `throwmap serve` keeps the CLI's exit codes: a usage error or an unusable --data-dir /
// --port-file is 2 (the user's to fix), never 1 (reserved for a failed job).
TEST(CliServe, BadFlagsAndPathsExitTwo) {
  const fs::path d = scratch("serve_paths");
  put(d / "file", "x");
  CliRun r = run_cli({"serve", "--bogus"});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  r = run_cli({"serve", "--port", "0", "--data-dir", (d / "file" / "data").string()});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("--data-dir"), std::string::npos) << r.err;
  r = run_cli({"serve", "--port", "0", "--data-dir", (d / "data").string(), "--port-file",
               (d / "missing" / "port").string()});
  EXPECT_EQ(r.exit_code, 2) << describe(r);
  EXPECT_NE(r.err.find("--port-file"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace throwmap::test

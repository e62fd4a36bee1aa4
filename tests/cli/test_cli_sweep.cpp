// `throwmap sweep` through the real binary: a small map of targets run whole and as two
// shards merged (the same table byte for byte), merges refused without touching --out, bad
// input (exit 2, nothing written), and the Slurm scripts of `sweep submit --dry-run`.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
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

fs::path sweep_scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("throwmap_cli_sweep_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

#define EXPECT_EXIT_CODE(run, code) EXPECT_EQ((run).exit_code, (code)) << describe(run)

// Four targets 1.4-1.6 m ahead (within reach), a 20,000-sample map and 60 candidates a
// target, so that the whole file runs in seconds.
std::vector<std::string> small_sweep(const fs::path& d, const std::string& out) {
  return {"sweep", "--x", "1.4:1.6:2", "--y", "-0.2:0:2", "--request", (d / "req.json").string(), "--srm-samples", "20000",
          "--srm-cache", (d / "cache").string(), "--monte-carlo", "2", "--out", (d / out).string()};
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& more) {
  a.insert(a.end(), more.begin(), more.end());
  return a;
}

json summary_without_timing(const fs::path& dir) {
  json s = json::parse(slurp(dir / "summary.json"));
  s.erase("timing");
  return s;
}

class CliSweep : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = sweep_scratch("run");
    std::ofstream(dir_ / "req.json") << "{\"max_candidates\": 60}";
    whole_ = new CliRun(run_cli(with({"--threads", "2"}, small_sweep(dir_, "whole"))));
  }
  static void TearDownTestSuite() {
    fs::remove_all(dir_);
    delete whole_;
  }
  static fs::path dir_;
  static CliRun* whole_;
};
fs::path CliSweep::dir_;
CliRun* CliSweep::whole_ = nullptr;

TEST_F(CliSweep, WritesTheTableTheSummaryAndTheHeatMap) {
  ASSERT_EQ(whole_->exit_code, 0) << describe(*whole_);
  const fs::path w = dir_ / "whole";
  const std::string csv = slurp(w / "results.csv");
  EXPECT_EQ(csv.rfind("index,ix,iy,x,y,z,status,", 0), 0u) << csv.substr(0, 200);
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 5);
  const std::string jsonl = slurp(w / "results.jsonl");
  ASSERT_EQ(std::count(jsonl.begin(), jsonl.end(), '\n'), 4);
  const json first = json::parse(jsonl.substr(0, jsonl.find('\n')));
  EXPECT_EQ(first["index"], 0);
  EXPECT_EQ(first["x"], 1.4);
  EXPECT_EQ(first["y"], -0.2);
  const json s = json::parse(slurp(w / "summary.json"));
  EXPECT_EQ(s["targets"], 4);
  EXPECT_EQ(s["rows"], 4);
  EXPECT_TRUE(s["shard"].is_null());
  EXPECT_EQ(s["definition"]["grid"]["x"]["n"], 2);
  EXPECT_EQ(s["definition"]["request"]["budget_ms"], 0.0);
  EXPECT_EQ(s["definition"]["request"]["max_candidates"], 60);
  EXPECT_EQ(s["definition"]["monte_carlo"]["runs"], 2);
  EXPECT_GT(s["timing"]["targets_per_s"].get<double>(), 0.0);
  EXPECT_NE(whole_->err.find("targets/s"), std::string::npos) << whole_->err;
  if (fs::exists("/usr/bin/gnuplot")) {
    EXPECT_EQ(slurp(w / "heatmap.png").substr(1, 3), "PNG");
  }
  for (const auto& e : fs::directory_iterator(w)) EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos);
}

TEST_F(CliSweep, TwoShardsMergedAreTheWholeTableByteForByte) {
  ASSERT_EQ(whole_->exit_code, 0) << describe(*whole_);
  const CliRun s0 = run_cli(with({"--threads", "1"}, with(small_sweep(dir_, "s0"), {"--shard", "0/2", "--no-heatmap"})));
  ASSERT_EQ(s0.exit_code, 0) << describe(s0);
  const CliRun s1 = run_cli(with({"--threads", "2"}, with(small_sweep(dir_, "s1"), {"--shard", "1/2", "--no-heatmap"})));
  ASSERT_EQ(s1.exit_code, 0) << describe(s1);
  EXPECT_EQ(json::parse(slurp(dir_ / "s1" / "summary.json"))["rows"], 2);
  const CliRun m = run_cli({"sweep", "merge", (dir_ / "s1").string(), (dir_ / "s0").string(), "--out", (dir_ / "merged").string()});
  ASSERT_EQ(m.exit_code, 0) << describe(m);
  for (const char* f : {"results.csv", "results.jsonl"})
    EXPECT_EQ(slurp(dir_ / "merged" / f), slurp(dir_ / "whole" / f)) << f;
  EXPECT_EQ(summary_without_timing(dir_ / "merged"), summary_without_timing(dir_ / "whole"));

  // Refused merges leave --out as it was: shards of another seed, a shard twice, one missing.
  const CliRun other = run_cli(with(small_sweep(dir_, "s1-seed2"), {"--shard", "1/2", "--seed", "2", "--no-heatmap"}));
  ASSERT_EQ(other.exit_code, 0) << describe(other);
  const fs::path keep = dir_ / "keep";
  fs::create_directories(keep);
  std::ofstream(keep / "results.csv") << "old\n";
  const std::vector<std::pair<std::vector<std::string>, std::string>> refused = {
      {{(dir_ / "s0").string(), (dir_ / "s1-seed2").string()}, "differs at 'seed'"},
      {{(dir_ / "s0").string(), (dir_ / "s0").string()}, "given twice"},
      {{(dir_ / "s0").string()}, "shard 1/2 is missing"},
      {{(dir_ / "s0").string(), (dir_ / "whole").string()}, "not a shard"},
      {{(dir_ / "s0").string(), (dir_ / "nowhere").string()}, "not a directory"},
  };
  for (const auto& [dirs, says] : refused) {
    const CliRun r = run_cli(with(with({"sweep", "merge"}, dirs), {"--out", keep.string()}));
    EXPECT_EXIT_CODE(r, 2);
    EXPECT_NE(r.err.find(says), std::string::npos) << r.err;
    EXPECT_EQ(slurp(keep / "results.csv"), "old\n");
    EXPECT_FALSE(fs::exists(keep / "summary.json"));
  }
}

TEST(CliSweepInput, BadInputExitsTwoAndWritesNothing) {
  const fs::path d = sweep_scratch("bad");
  std::ofstream(d / "empty.csv") << "x,y\n";
  std::ofstream(d / "bad.json") << "{\"budget_ms\": -1}";
  const std::string out = (d / "out").string();
  const std::vector<std::pair<std::vector<std::string>, std::string>> cases = {
      {{"sweep", "--out", out}, "--x"},
      {{"sweep", "--x", "1:2:0", "--y", "0:0:1", "--out", out}, "empty grid"},
      {{"sweep", "--x", "1:2:2", "--y", "0:1:0", "--out", out}, "--y"},
      {{"sweep", "--x", "1:2:2", "--out", out}, "--y"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1", "--shard", "2/2", "--out", out}, "0 <= I < N"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1", "--shard", "0/0", "--out", out}, "--shard"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1", "--targets", (d / "empty.csv").string(), "--out", out}, "not both"},
      {{"sweep", "--targets", (d / "empty.csv").string(), "--out", out}, "empty"},
      {{"sweep", "--targets", (d / "missing.csv").string(), "--out", out}, "cannot open"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1", "--request", (d / "bad.json").string(), "--out", out}, "budget_ms"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1", "--monte-carlo", "-1", "--out", out}, "--monte-carlo"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1", "--map-column", "colour", "--out", out}, "--map-column"},
      {{"sweep", "--x", "1:2:2", "--y", "0:0:1"}, "--out"},
      {{"sweep", "merge", "--out", out}, ""},
      {{"sweep", "submit", "--slurm", "--shards", "0", "--x", "1:2:2", "--y", "0:0:1", "--out", out}, "--shards"},
      {{"sweep", "submit", "--slurm", "--shards", "3", "--x", "1:2:2", "--y", "0:0:1", "--out", out, "--dry-run"}, "more shards"},
      {{"sweep", "submit", "--shards", "2", "--x", "1:2:2", "--y", "0:0:1", "--out", out, "--dry-run"}, "--slurm"},
      {{"sweep", "submit", "--slurm", "--shards", "2", "--time", "1 h", "--x", "1:2:2", "--y", "0:0:1", "--out", out, "--dry-run"}, "--time"},
  };
  for (const auto& [args, says] : cases) {
    std::string line;
    for (const auto& a : args) line += a + " ";
    const CliRun r = run_cli(args);
    EXPECT_EQ(r.exit_code, 2) << line << "\n" << describe(r);
    EXPECT_NE(r.err.find(says), std::string::npos) << line << "\n" << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << line << r.err;
    EXPECT_FALSE(fs::exists(out)) << line;
  }
  fs::remove_all(d);
}

TEST(CliSweepInput, SubmitDryRunPrintsAnArrayAndADependentMerge) {
  const fs::path d = sweep_scratch("slurm");
  const fs::path out = d / "map";
  const CliRun r = run_cli({"sweep", "submit", "--slurm", "--shards", "3", "--partition", "debug", "--cpus-per-task", "4",
                            "--time", "00:20:00", "--dry-run", "--x", "1.5:4:6", "--y", "-1:1:5", "--monte-carlo", "10",
                            "--out", out.string()});
  ASSERT_EQ(r.exit_code, 0) << describe(r);
  for (const std::string& want :
       {std::string("#SBATCH --array=0-2\n"), std::string("#SBATCH --partition=debug\n"), std::string("#SBATCH --cpus-per-task=4\n"),
        std::string("#SBATCH --time=00:20:00\n"), std::string("--shard \"${SLURM_ARRAY_TASK_ID}/3\""),
        std::string("--threads \"${SLURM_CPUS_PER_TASK:-4}\""), std::string("--monte-carlo '10'"),
        std::string("--dependency=afterok:\"$array\""), std::string(" sweep merge '" + (out / "shard-0").string() + "' '" +
                                                                    (out / "shard-1").string() + "' '" +
                                                                    (out / "shard-2").string() + "' --out '" + out.string() + "'"),
        std::string("--srm-cache '" + (out / "srm-cache").string() + "'")})
    EXPECT_NE(r.out.find(want), std::string::npos) << want << "\n" << r.out;
  EXPECT_FALSE(fs::exists(out)) << "--dry-run wrote " << out;
  fs::remove_all(d);
}

}  // namespace
}  // namespace throwmap::test

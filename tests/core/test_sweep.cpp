// Sweeps (throwability maps): grid, list and shard parsing, the CSV/JSONL table, the
// summary files read back and checked, merges refused for mismatched shards, and on the
// Hubo the rows independent of the thread count and of the sharding.
#include "throwmap/sweep.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>

#include "test_support.hpp"
#include "throwmap/error.hpp"

namespace throwmap {
namespace {

namespace fs = std::filesystem;
using ojson = nlohmann::ordered_json;

TEST(Sweep, AxisIsEvenlySpacedWithExactEnds) {
  const SweepAxis a = parse_sweep_axis("1.5:4:6", "--x");
  ASSERT_EQ(a.n, 6);
  EXPECT_EQ(a.value(0), 1.5);
  EXPECT_EQ(a.value(5), 4.0);
  EXPECT_DOUBLE_EQ(a.value(1), 2.0);
  EXPECT_DOUBLE_EQ(a.value(3), 3.0);
  const SweepAxis one = parse_sweep_axis("0:0:1", "--y");
  EXPECT_EQ(one.n, 1);
  EXPECT_EQ(one.value(0), 0.0);
  EXPECT_EQ(parse_sweep_axis("-1:1:5", "--y").value(2), 0.0);
}

TEST(Sweep, BadAxesNameTheFlag) {
  for (const char* bad : {"1:2", "1:2:0", "1:2:-3", "2:1:3", "nan:1:2", "1:inf:2", "1:2:x", "1:2:1", "", "1:2:3:4", "a:b:c"}) {
    try {
      parse_sweep_axis(bad, "--x");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "--x") << bad;
    }
  }
  EXPECT_THROW(make_sweep_grid(SweepAxis{}, parse_sweep_axis("0:1:2", "--y")), InputError);
}

TEST(Sweep, GridIndexIsXMajor) {
  const SweepGrid g = make_sweep_grid(parse_sweep_axis("1:2:2", "--x"), parse_sweep_axis("-1:1:3", "--y"));
  ASSERT_EQ(g.targets.size(), 6u);
  for (std::size_t i = 0; i < g.targets.size(); ++i) {
    EXPECT_EQ(static_cast<std::size_t>(g.targets[i].ix * 3 + g.targets[i].iy), i);
    EXPECT_EQ(g.targets[i].x, g.x.value(g.targets[i].ix));
    EXPECT_EQ(g.targets[i].y, g.y.value(g.targets[i].iy));
  }
}

TEST(Sweep, TargetListCsv) {
  const SweepGrid g = parse_sweep_targets_csv("x,y\n# a comment\n1.5, 0\n\n2,-0.25\r\n", "--targets");
  EXPECT_EQ(g.kind, "list");
  ASSERT_EQ(g.targets.size(), 2u);
  EXPECT_EQ(g.targets[1].x, 2.0);
  EXPECT_EQ(g.targets[1].y, -0.25);
  EXPECT_EQ(g.targets[0].ix, -1);
  for (const char* bad : {"", "x,y\n", "# only\n", "1\n", "1,2,3\n", "1,nan\n", "a,b\n1,2\n"}) {
    try {
      parse_sweep_targets_csv(bad, "--targets");
      ADD_FAILURE() << "accepted '" << bad << "'";
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "--targets");
    }
  }
}

TEST(Sweep, ShardsPartitionTheIndices) {
  EXPECT_EQ(parse_sweep_shard("1/3", "--shard").index, 1);
  for (const char* bad : {"3/3", "0/0", "-1/2", "1", "1/2/3", "a/b", "4/3"}) EXPECT_THROW(parse_sweep_shard(bad, "--shard"), InputError) << bad;
  for (std::size_t total : {0u, 1u, 7u, 30u}) {
    std::set<std::size_t> seen;
    for (int i = 0; i < 4; ++i)
      for (std::size_t k : sweep_shard_indices(total, {i, 4})) {
        EXPECT_EQ(k % 4, static_cast<std::size_t>(i));
        EXPECT_TRUE(seen.insert(k).second) << k;
      }
    EXPECT_EQ(seen.size(), total);
  }
}

TEST(Sweep, TargetSeedsDependOnSeedIndexAndStream) {
  EXPECT_EQ(sweep_target_seed(1, 5, 0), sweep_target_seed(1, 5, 0));
  EXPECT_NE(sweep_target_seed(1, 5, 0), sweep_target_seed(1, 6, 0));
  EXPECT_NE(sweep_target_seed(1, 5, 0), sweep_target_seed(2, 5, 0));
  EXPECT_NE(sweep_target_seed(1, 5, 0), sweep_target_seed(1, 5, 1));
}

ojson full_row(std::size_t index) {
  ojson r;
  for (const std::string& k : sweep_columns()) r[k] = nullptr;
  r["index"] = index;
  r["x"] = 1.5 + 0.1 * static_cast<double>(index);
  r["y"] = -1.0 / 3.0;
  r["z"] = kSweepDefaultTargetZ;
  r["status"] = "no_candidate";
  r["executable"] = false;
  r["why"] = "no \"line\", tried 400, rejected";
  return r;
}

TEST(Sweep, CsvLineQuotesAndRoundTripsNumbers) {
  const ojson r = full_row(3);
  const std::string line = sweep_csv_line(r);
  ASSERT_EQ(line.back(), '\n');
  EXPECT_NE(line.find(",\"no \"\"line\"\", tried 400, rejected\"\n"), std::string::npos) << line;
  EXPECT_EQ(line.rfind("3,,,", 0), 0u) << line;  // index, then empty ix and iy (null)
  // y = -1/3 written shortest and exact.
  const std::string y = line.substr(line.find(',', line.find(',', line.find(',', line.find(',') + 1) + 1) + 1) + 1);
  EXPECT_EQ(std::stod(y.substr(0, y.find(','))), -1.0 / 3.0);
  EXPECT_EQ(sweep_csv_header().substr(0, 12), "index,ix,iy,");
  EXPECT_EQ(ojson::parse(sweep_jsonl_line(r)), r);
}

SweepTable fake_table(std::uint64_t seed, std::optional<SweepShard> shard, std::size_t total) {
  SweepTable t;
  t.definition = {{"format", "throwmap-sweep-1"}, {"targets", total}, {"seed", seed}, {"request", {{"budget_ms", 0.0}}}};
  t.shard = shard;
  for (std::size_t i : sweep_shard_indices(total, shard.value_or(SweepShard{}))) t.rows.push_back(full_row(i));
  return t;
}

TEST(Sweep, MergeJoinsShardsIntoTheWholeTable) {
  const SweepTable whole = fake_table(1, std::nullopt, 7);
  const SweepTable merged = merge_sweep_tables({fake_table(1, SweepShard{1, 3}, 7), fake_table(1, SweepShard{0, 3}, 7),
                                                fake_table(1, SweepShard{2, 3}, 7)});
  EXPECT_FALSE(merged.shard);
  EXPECT_EQ(merged.definition, whole.definition);
  EXPECT_EQ(merged.rows, whole.rows);
}

TEST(Sweep, MergeRefusesMismatchedShards) {
  auto refused = [](const std::vector<SweepTable>& parts, const std::string& says) {
    try {
      merge_sweep_tables(parts);
      ADD_FAILURE() << "merged; expected: " << says;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused({fake_table(1, SweepShard{0, 2}, 7), fake_table(2, SweepShard{1, 2}, 7)}, "differs at 'seed'");
  SweepTable other_request = fake_table(1, SweepShard{1, 2}, 7);
  other_request.definition["request"]["budget_ms"] = 100.0;
  refused({fake_table(1, SweepShard{0, 2}, 7), other_request}, "request.budget_ms");
  refused({fake_table(1, SweepShard{0, 2}, 7), fake_table(1, SweepShard{0, 2}, 7)}, "given twice");
  refused({fake_table(1, SweepShard{0, 3}, 7), fake_table(1, SweepShard{1, 3}, 7)}, "shard 2/3 is missing");
  refused({fake_table(1, SweepShard{0, 2}, 7), fake_table(1, SweepShard{1, 3}, 7)}, "different counts");
  refused({fake_table(1, std::nullopt, 7)}, "not a shard");
  refused({}, "no shards");
}

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("throwmap_sweep_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST(Sweep, TableFilesReadBackAndAreChecked) {
  const fs::path d = scratch("files");
  const SweepTable t = fake_table(1, SweepShard{1, 2}, 5);
  write_sweep_table(d, t);
  const SweepTable back = read_sweep_table(d, "merge");
  EXPECT_EQ(back.definition, t.definition);
  ASSERT_TRUE(back.shard);
  EXPECT_EQ(back.shard->index, 1);
  EXPECT_EQ(back.rows, t.rows);
  const std::string csv = slurp(d / "results.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 3);  // header + targets 1 and 3
  const ojson summary = ojson::parse(slurp(d / "summary.json"));
  EXPECT_EQ(summary["rows"], 2);
  EXPECT_EQ(summary["counts"]["no_candidate"], 2);
  EXPECT_EQ(summary["key"], sweep_definition_key(t.definition));

  // A CSV that is not the JSONL's, a row missing, a summary edited: refused, naming the file.
  std::ofstream(d / "results.csv", std::ios::app) << "9,,\n";
  EXPECT_THROW(read_sweep_table(d, "merge"), InputError);
  write_sweep_table(d, t);
  const std::string jsonl = slurp(d / "results.jsonl");
  std::ofstream(d / "results.jsonl", std::ios::binary) << jsonl.substr(0, jsonl.find('\n') + 1);
  EXPECT_THROW(read_sweep_table(d, "merge"), InputError);
  write_sweep_table(d, t);
  std::string s = slurp(d / "summary.json");
  s.replace(s.find("\"seed\": 1"), 9, "\"seed\": 2");
  std::ofstream(d / "summary.json", std::ios::binary) << s;
  try {
    read_sweep_table(d, "merge");
    ADD_FAILURE() << "an edited summary was read";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("key"), std::string::npos) << e.what();
  }
  EXPECT_THROW(read_sweep_table(d / "nope", "merge"), InputError);
  fs::remove_all(d);
}

// ---- on the Hubo ----

struct HuboSweep {
  Model model = load_model(test::hubo_urdf());
  CollisionWorld world{model, CollisionOptions{}, load_default_acm(model)};
  SparseReachableMap map;
  std::unique_ptr<SrmIndex> index;
  SweepContext context;
  HuboSweep() {
    map = test::hubo_right_arm_srm(world, 30000);
    index = std::make_unique<SrmIndex>(map, SrmIndexKind::kVoxelHash);
    context.model = &model;
    context.world = &world;
    context.map = &map;
    context.index = index.get();
    context.limits = default_actuator_limits(model);
  }
};

const HuboSweep* hubo_sweep() {
  if (!fs::exists(test::hubo_urdf())) return nullptr;
  static const HuboSweep h;
  return &h;
}

SweepDefinition small_definition(const HuboSweep& h, int monte_carlo) {
  SweepDefinition d;
  d.grid = make_sweep_grid(parse_sweep_axis("1.4:1.6:2", "--x"), parse_sweep_axis("-0.2:0:2", "--y"));
  d.request = sweep_base_request();
  d.request.max_candidates = 60;  // a bounded search keeps the test short
  d.srm = chain_srm_request(h.model, "Torso", "rightHandGrasp", 30000, 1);
  d.seed = 7;
  d.monte_carlo = monte_carlo;
  return d;
}

std::vector<std::string> lines_of(const std::vector<ojson>& rows) {
  std::vector<std::string> out;
  for (const ojson& r : rows) out.push_back(sweep_csv_line(r) + sweep_jsonl_line(r));
  return out;
}

TEST(SweepHubo, RowsDoNotDependOnThreadsOrShards) {
  const HuboSweep* h = hubo_sweep();
  ASSERT_NE(h, nullptr) << "the committed Hubo URDF is missing";
  const SweepDefinition d = small_definition(*h, 3);
  const std::vector<std::size_t> all = sweep_shard_indices(d.grid.targets.size(), {});
  SweepRunOptions one, two;
  one.threads = 1;
  two.threads = 2;
  std::size_t reported = 0;
  two.progress = [&reported](std::size_t done, std::size_t total) {
    EXPECT_EQ(done, reported + 1);
    EXPECT_EQ(total, 4u);
    reported = done;
  };
  const auto serial = run_sweep(h->context, d, all, one);
  const auto parallel = run_sweep(h->context, d, all, two);
  EXPECT_EQ(reported, 4u);
  EXPECT_EQ(lines_of(serial), lines_of(parallel));
  two.progress = nullptr;
  SweepTable s0, s1;
  s0.definition = s1.definition = to_json(d, h->model);
  s0.shard = SweepShard{0, 2};
  s1.shard = SweepShard{1, 2};
  s0.rows = run_sweep(h->context, d, sweep_shard_indices(4, *s0.shard), two);
  s1.rows = run_sweep(h->context, d, sweep_shard_indices(4, *s1.shard), one);
  EXPECT_EQ(lines_of(merge_sweep_tables({s1, s0}).rows), lines_of(serial));

  ASSERT_EQ(serial.size(), 4u);
  int planned = 0;
  for (std::size_t i = 0; i < serial.size(); ++i) {
    const ojson& r = serial[i];
    EXPECT_EQ(r["index"], i);
    EXPECT_EQ(r["x"], d.grid.targets[i].x);
    EXPECT_EQ(r["z"], kSweepDefaultTargetZ);
    ASSERT_TRUE(r["status"].is_string());
    EXPECT_TRUE(r["release_speed"].is_number()) << r.dump();
    if (r["status"] == "ok") {
      ++planned;
      EXPECT_TRUE(r["limit_ratio"].is_number());
      EXPECT_EQ(r["executable"], r["limit_ratio"].get<double>() <= 1.0 + 1e-9);
      EXPECT_TRUE(r["sim_status"].is_string());
      EXPECT_EQ(r["mc_runs"], 3);
      EXPECT_GE(r["mc_within"].get<double>(), 0.0);
      EXPECT_LE(r["mc_within"].get<double>(), 1.0);
      if (r["sim_status"] == "landed") {
        EXPECT_TRUE(r["sim_landing_error"].is_number());
      }
    } else {
      EXPECT_TRUE(r["limit_ratio"].is_null());
      EXPECT_TRUE(r["sim_status"].is_null());
      EXPECT_TRUE(r["why"].is_string());
    }
  }
  // 1.4-1.6 m ahead is within the arm's reach (BENCHMARKS.md "Throws that land": 1.5 m plans).
  EXPECT_GT(planned, 0);
}

TEST(SweepHubo, AnotherSeedIsAnotherDefinition) {
  const HuboSweep* h = hubo_sweep();
  ASSERT_NE(h, nullptr) << "the committed Hubo URDF is missing";
  SweepDefinition a = small_definition(*h, 0), b = a;
  b.seed = 8;
  EXPECT_NE(sweep_definition_key(to_json(a, h->model)), sweep_definition_key(to_json(b, h->model)));
  // The template's target x, y and seed are replaced per target, so they do not count.
  b = a;
  b.request.p_WT.x() = 5.0;
  b.request.seed = 99;
  EXPECT_EQ(to_json(a, h->model), to_json(b, h->model));
  b.request.budget_ms = 100;
  EXPECT_NE(to_json(a, h->model), to_json(b, h->model));
}

TEST(SweepHubo, ChainSrmRequestListsTheArmJoints) {
  const HuboSweep* h = hubo_sweep();
  ASSERT_NE(h, nullptr) << "the committed Hubo URDF is missing";
  const SrmRequest r = chain_srm_request(h->model, "Torso", "rightHandGrasp", 1000, 3);
  EXPECT_EQ(r.active_joints, (std::vector<std::string>{"RSP", "RSR", "RSY", "REP", "RWY", "RWR", "RWP"}));
  EXPECT_EQ(r.samples, 1000u);
  EXPECT_EQ(r.seed, 3u);
  EXPECT_THROW(chain_srm_request(h->model, "Torso", "noSuchLink", 1000, 3), InputError);
}

}  // namespace
}  // namespace throwmap

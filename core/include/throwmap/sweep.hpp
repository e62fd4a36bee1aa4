// Throwability maps (issue 17): one throw request template planned (and simulated, with an
// optional Monte Carlo scatter) at every target of a floor grid or list. A row per target
// with stable columns (docs/sweep.md), written as CSV and JSON Lines, and a summary.
//
// Determinism: target i (its global index in the grid) plans with the seed
// SampleRng(sweep seed, i) draws and runs its Monte Carlo from another, so a row depends
// on the definition and i only: not on the thread count, nor on which shard runs it (with
// the request's budget_ms = 0, the sweep's default; a clocked search stops where the
// machine's speed puts it). Shard I of N takes the indices i with i % N == I; merging the
// N shards gives byte for byte the table of one run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stop_token>
#include <string>
#include <string_view>
#include <vector>

#include "throwmap/actuator_limits.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/model.hpp"
#include "throwmap/sparse_reachable_map.hpp"
#include "throwmap/srm_index.hpp"
#include "throwmap/throw_planner.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {

// The map a planner of chain base -> tip works on: every joint of the chain active, the
// others at their home values (the CLI's and the server's right-arm map). InputError for
// unknown links.
SrmRequest chain_srm_request(const Model& model, const std::string& chain_base, const std::string& chain_tip,
                             std::uint64_t samples, std::uint64_t seed);

// ---- the grid ----

// "MIN:MAX:N": N >= 1 evenly spaced values from MIN to MAX (N = 1: MIN alone, and MAX
// must equal MIN). InputError naming `field` otherwise (N = 0, MAX < MIN, non-finite).
struct SweepAxis {
  double min = 0.0, max = 0.0;
  int n = 0;
  double value(int k) const;  // k in [0, n)
};
SweepAxis parse_sweep_axis(std::string_view text, const std::string& field);

struct SweepTarget {
  double x = 0.0, y = 0.0;  // on the floor, in the robot root frame W [m]
  int ix = -1, iy = -1;     // grid cell; -1 for a listed target
};

// At most this many targets in one sweep (a 1000 x 1000 grid).
constexpr std::size_t kMaxSweepTargets = 1000000;

struct SweepGrid {
  // "grid": target index = ix * y.n + iy (y fastest); "list": the CSV's order.
  std::string kind = "grid";
  SweepAxis x, y;  // kind "grid" only
  std::vector<SweepTarget> targets;
};
SweepGrid make_sweep_grid(const SweepAxis& x, const SweepAxis& y);
// Lines "x,y" (a header line "x,y" and '#' comments allowed, blank lines skipped).
// InputError naming `field` and the line for malformed or non-finite values, and for
// an empty list.
SweepGrid parse_sweep_targets_csv(std::string_view text, const std::string& field);

// "I/N" with 0 <= I < N.
struct SweepShard {
  int index = 0;
  int count = 1;
};
SweepShard parse_sweep_shard(std::string_view text, const std::string& field);
// The global indices of shard `shard` of `total` targets: i % count == index, ascending.
std::vector<std::size_t> sweep_shard_indices(std::size_t total, const SweepShard& shard);

// ---- the definition ----

// The sweep's defaults for fields the request template does not set: no clock (so the
// table is a function of the definition) and a bounded candidate count instead, which
// keeps a far target from searching for long (docs/sweep.md, "Budget").
constexpr double kSweepDefaultBudgetMs = 0.0;
constexpr int kSweepDefaultMaxCandidates = 400;
// Targets are the ball centre one radius above the Hubo's floor unless the template's
// "target" gives its own height.
constexpr double kSweepDefaultTargetZ = -1.045953;  // the floor -1.074453 + the ball radius 0.0285

struct SweepDefinition {
  SweepGrid grid;
  // The template: its target's x, y are each grid target's, its seed is replaced by the
  // per-target seed; everything else is planned as given.
  ThrowRequest request;
  SrmRequest srm;              // the map every target plans on
  std::uint64_t seed = 1;      // the sweep seed
  bool simulate = true;        // a nominal simulation of every plan with a trajectory
  int monte_carlo = 0;         // Monte Carlo runs per target (0: none)
  double within_radius = 0.1;  // [m] "landed within" radius of mc_within
  MonteCarloOptions mc;        // perturbations (runs, seed and threads are set per target)
};

// The sweep's base request: ThrowRequest{} with the sweep defaults above (budget_ms,
// max_candidates, target z) over which a template's fields go (throw_request_from_json).
ThrowRequest sweep_base_request(double target_z = kSweepDefaultTargetZ);  // target height [m] in W

// Canonical JSON of the definition (model hash, map request, grid, template, seed, Monte
// Carlo options): what a merge compares, and its FNV-1a hash as 16 hex digits.
nlohmann::ordered_json to_json(const SweepDefinition& definition, const Model& model);
std::string sweep_definition_key(const nlohmann::ordered_json& definition_json);

// The per-target seeds: stream 0 plans, stream 1 runs the Monte Carlo.
std::uint64_t sweep_target_seed(std::uint64_t sweep_seed, std::size_t index, int stream);

// ---- running ----

// What every target shares, built once (read-only; each worker makes its own planner).
struct SweepContext {
  const Model* model = nullptr;
  const CollisionWorld* world = nullptr;
  const SparseReachableMap* map = nullptr;
  const SrmIndex* index = nullptr;
  ActuatorLimits limits;
  double floor_z = SimulationOptions{}.floor_z;  // [m] in W, where the simulated ball lands
  Feedforward feedforward = SimulationOptions{}.feedforward;  // the simulated servo's (RobotContext::feedforward)
};

struct SweepRunOptions {
  int threads = 0;  // 0: hardware concurrency; targets run in parallel, one planner each
  // After each finished target (any thread, serialised): targets done, of `total`.
  std::function<void(std::size_t done, std::size_t total)> progress;
  // Checked between targets and inside simulations: a stop throws SimulationCancelled.
  std::stop_token stop;
};

// One row per index, in the order of `indices` (global indices into definition.grid).
// The columns: sweep_columns(). InputError for a malformed template (the planner's).
std::vector<nlohmann::ordered_json> run_sweep(const SweepContext& context, const SweepDefinition& definition,
                                              const std::vector<std::size_t>& indices,
                                              const SweepRunOptions& options = {});
// The row of one target (a planner of the context's map given).
nlohmann::ordered_json sweep_row(const SweepContext& context, ThrowPlanner& planner, const SweepDefinition& definition,
                                 std::size_t index, const std::stop_token& stop = {});

// ---- the table ----

// The row fields in order, the CSV header (docs/sweep.md documents each).
const std::vector<std::string>& sweep_columns();
std::string sweep_csv_header();
// A row as one CSV line (RFC 4180 quoting; null = empty; doubles shortest round-trip)
// and as one JSON line; both end in '\n'.
std::string sweep_csv_line(const nlohmann::ordered_json& row);
std::string sweep_jsonl_line(const nlohmann::ordered_json& row);

// A sweep's results: its definition, which shard (none: the whole grid) and its rows in
// ascending global index.
struct SweepTable {
  nlohmann::ordered_json definition;
  std::optional<SweepShard> shard;
  std::vector<nlohmann::ordered_json> rows;
  // Not part of the table: wall time and thread count (summary "timing").
  nlohmann::ordered_json timing = nlohmann::ordered_json::object();
};

// Counts and distributions over the rows (deterministic), the definition and its key,
// the shard, and the timing.
nlohmann::ordered_json sweep_summary(const SweepTable& table);

// DIR/results.csv, DIR/results.jsonl, DIR/summary.json (last: a directory with a summary
// is complete), each atomically. Creates DIR. FileWriteError / InputError naming `field`.
void write_sweep_table(const std::filesystem::path& dir, const SweepTable& table, const std::string& field = "--out");
// Reads and checks a directory write_sweep_table wrote: the summary's definition and
// key, every row's index in the shard's slice exactly once, results.csv line for line
// the CSV of results.jsonl. InputError naming `field` and the file otherwise.
SweepTable read_sweep_table(const std::filesystem::path& dir, const std::string& field);
// Joins shards into the table of one run. InputError when the definitions differ (the
// first field that does), the shard counts differ, a shard is given twice or missing,
// or a part is not a shard.
SweepTable merge_sweep_tables(const std::vector<SweepTable>& shards, const std::string& field = "merge");

}  // namespace throwmap

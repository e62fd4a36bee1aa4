// `throwmap plan`: a throw request (JSON file, stdin or --preset paper) in, the plan as
// JSON out (+ --csv for the commanded joint trajectory). Builds the right-arm SRM it
// needs, or takes it from --srm-cache.
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <sstream>

#include "collision_cli.hpp"
#include "commands.hpp"
#include "throwmap/error.hpp"
#include "throwmap/srm_cache.hpp"
#include "throwmap/sweep.hpp"
#include "throwmap/throw_plan_json.hpp"
#include "throwmap/throw_planner.hpp"

namespace throwmap::cli {

namespace {

using nlohmann::json;

struct PlanCliOptions {
  std::string request_path;
  std::string preset;
  std::string out;
  std::string csv;
  std::string acm;
  std::string srm_cache;
  std::string chain_tip = "rightHandGrasp";
  std::uint64_t srm_samples = 100000;
  std::uint64_t srm_seed = 1;
};

void run_plan(const PlanCliOptions& o, const GlobalOptions& global) {
  const Model& model = load_selected_model(global);
  ThrowRequest base;
  if (!o.preset.empty()) {
    base = preset_request(o.preset, "--preset");
  }
  ThrowRequest request = base;
  if (!o.request_path.empty()) {
    request = read_throw_request(model, o.request_path, base);
  } else if (o.preset.empty()) {
    throw InputError("plan", "give --request FILE (or '-') or --preset paper|paper-executable");
  }
  CollisionWorld world(model, CollisionOptions{}, select_acm(model, o.acm));
  const SrmRequest sr = chain_srm_request(model, "Torso", o.chain_tip, o.srm_samples, o.srm_seed);
  SrmBuildOptions bo;
  bo.threads = global.threads;
  const SparseReachableMap map =
      o.srm_cache.empty() ? build_srm(world, sr, bo) : build_srm_cached(world, sr, SrmCache(o.srm_cache), bo);
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  ThrowPlanner planner(world, map, index, default_actuator_limits(model));
  const ThrowPlan plan = planner.plan(request);
  write_output(o.out, to_json(plan, model).dump(2));
  if (!o.csv.empty()) write_output(o.csv, trajectory_csv(plan), "--csv");
  if (plan.status != PlanStatus::kOk) report_failed_outcome(std::string("plan status ") + to_string(plan.status));
}

}  // namespace

ThrowRequest read_throw_request(const Model& model, const std::string& path, const ThrowRequest& base) {
  const std::string text = read_input(path, "--request");
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("--request", std::string("not valid JSON: ") + e.what());
  }
  return throw_request_from_json(j, model, base);
}

void register_plan_command(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<PlanCliOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a throw: JSON request in, JSON plan out");
  cmd->add_option("--request", o->request_path, "Request JSON file ('-' = stdin); fields override --preset");
  cmd->add_option("--preset", o->preset, "Start from a preset request: 'paper' (section III, the published method) or 'paper-executable' (same throw, executable method)");
  cmd->add_option("--out", o->out, "Plan JSON output (default stdout)");
  cmd->add_option("--csv", o->csv, "Also write the commanded joint trajectory as CSV");
  cmd->add_option("--acm", o->acm, "Allowed-collision matrix JSON (default: the shipped acm.json)");
  cmd->add_option("--srm-cache", o->srm_cache, "SRM cache directory (reuse / store the map)");
  cmd->add_option("--srm-samples", o->srm_samples, "SRM samples")->check(CLI::Range(std::uint64_t{1}, kMaxSrmSamples));
  cmd->add_option("--srm-seed", o->srm_seed, "SRM seed");
  cmd->add_option("--tip", o->chain_tip, "Chain tip link (the ball's centre)");
  cmd->callback([o, &global] { run_plan(*o, global); });
}

}  // namespace throwmap::cli

// `throwmap plan`: a throw request (JSON file, stdin, inline or --preset paper) in, the plan
// as JSON out (+ --csv for the commanded joint trajectory). Builds the SRM of the chain it
// needs (the robot profile's first arm unless --chain-base / --chain-tip say otherwise),
// takes it from --srm-cache, or plans on a map file (--srm).
#include <algorithm>
#include <cmath>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <optional>
#include <nlohmann/json.hpp>
#include <sstream>

#include "collision_cli.hpp"
#include "commands.hpp"
#include "throwmap/error.hpp"
#include "throwmap/srm_cache.hpp"
#include "throwmap/srm_diagnosis.hpp"
#include "throwmap/srm_file.hpp"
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
  std::string srm_file;
  std::string chain_base;  // empty: the profile's (the tree's) base for the tip
  std::string chain_tip;   // empty: the profile's first arm (the Hubo: rightHandGrasp)
  std::string static_json;
  std::uint64_t srm_samples = kDefaultMapSamples;
  std::uint64_t srm_seed = kDefaultMapSeed;
};

// --request: a file, '-' for stdin, or the JSON itself when it starts with '{'.
std::string request_text(const std::string& arg) {
  const auto first = arg.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && arg[first] == '{') return arg;
  if (arg == "-") return std::string(std::istreambuf_iterator<char>(std::cin), {});
  std::ifstream in(arg);
  if (!in) throw InputError("--request", "cannot open '" + arg + "'");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::map<std::string, double> static_values(const std::string& text) {
  std::map<std::string, double> out;
  if (text.empty()) return out;
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("--static", std::string("not valid JSON: ") + e.what());
  }
  if (!j.is_object()) throw InputError("--static", "expected an object {\"JOINT\": value, ...}");
  for (const auto& [name, value] : j.items()) {
    if (!value.is_number()) throw InputError("--static", "value of '" + name + "' must be a number");
    out[name] = value.get<double>();
  }
  return out;
}

void run_plan(const PlanCliOptions& o, const GlobalOptions& global) {
  const SelectedRobot& robot = load_selected_robot(global);
  const Model& model = robot.model;
  ThrowRequest base;
  if (!o.preset.empty()) {
    base = robot.context.preset_request(o.preset, "--preset");
  }
  ThrowRequest request = base;
  if (!o.request_path.empty()) {
    request = read_throw_request(model, o.request_path, base, robot.context.request_limits());
  } else if (o.preset.empty()) {
    throw InputError("plan", "give --request FILE (or '-' or the JSON) or --preset paper|paper-executable");
  }
  SparseReachableMap map;
  std::optional<CollisionWorld> world_storage;
  if (!o.srm_file.empty()) {
    if (!o.chain_base.empty() || !o.chain_tip.empty() || !o.static_json.empty())
      throw InputError("--srm", "a map file carries its chain and static joints: drop --chain-base, --chain-tip, --static");
    try {
      map = load_srm(o.srm_file);
    } catch (const InputError& e) {
      throw InputError("--srm", e.what());
    }
    if (map.header.model_hash != model.hash())
      throw InputError("--srm", "'" + o.srm_file + "' was built for model hash " + hash_to_hex(map.header.model_hash) +
                                    ", not this model's " + hash_to_hex(model.hash()));
    CollisionOptions co;
    co.mode = map.header.mode;
    co.inflation = map.header.inflation;
    co.margin = map.header.margin;
    co.mesh_fit = map.header.mesh_fit;
    world_storage.emplace(model, co, robot_acm(robot, o.acm, co.mode));
  } else {
    world_storage.emplace(model, CollisionOptions{}, robot_acm(robot, o.acm, CollisionMode::kProxy));
    const ArmChain arm = select_chain(robot, o.chain_base, o.chain_tip);
    const std::map<std::string, double> statics = static_values(o.static_json);
    SrmRequest sr;
    try {
      sr = robot.context.map_request(arm, o.srm_samples, o.srm_seed);
    } catch (const InputError& e) {
      throw InputError(o.chain_base.empty() ? "--chain-tip" : "--chain-base/--chain-tip", e.rule());
    }
    sr.static_values = statics;
    SrmBuildOptions bo;
    bo.threads = global.threads;
    try {
      map = o.srm_cache.empty() ? build_srm(*world_storage, sr, bo)
                                : build_srm_cached(*world_storage, sr, SrmCache(o.srm_cache), bo);
    } catch (const InputError& e) {
      if (e.field() == "static_values") throw InputError("--static", e.rule());
      throw;
    }
  }
  const CollisionWorld& world = *world_storage;
  for (const std::string& w : srm_warnings(world, map)) std::cerr << "throwmap: warning: " << w << "\n";
  if (map.size() == 0) {
    // Nothing to plan on: the plan is a failed job, not a crash.
    throw InputError("srm", "the map has no collision-free sample (see the warnings above)");
  }
  // The initial pose: the rest pose, with the map's static joints (--static, a map file's)
  // unless the request gives one.
  if (request.q_initial.size() == 0) request.q_initial = robot.context.initial_pose(map.header);
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  ThrowPlanner planner(world, map, index, robot.profile.actuators);
  ThrowPlan plan = planner.plan(request);
  write_output(o.out, to_json(plan, model).dump(2));
  if (!o.csv.empty()) write_output(o.csv, trajectory_csv(plan), "--csv");
  if (plan.status != PlanStatus::kOk) report_failed_outcome(std::string("plan status ") + to_string(plan.status));
}

}  // namespace

ThrowRequest read_throw_request(const Model& model, const std::string& path, const ThrowRequest& base,
                                const ThrowRequestLimits& limits) {
  const std::string text = request_text(path);
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("--request", std::string("not valid JSON: ") + e.what());
  }
  return throw_request_from_json(j, model, base, limits);
}

void register_plan_command(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<PlanCliOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a throw: JSON request in, JSON plan out");
  cmd->add_option("--request", o->request_path, "Request JSON file ('-' = stdin); fields override --preset");
  cmd->add_option("--preset", o->preset, "Start from a preset request: 'paper' (section III, the published method) or 'paper-executable' (same throw, executable method)");
  cmd->add_option("--out", o->out, "Plan JSON output (default stdout)");
  cmd->add_option("--csv", o->csv, "Also write the commanded joint trajectory as CSV");
  cmd->add_option("--acm", o->acm, "Allowed-collision matrix JSON (default: the profile's: acm.json beside the URDF, "
                                   "else sampled once and cached)");
  cmd->add_option("--srm", o->srm_file, "Plan on this map file (`throwmap srm build --out`) instead of building one");
  cmd->add_option("--srm-cache", o->srm_cache, "SRM cache directory (reuse / store the map)");
  cmd->add_option("--srm-samples", o->srm_samples, "SRM samples")->check(CLI::Range(std::uint64_t{1}, kMaxSrmSamples));
  cmd->add_option("--srm-seed", o->srm_seed, "SRM seed");
  cmd->add_option("--chain-base", o->chain_base, "Chain base link (default: where the tip's arm meets the torso)");
  cmd->add_option("--chain-tip,--tip", o->chain_tip, "Chain tip link, the ball at its origin (default: the profile's first arm)");
  cmd->add_option("--static", o->static_json,
                  "Values of joints off the chain as JSON {\"JOINT\": value}; unlisted ones hold the rest pose");
  cmd->callback([o, &global] { run_plan(*o, global); });
}

}  // namespace throwmap::cli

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

Vec3 vec3(const json& j, const std::string& field) {
  if (!j.is_array() || j.size() != 3) throw InputError(field, "must be an array of three numbers");
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    if (!j[static_cast<std::size_t>(i)].is_number()) throw InputError(field, "must be an array of three numbers");
    v[i] = j[static_cast<std::size_t>(i)].get<double>();
  }
  return v;
}

json to_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

template <class T>
T number(const json& j, const std::string& field) {
  if (!j.is_number()) throw InputError(field, "must be a number");
  return j.get<T>();
}

// Request fields (all optional): target, release_point, launch ("pitch" | "min_speed"),
// pitch_deg, gravity, t_e, T_r, d, ik {method, gain, damping, max_iterations,
// tolerance}, max_candidates, solutions, seed, style, entry, release_index, retarget,
// ball_mass, velocity_scale, acceleration_scale, q_initial {joint: rad}.
ThrowRequest parse_request(const json& j, const Model& model, ThrowRequest r) {
  if (!j.is_object()) throw InputError("request", "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    if (k == "target") r.p_WT = vec3(v, k);
    else if (k == "release_point") r.p_WR = v.is_null() ? std::optional<Vec3>() : std::optional<Vec3>(vec3(v, k));
    else if (k == "launch") r.launch = launch_mode_from_string(v.get<std::string>());
    else if (k == "pitch_deg") r.pitch = number<double>(v, k) * M_PI / 180.0;
    else if (k == "gravity") r.gravity = number<double>(v, k);
    else if (k == "t_e") r.t_e = number<double>(v, k);
    else if (k == "T_r") r.T_r = number<double>(v, k);
    else if (k == "d") r.d = number<double>(v, k);
    else if (k == "max_candidates") r.max_candidates = number<int>(v, k);
    else if (k == "solutions") r.solutions = number<int>(v, k);
    else if (k == "seed") r.seed = number<std::uint64_t>(v, k);
    else if (k == "style") r.style = throw_style_from_string(v.get<std::string>());
    else if (k == "entry") r.entry = entry_mode_from_string(v.get<std::string>());
    else if (k == "release_index") r.release_index = number<int>(v, k);
    else if (k == "retarget") r.retarget = v.get<bool>();
    else if (k == "ball_mass") r.ball_mass = number<double>(v, k);
    else if (k == "velocity_scale") r.velocity_scale = number<double>(v, k);
    else if (k == "acceleration_scale") r.acceleration_scale = number<double>(v, k);
    else if (k == "ik") {
      for (auto i = v.begin(); i != v.end(); ++i) {
        const std::string f = "ik." + i.key();
        if (i.key() == "method") r.ik.method = ik_method_from_string(i.value().get<std::string>());
        else if (i.key() == "gain") r.ik.gain = number<double>(i.value(), f);
        else if (i.key() == "damping") r.ik.damping = number<double>(i.value(), f);
        else if (i.key() == "max_iterations") r.ik.max_iterations = number<int>(i.value(), f);
        else if (i.key() == "tolerance") r.ik.tolerance = number<double>(i.value(), f);
        else if (i.key() == "max_step") r.ik.max_step = number<double>(i.value(), f);
        else throw InputError(f, "unknown field");
      }
    } else if (k == "q_initial") {
      r.q_initial = model.home_configuration();
      for (auto i = v.begin(); i != v.end(); ++i) {
        const auto qi = model.find_q(i.key());
        if (!qi) throw InputError("q_initial", "unknown joint '" + i.key() + "'");
        r.q_initial[*qi] = number<double>(i.value(), "q_initial." + i.key());
      }
    } else {
      throw InputError(k, "unknown request field");
    }
  }
  return r;
}

json plan_to_json(const ThrowPlan& p, const Model& model) {
  const ThrowRequest& r = p.request;
  json req = {{"target", to_json(r.p_WT)},
              {"release_point", r.p_WR ? to_json(*r.p_WR) : json()},
              {"launch", to_string(r.launch)},
              {"pitch_deg", r.pitch ? *r.pitch * 180.0 / M_PI : 0.0},
              {"gravity", r.gravity},
              {"t_e", r.t_e},
              {"T_r", r.T_r},
              {"d", r.d},
              {"ik", {{"method", to_string(r.ik.method)}, {"gain", r.ik.gain}, {"damping", r.ik.damping},
                      {"max_iterations", r.ik.max_iterations}, {"tolerance", r.ik.tolerance}, {"max_step", r.ik.max_step}}},
              {"max_candidates", r.max_candidates},
              {"solutions", r.solutions},
              {"seed", r.seed},
              {"style", to_string(r.style)},
              {"entry", to_string(r.entry)},
              {"release_index", r.release_index},
              {"retarget", r.retarget},
              {"ball_mass", r.ball_mass},
              {"velocity_scale", r.velocity_scale},
              {"acceleration_scale", r.acceleration_scale}};
  json q0 = json::object();
  for (int i = 0; i < model.nq() && i < r.q_initial.size(); ++i)
    if (r.q_initial[i] != 0) q0[model.q_joint(i).name] = r.q_initial[i];
  req["q_initial"] = q0;
  json rejected = json::object();
  for (std::size_t k = 0; k < p.rejected.size(); ++k) rejected[to_string(static_cast<RejectReason>(k))] = p.rejected[k];
  const ReleaseVelocity& V = p.release;
  json out = {{"status", to_string(p.status)},
              {"request", req},
              {"model", model.name},
              {"model_hash", hash_to_hex(p.model_hash)},
              {"srm_key", hash_to_hex(p.srm_key)},
              {"srm_samples", p.srm_samples},
              {"release", {{"status", to_string(V.status)}, {"speed", V.speed}, {"pitch_deg", V.pitch * 180 / M_PI},
                           {"yaw_deg", V.yaw * 180 / M_PI}, {"V_W", to_json(V.V_W)}, {"flight_time", V.flight_time},
                           {"landing_per_percent_speed_m", V.sensitivity.per_percent_speed},
                           {"landing_per_ms_timing_m", V.sensitivity.per_ms_timing},
                           {"landing_per_deg_pitch_m", V.sensitivity.per_deg_pitch},
                           {"landing_per_deg_yaw_m", V.sensitivity.per_deg_yaw}}},
              {"style_pool", p.style_pool},
              {"candidates_tried", p.candidates_tried},
              {"solutions_found", p.solutions_found},
              {"rejected", rejected},
              {"plan_ms", p.plan_seconds * 1e3}};
  if (p.status != PlanStatus::kOk) return out;
  out["candidate"] = p.candidate;
  out["srm_sample"] = p.srm_sample;
  out["release_point_actual"] = to_json(p.p_WR_actual);
  out["landing_point"] = to_json(p.p_W_landing);
  out["landing_miss_m"] = p.landing_miss;
  out["line_start_step"] = p.line_start_step;
  out["release_step"] = p.release_step;
  out["release_time"] = p.t[static_cast<std::size_t>(p.release_step)];
  out["ik_iterations"] = p.ik_iterations;
  json line = json::array();
  for (std::size_t n = 0; n < p.line_W.size(); ++n)
    line.push_back({{"p_W", to_json(p.line_W[n])}, {"ik_residual", p.line_residual[n]}});
  out["line"] = line;
  out["joints"] = p.joint_names;
  json feas = json::array();
  for (const JointFeasibility& f : p.feasibility)
    feas.push_back({{"joint", f.name},
                    {"peak_velocity", f.peak_velocity}, {"max_velocity", f.max_velocity}, {"velocity_ok", f.velocity_ok},
                    {"peak_velocity_time", f.peak_velocity_step * r.T_r},
                    {"peak_acceleration", f.peak_acceleration}, {"max_acceleration", f.max_acceleration},
                    {"acceleration_ok", f.acceleration_ok}, {"peak_acceleration_time", f.peak_acceleration_step * r.T_r},
                    {"peak_torque", f.peak_torque}, {"max_torque", f.max_torque}, {"torque_ok", f.torque_ok},
                    {"peak_torque_time", f.peak_torque_step * r.T_r}});
  out["feasibility"] = feas;
  out["feasible"] = p.feasible;
  out["limit_ratio"] = p.limit_ratio;
  json traj = json::array();
  for (std::size_t k = 0; k < p.q.size(); ++k) {
    json q = json::array();
    for (int qi : p.chain_q) q.push_back(p.q[k][qi]);
    traj.push_back({{"t", p.t[k]}, {"phase", to_string(p.phase[k])}, {"q", q}});
  }
  out["trajectory"] = traj;
  return out;
}

std::string plan_to_csv(const ThrowPlan& p) {
  std::ostringstream s;
  s.precision(17);
  s << "t,phase";
  for (const std::string& n : p.joint_names) s << ',' << n;
  s << '\n';
  for (std::size_t k = 0; k < p.q.size(); ++k) {
    s << p.t[k] << ',' << to_string(p.phase[k]);
    for (int qi : p.chain_q) s << ',' << p.q[k][qi];
    s << '\n';
  }
  return s.str();
}

void run_plan(const PlanCliOptions& o, const GlobalOptions& global) {
  const Model& model = load_selected_model(global);
  ThrowRequest base;
  if (!o.preset.empty()) {
    if (o.preset != "paper") throw InputError("--preset", "'" + o.preset + "' is not 'paper'");
    base = paper_preset_request();
  }
  ThrowRequest request = base;
  if (!o.request_path.empty()) {
    std::string text;
    if (o.request_path == "-") {
      text.assign(std::istreambuf_iterator<char>(std::cin), {});
    } else {
      std::ifstream in(o.request_path);
      if (!in) throw InputError("--request", "cannot open '" + o.request_path + "'");
      text.assign(std::istreambuf_iterator<char>(in), {});
    }
    json j;
    try {
      j = json::parse(text);
    } catch (const json::exception& e) {
      throw InputError("--request", std::string("not valid JSON: ") + e.what());
    }
    try {
      request = parse_request(j, model, base);
    } catch (const json::type_error& e) {
      throw InputError("request", std::string("wrong type: ") + e.what());
    }
  } else if (o.preset.empty()) {
    throw InputError("plan", "give --request FILE (or '-') or --preset paper");
  }
  CollisionWorld world(model, CollisionOptions{}, select_acm(model, o.acm));
  const auto chain = make_chain(model, "Torso", o.chain_tip);
  SrmRequest sr;
  sr.chain_base = model.links[static_cast<std::size_t>(chain.base_link)].name;
  sr.chain_tip = o.chain_tip;
  for (int j : chain.joints) sr.active_joints.push_back(model.joints[static_cast<std::size_t>(j)].name);
  sr.samples = o.srm_samples;
  sr.seed = o.srm_seed;
  SrmBuildOptions bo;
  bo.threads = global.threads;
  const SparseReachableMap map =
      o.srm_cache.empty() ? build_srm(world, sr, bo) : build_srm_cached(world, sr, SrmCache(o.srm_cache), bo);
  const SrmIndex index(map, SrmIndexKind::kVoxelHash);
  ThrowPlanner planner(world, map, index, default_actuator_limits(model));
  const ThrowPlan plan = planner.plan(request);
  write_output(o.out, plan_to_json(plan, model).dump(2));
  if (!o.csv.empty()) write_output(o.csv, plan_to_csv(plan));
}

}  // namespace

void register_plan_command(CLI::App& app, GlobalOptions& global) {
  auto o = std::make_shared<PlanCliOptions>();
  CLI::App* cmd = app.add_subcommand("plan", "Plan a throw: JSON request in, JSON plan out");
  cmd->add_option("--request", o->request_path, "Request JSON file ('-' = stdin); fields override --preset");
  cmd->add_option("--preset", o->preset, "Start from a preset request: 'paper' (section III)");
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

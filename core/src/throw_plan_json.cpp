#include "throwmap/throw_plan_json.hpp"

#include <cmath>
#include <sstream>

#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

namespace {

using nlohmann::json;

constexpr double kDeg = M_PI / 180.0;

json vec3_json(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }

double number(const json& v, const std::string& field) {
  if (!v.is_number()) throw InputError(field, "must be a number");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError(field, "must be finite");
  return x;
}

long long integer(const json& v, const std::string& field, long long lo, long long hi) {
  if (!v.is_number_integer() && !v.is_number_unsigned()) throw InputError(field, "must be an integer");
  if (v.is_number_unsigned() && v.get<std::uint64_t>() > static_cast<std::uint64_t>(hi))
    throw InputError(field, "must be at most " + std::to_string(hi));
  const long long x = v.is_number_unsigned() ? static_cast<long long>(v.get<std::uint64_t>()) : v.get<long long>();
  if (x < lo || x > hi) throw InputError(field, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return x;
}

std::string text(const json& v, const std::string& field) {
  if (!v.is_string()) throw InputError(field, "must be a string");
  return v.get<std::string>();
}

bool boolean(const json& v, const std::string& field) {
  if (!v.is_boolean()) throw InputError(field, "must be true or false");
  return v.get<bool>();
}

Vec3 vec3(const json& v, const std::string& field) {
  if (!v.is_array() || v.size() != 3) throw InputError(field, "must be an array of three numbers");
  Vec3 out;
  for (int i = 0; i < 3; ++i) out[i] = number(v[static_cast<std::size_t>(i)], field);
  return out;
}

const json& at(const json& j, const char* key) {
  const auto it = j.find(key);
  if (it == j.end()) throw InputError(std::string("plan.") + key, "missing");
  return *it;
}

// Convert a string to an enum with the core's own parser, naming the request field.
template <class F>
auto parse_enum(const json& v, const std::string& field, F from_string) {
  const std::string s = text(v, field);
  try {
    return from_string(s);
  } catch (const InputError& e) {
    throw InputError(field, e.rule());
  }
}

Phase phase_from_string(const std::string& s) {
  if (s == "setup") return Phase::kSetup;
  if (s == "velocity") return Phase::kVelocity;
  if (s == "stop") return Phase::kStop;
  throw InputError("phase", "'" + s + "' is not one of setup, velocity, stop");
}

PlanStatus plan_status_from_string(const std::string& s) {
  for (PlanStatus p : {PlanStatus::kOk, PlanStatus::kReleaseImpossible, PlanStatus::kNoCandidate})
    if (s == to_string(p)) return p;
  throw InputError("status", "'" + s + "' is not a plan status");
}

ReleaseStatus release_status_from_string(const std::string& s) {
  for (ReleaseStatus r : {ReleaseStatus::kOk, ReleaseStatus::kPitchTooLow, ReleaseStatus::kNoHorizontalReach})
    if (s == to_string(r)) return r;
  throw InputError("release.status", "'" + s + "' is not a release status");
}

}  // namespace

ThrowRequest throw_request_from_json(const json& j, const Model& model, ThrowRequest r,
                                     const ThrowRequestLimits& limits) {
  if (!j.is_object()) throw InputError("request", "must be a JSON object");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string& k = it.key();
    const json& v = it.value();
    if (k == "target") {
      // [x, y]: on the robot's floor, the ball's centre one radius up (it touches the floor there).
      if (v.is_array() && v.size() == 2 && limits.floor_z) {
        r.p_WT = Vec3(number(v[0], k), number(v[1], k), *limits.floor_z + SimulationOptions{}.ball_radius);
      } else {
        if (v.is_array() && v.size() == 2) throw InputError(k, "[x, y] needs the robot's floor: give [x, y, z]");
        if (!v.is_array() || (v.size() != 3 && v.size() != 2))
          throw InputError(k, "must be [x, y] (on the floor) or [x, y, z]");
        r.p_WT = vec3(v, k);
      }
    }
    else if (k == "method") r.method = parse_enum(v, k, plan_method_from_string);
    else if (k == "budget_ms") {
      r.budget_ms = number(v, k);
      if (r.budget_ms < 0) throw InputError(k, "must be >= 0 (0: no clock)");
      if (r.budget_ms > limits.max_budget_ms)
        throw InputError(k, "must be at most " + std::to_string(static_cast<int>(limits.max_budget_ms)) + " ms");
    }
    else if (k == "pitch_band_deg") {
      if (v.is_null()) {
        r.pitch_band.reset();
        continue;
      }
      if (!v.is_array() || v.size() != 2) throw InputError(k, "must be [lo, hi] in degrees");
      const double lo = number(v[0], k), hi = number(v[1], k);
      if (!(lo >= 0 && hi < 90 && lo <= hi)) throw InputError(k, "must be [lo, hi] with 0 <= lo <= hi < 90");
      r.pitch_band = std::array<double, 2>{lo * kDeg, hi * kDeg};
    } else if (k == "release_window") {
      if (v.is_null()) {
        r.release_window.reset();
        continue;
      }
      if (!v.is_array() || v.size() != 2) throw InputError(k, "must be [lo, hi] line point indices");
      const int lo = static_cast<int>(integer(v[0], k, 0, 1'000'000)), hi = static_cast<int>(integer(v[1], k, 0, 1'000'000));
      if (lo > hi) throw InputError(k, "must have lo <= hi");
      r.release_window = std::array<int, 2>{lo, hi};
    }
    else if (k == "release_point") r.p_WR = v.is_null() ? std::optional<Vec3>() : std::optional<Vec3>(vec3(v, k));
    else if (k == "launch") r.launch = parse_enum(v, k, launch_mode_from_string);
    else if (k == "pitch_deg") r.pitch = v.is_null() ? std::optional<double>() : std::optional<double>(number(v, k) * kDeg);
    else if (k == "gravity") r.gravity = number(v, k);
    else if (k == "t_e") r.t_e = number(v, k);
    else if (k == "T_r") r.T_r = number(v, k);
    else if (k == "d") r.d = number(v, k);
    else if (k == "max_candidates") r.max_candidates = static_cast<int>(integer(v, k, 1, limits.max_candidates));
    else if (k == "solutions") r.solutions = static_cast<int>(integer(v, k, 1, limits.max_solutions));
    else if (k == "seed") {
      if (!v.is_number_unsigned() && !(v.is_number_integer() && v.get<long long>() >= 0))
        throw InputError(k, "must be a non-negative integer");
      r.seed = v.get<std::uint64_t>();
    } else if (k == "style") r.style = parse_enum(v, k, throw_style_from_string);
    else if (k == "entry") r.entry = parse_enum(v, k, entry_mode_from_string);
    else if (k == "release_index") r.release_index = static_cast<int>(integer(v, k, -1, 1'000'000));
    else if (k == "retarget") r.retarget = boolean(v, k);
    else if (k == "ball_mass") r.ball_mass = number(v, k);
    else if (k == "velocity_scale") r.velocity_scale = number(v, k);
    else if (k == "acceleration_scale") r.acceleration_scale = number(v, k);
    else if (k == "ik") {
      if (!v.is_object()) throw InputError(k, "must be an object");
      for (auto i = v.begin(); i != v.end(); ++i) {
        const std::string f = "ik." + i.key();
        if (i.key() == "method") r.ik.method = parse_enum(i.value(), f, ik_method_from_string);
        else if (i.key() == "gain") r.ik.gain = number(i.value(), f);
        else if (i.key() == "damping") r.ik.damping = number(i.value(), f);
        else if (i.key() == "max_iterations")
          r.ik.max_iterations = static_cast<int>(integer(i.value(), f, 1, limits.max_ik_iterations));
        else if (i.key() == "tolerance") r.ik.tolerance = number(i.value(), f);
        else if (i.key() == "max_step") r.ik.max_step = number(i.value(), f);
        else throw InputError(f, "unknown field");
      }
    } else if (k == "q_initial") {
      if (v.is_null()) {
        r.q_initial.resize(0);
        continue;
      }
      if (!v.is_object()) throw InputError(k, "must be an object {joint: rad}");
      r.q_initial = model.home_configuration();
      for (auto i = v.begin(); i != v.end(); ++i) {
        const auto qi = model.find_q(i.key());
        if (!qi) throw InputError("q_initial." + i.key(), "not a movable joint of the model");
        r.q_initial[*qi] = number(i.value(), "q_initial." + i.key());
      }
    } else {
      throw InputError(k, "unknown request field");
    }
  }
  if (r.T_r < limits.min_T_r) throw InputError("T_r", "must be at least " + std::to_string(limits.min_T_r) + " s");
  if (r.t_e / r.T_r > limits.max_line_points - 1)
    throw InputError("t_e", "gives " + std::to_string(std::lround(r.t_e / r.T_r) + 1) + " line points at T_r; at most " +
                                std::to_string(limits.max_line_points));
  return r;
}

json to_json(const ThrowRequest& r, const Model& model) {
  json q0 = json::object();
  for (int i = 0; i < model.nq() && i < r.q_initial.size(); ++i) q0[model.q_joint(i).name] = r.q_initial[i];
  return {{"method", to_string(r.method)},
          {"budget_ms", r.budget_ms},
          {"pitch_band_deg", r.pitch_band ? json::array({(*r.pitch_band)[0] / kDeg, (*r.pitch_band)[1] / kDeg}) : json()},
          {"release_window", r.release_window ? json::array({(*r.release_window)[0], (*r.release_window)[1]}) : json()},
          {"target", vec3_json(r.p_WT)},
          {"release_point", r.p_WR ? vec3_json(*r.p_WR) : json()},
          {"launch", to_string(r.launch)},
          {"pitch_deg", r.pitch ? json(*r.pitch / kDeg) : json()},
          {"gravity", r.gravity},
          {"t_e", r.t_e},
          {"T_r", r.T_r},
          {"d", r.d},
          {"ik",
           {{"method", to_string(r.ik.method)},
            {"gain", r.ik.gain},
            {"damping", r.ik.damping},
            {"max_iterations", r.ik.max_iterations},
            {"tolerance", r.ik.tolerance},
            {"max_step", r.ik.max_step}}},
          {"max_candidates", r.max_candidates},
          {"solutions", r.solutions},
          {"seed", r.seed},
          {"style", to_string(r.style)},
          {"entry", to_string(r.entry)},
          {"release_index", r.release_index},
          {"retarget", r.retarget},
          {"ball_mass", r.ball_mass},
          {"velocity_scale", r.velocity_scale},
          {"acceleration_scale", r.acceleration_scale},
          {"q_initial", r.q_initial.size() == 0 ? json() : q0}};
}

json to_json(const ThrowPlan& p, const Model& model) {
  const ThrowRequest& r = p.request;
  json rejected = json::object();
  for (std::size_t k = 0; k < p.rejected.size(); ++k) rejected[to_string(static_cast<RejectReason>(k))] = p.rejected[k];
  const ReleaseVelocity& V = p.release;
  json out = {{"status", to_string(p.status)},
              {"request", to_json(r, model)},
              {"model", model.name},
              {"model_hash", hash_to_hex(p.model_hash)},
              {"srm_key", hash_to_hex(p.srm_key)},
              {"srm_samples", p.srm_samples},
              {"release",
               {{"status", to_string(V.status)},
                {"speed", V.speed},
                {"pitch_deg", V.pitch / kDeg},
                {"yaw_deg", V.yaw / kDeg},
                {"V_W", vec3_json(V.V_W)},
                {"flight_time", V.flight_time},
                {"landing_per_percent_speed_m", V.sensitivity.per_percent_speed},
                {"landing_per_ms_timing_m", V.sensitivity.per_ms_timing},
                {"landing_per_deg_pitch_m", V.sensitivity.per_deg_pitch},
                {"landing_per_deg_yaw_m", V.sensitivity.per_deg_yaw}}},
              {"style_pool", p.style_pool},
              {"candidates_tried", p.candidates_tried},
              {"solutions_found", p.solutions_found},
              {"rejected", rejected},
              {"plan_ms", std::round(p.plan_seconds * 1e6) / 1e3},  // whole microseconds: round trips exactly
              {"stopped_by", p.stopped_by},
              {"why", p.why},
              {"capability",
               {{"best_speed", p.capability_best},
                {"tried", p.capability_tried},
                {"reached", p.capability_reached},
                {"line_speed_share", kExecutableLineSpeedShare}}},
              {"lines_optimised", p.lines_optimised},
              {"best_line_ratio", p.best_line_ratio},
              {"joints", p.joint_names},
              {"grasp_link", p.grasp_link},
              {"p_TP", vec3_json(p.p_TP)}};
  if (p.status != PlanStatus::kOk) return out;
  out["candidate"] = p.candidate;
  out["srm_sample"] = p.srm_sample;
  out["release_point_actual"] = vec3_json(p.p_WR_actual);
  out["landing_point"] = vec3_json(p.p_W_landing);
  out["landing_miss_m"] = p.landing_miss;
  out["line_start_step"] = p.line_start_step;
  out["release_step"] = p.release_step;
  out["release_time"] = p.t[static_cast<std::size_t>(p.release_step)];
  out["ik_iterations"] = p.ik_iterations;
  json line = json::array();
  for (std::size_t n = 0; n < p.line_W.size(); ++n)
    line.push_back({{"p_W", vec3_json(p.line_W[n])}, {"ik_residual", p.line_residual[n]}});
  out["line"] = line;
  json feas = json::array();
  for (const JointFeasibility& f : p.feasibility)
    feas.push_back({{"joint", f.name},
                    {"q_index", f.q_index},
                    {"peak_velocity", f.peak_velocity},
                    {"max_velocity", f.max_velocity},
                    {"velocity_ok", f.velocity_ok},
                    {"peak_velocity_step", f.peak_velocity_step},
                    {"peak_velocity_time", f.peak_velocity_step * r.T_r},
                    {"peak_acceleration", f.peak_acceleration},
                    {"max_acceleration", f.max_acceleration},
                    {"acceleration_ok", f.acceleration_ok},
                    {"peak_acceleration_step", f.peak_acceleration_step},
                    {"peak_acceleration_time", f.peak_acceleration_step * r.T_r},
                    {"peak_torque", f.peak_torque},
                    {"max_torque", f.max_torque},
                    {"torque_ok", f.torque_ok},
                    {"peak_torque_step", f.peak_torque_step},
                    {"peak_torque_time", f.peak_torque_step * r.T_r},
                    {"rms_torque", f.rms_torque},
                    {"continuous_torque", f.continuous_torque},
                    {"caps_acceleration", f.caps_acceleration},
                    {"velocity_ratio", f.velocity_ratio()},
                    {"acceleration_ratio", f.acceleration_ratio()},
                    {"torque_ratio", f.torque_ratio()},
                    {"ratio", f.ratio()}});
  out["feasibility"] = feas;
  out["feasible"] = p.feasible;
  out["limit_ratio"] = p.limit_ratio;
  out["executable"] = p.feasible;
  out["setup_plus_velocity_s"] = p.setup_seconds;
  json traj = json::array();
  for (std::size_t k = 0; k < p.q.size(); ++k) {
    json q = json::array();
    for (int qi : p.chain_q) q.push_back(p.q[k][qi]);
    traj.push_back({{"t", p.t[k]}, {"phase", to_string(p.phase[k])}, {"q", q}});
  }
  out["trajectory"] = traj;
  return out;
}

ThrowPlan throw_plan_from_json(const json& j, const Model& model) {
  if (!j.is_object()) throw InputError("plan", "must be a JSON object");
  ThrowPlan p;
  p.status = plan_status_from_string(text(at(j, "status"), "plan.status"));
  ThrowRequest base;
  base.q_initial = VecX::Zero(model.nq());
  p.request = throw_request_from_json(at(j, "request"), model, base);
  if (text(at(j, "model_hash"), "plan.model_hash") != hash_to_hex(model.hash()))
    throw InputError("plan.model_hash", "the plan was made for another model (another URDF, or the same one held at another root link: --root)");
  p.model_hash = model.hash();
  p.srm_key = std::stoull(text(at(j, "srm_key"), "plan.srm_key"), nullptr, 16);
  p.srm_samples = static_cast<std::size_t>(integer(at(j, "srm_samples"), "plan.srm_samples", 0, 1LL << 40));
  const json& rel = at(j, "release");
  p.release.status = release_status_from_string(text(at(rel, "status"), "release.status"));
  p.release.speed = number(at(rel, "speed"), "release.speed");
  p.release.pitch = number(at(rel, "pitch_deg"), "release.pitch_deg") * kDeg;
  p.release.yaw = number(at(rel, "yaw_deg"), "release.yaw_deg") * kDeg;
  p.release.V_W = vec3(at(rel, "V_W"), "release.V_W");
  p.release.flight_time = number(at(rel, "flight_time"), "release.flight_time");
  p.release.sensitivity.per_percent_speed = number(at(rel, "landing_per_percent_speed_m"), "release");
  p.release.sensitivity.per_ms_timing = number(at(rel, "landing_per_ms_timing_m"), "release");
  p.release.sensitivity.per_deg_pitch = number(at(rel, "landing_per_deg_pitch_m"), "release");
  p.release.sensitivity.per_deg_yaw = number(at(rel, "landing_per_deg_yaw_m"), "release");
  p.style_pool = static_cast<std::size_t>(integer(at(j, "style_pool"), "plan.style_pool", 0, 1LL << 40));
  p.candidates_tried = static_cast<int>(integer(at(j, "candidates_tried"), "plan.candidates_tried", 0, 1 << 30));
  p.solutions_found = static_cast<int>(integer(at(j, "solutions_found"), "plan.solutions_found", 0, 1 << 30));
  const json& rejected = at(j, "rejected");
  for (std::size_t k = 0; k < p.rejected.size(); ++k) {
    const auto it = rejected.find(to_string(static_cast<RejectReason>(k)));
    if (it != rejected.end()) p.rejected[k] = static_cast<int>(integer(*it, "plan.rejected", 0, 1 << 30));
  }
  p.plan_seconds = number(at(j, "plan_ms"), "plan.plan_ms") * 1e-3;
  if (const auto it = j.find("stopped_by"); it != j.end()) p.stopped_by = text(*it, "plan.stopped_by");
  if (const auto it = j.find("why"); it != j.end()) p.why = text(*it, "plan.why");
  if (const auto it = j.find("capability"); it != j.end() && it->is_object()) {
    p.capability_best = number(at(*it, "best_speed"), "plan.capability.best_speed");
    p.capability_tried = static_cast<int>(integer(at(*it, "tried"), "plan.capability.tried", 0, 1 << 30));
    p.capability_reached = static_cast<int>(integer(at(*it, "reached"), "plan.capability.reached", 0, 1 << 30));
  }
  if (const auto it = j.find("lines_optimised"); it != j.end())
    p.lines_optimised = static_cast<int>(integer(*it, "plan.lines_optimised", 0, 1 << 30));
  if (const auto it = j.find("best_line_ratio"); it != j.end()) p.best_line_ratio = number(*it, "plan.best_line_ratio");
  for (const json& n : at(j, "joints")) {
    const std::string name = text(n, "plan.joints");
    const auto qi = model.find_q(name);
    if (!qi) throw InputError("plan.joints", "'" + name + "' is not a movable joint of the model");
    p.joint_names.push_back(name);
    p.chain_q.push_back(*qi);
  }
  p.grasp_link = text(at(j, "grasp_link"), "plan.grasp_link");
  if (!model.find_link(p.grasp_link)) throw InputError("plan.grasp_link", "not a link of the model");
  p.p_TP = vec3(at(j, "p_TP"), "plan.p_TP");
  if (p.status != PlanStatus::kOk) return p;

  if (p.request.q_initial.size() != model.nq())
    throw InputError("plan.request.q_initial", "must list every movable joint");
  p.candidate = static_cast<int>(integer(at(j, "candidate"), "plan.candidate", 0, 1 << 30));
  p.srm_sample = static_cast<std::uint32_t>(integer(at(j, "srm_sample"), "plan.srm_sample", 0, 0xffffffffLL));
  p.p_WR_actual = vec3(at(j, "release_point_actual"), "plan.release_point_actual");
  p.p_W_landing = vec3(at(j, "landing_point"), "plan.landing_point");
  p.landing_miss = number(at(j, "landing_miss_m"), "plan.landing_miss_m");
  p.ik_iterations = static_cast<int>(integer(at(j, "ik_iterations"), "plan.ik_iterations", 0, 1LL << 30));
  for (const json& pt : at(j, "line")) {
    p.line_W.push_back(vec3(at(pt, "p_W"), "plan.line.p_W"));
    p.line_residual.push_back(number(at(pt, "ik_residual"), "plan.line.ik_residual"));
  }
  for (const json& f : at(j, "feasibility")) {
    JointFeasibility jf;
    jf.name = text(at(f, "joint"), "feasibility.joint");
    jf.q_index = static_cast<int>(integer(at(f, "q_index"), "feasibility.q_index", 0, model.nq() - 1));
    jf.peak_velocity = number(at(f, "peak_velocity"), "feasibility.peak_velocity");
    jf.max_velocity = number(at(f, "max_velocity"), "feasibility.max_velocity");
    jf.velocity_ok = boolean(at(f, "velocity_ok"), "feasibility.velocity_ok");
    jf.peak_velocity_step = static_cast<int>(integer(at(f, "peak_velocity_step"), "feasibility", -1, 1 << 30));
    jf.peak_acceleration = number(at(f, "peak_acceleration"), "feasibility.peak_acceleration");
    jf.max_acceleration = number(at(f, "max_acceleration"), "feasibility.max_acceleration");
    jf.acceleration_ok = boolean(at(f, "acceleration_ok"), "feasibility.acceleration_ok");
    jf.peak_acceleration_step = static_cast<int>(integer(at(f, "peak_acceleration_step"), "feasibility", -1, 1 << 30));
    jf.peak_torque = number(at(f, "peak_torque"), "feasibility.peak_torque");
    jf.max_torque = number(at(f, "max_torque"), "feasibility.max_torque");
    jf.torque_ok = boolean(at(f, "torque_ok"), "feasibility.torque_ok");
    jf.peak_torque_step = static_cast<int>(integer(at(f, "peak_torque_step"), "feasibility", -1, 1 << 30));
    if (const auto it = f.find("rms_torque"); it != f.end()) jf.rms_torque = number(*it, "feasibility.rms_torque");
    if (const auto it = f.find("continuous_torque"); it != f.end())
      jf.continuous_torque = number(*it, "feasibility.continuous_torque");
    if (const auto it = f.find("caps_acceleration"); it != f.end())
      jf.caps_acceleration = number(*it, "feasibility.caps_acceleration");
    p.feasibility.push_back(std::move(jf));
  }
  p.feasible = boolean(at(j, "feasible"), "plan.feasible");
  p.limit_ratio = number(at(j, "limit_ratio"), "plan.limit_ratio");
  if (const auto it = j.find("setup_plus_velocity_s"); it != j.end()) p.setup_seconds = number(*it, "plan.setup_plus_velocity_s");
  for (const json& row : at(j, "trajectory")) {
    p.t.push_back(number(at(row, "t"), "trajectory.t"));
    p.phase.push_back(phase_from_string(text(at(row, "phase"), "trajectory.phase")));
    const json& q = at(row, "q");
    if (!q.is_array() || q.size() != p.chain_q.size())
      throw InputError("plan.trajectory.q", "needs one value per chain joint");
    VecX full = p.request.q_initial;
    for (std::size_t k = 0; k < p.chain_q.size(); ++k) full[p.chain_q[k]] = number(q[k], "trajectory.q");
    p.q.push_back(std::move(full));
  }
  p.line_start_step = static_cast<int>(integer(at(j, "line_start_step"), "plan.line_start_step", 0, 1 << 30));
  p.release_step = static_cast<int>(integer(at(j, "release_step"), "plan.release_step", 0, 1 << 30));
  const std::size_t line_end = static_cast<std::size_t>(p.line_start_step) + p.line_W.size();
  if (p.q.empty() || static_cast<std::size_t>(p.release_step) >= p.q.size() || line_end > p.q.size())
    throw InputError("plan.trajectory", "shorter than its line / release step");
  for (std::size_t n = 0; n < p.line_W.size(); ++n) p.line_q.push_back(p.q[static_cast<std::size_t>(p.line_start_step) + n]);
  return p;
}

std::string trajectory_csv(const ThrowPlan& p) {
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

CommandTrajectory command_trajectory(const ThrowPlan& p) {
  if (p.status != PlanStatus::kOk || p.q.empty()) throw InputError("plan", "has no trajectory (status " + std::string(to_string(p.status)) + ")");
  if (p.p_TP.norm() > 1e-12) throw InputError("plan", "the ball point must be the grasp link's origin");
  CommandTrajectory tr;
  tr.T_r = p.request.T_r;
  tr.joint_names = p.joint_names;
  for (const VecX& q : p.q) {
    VecX c(static_cast<Eigen::Index>(p.chain_q.size()));
    for (std::size_t k = 0; k < p.chain_q.size(); ++k) c[static_cast<Eigen::Index>(k)] = q[p.chain_q[k]];
    tr.q.push_back(std::move(c));
  }
  tr.q_rest = p.request.q_initial;
  tr.release_index = p.release_step;
  tr.planned_release_p_W = p.p_WR_actual;
  tr.planned_release_v_W = p.release.V_W;
  tr.target_W = p.request.p_WT;
  tr.grasp_link = p.grasp_link;
  return tr;
}

nlohmann::ordered_json simulation_options_json(const SimulationOptions& o) {
  return {{"dt", o.dt},
          {"interpolation", to_string(o.interpolation)},
          {"bandwidth_hz", o.bandwidth_hz},
          {"damping_ratio", o.damping_ratio},
          {"feedforward", to_string(o.feedforward)},
          {"ideal", o.ideal},
          {"armature", o.armature},
          {"shutdown", o.shutdown},
          {"implicit_velocity_loop", o.implicit_velocity_loop},
          {"drag_coefficient", o.drag_coefficient},
          {"ball_radius", o.ball_radius},
          {"ball_mass", o.ball_mass},
          {"floor_z", o.floor_z}};
}

nlohmann::ordered_json monte_carlo_json(const MonteCarloResult& result, const MonteCarloOptions& options) {
  nlohmann::ordered_json j = nlohmann::ordered_json::parse(to_json(result, -1));
  j["seed"] = options.seed;
  j["release_jitter_s"] = options.release_jitter_s;
  j["tracking_noise_rad"] = options.tracking_noise_rad;
  j["gain_jitter"] = options.gain_jitter;
  j["mass_jitter"] = options.mass_jitter;
  return j;
}

}  // namespace throwmap

// JSON and CSV of the throw simulation (field list: docs/simulation.md).
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "throwmap/error.hpp"
#include "throwmap/throw_simulation.hpp"

namespace throwmap {

namespace {

using json = nlohmann::ordered_json;

// Non-finite numbers become null (JSON has no NaN).
json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
json vec(const Vec3& v) { return json::array({num(v.x()), num(v.y()), num(v.z())}); }
json vec(const VecX& v) {
  json a = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(num(v[i]));
  return a;
}

// Numbers read back; null stands for NaN (a non-finite command reaches the simulator,
// which reports it as a status).
double read_number(const json& j, const std::string& field) {
  if (j.is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!j.is_number()) throw InputError(field, "must be a number");
  return j.get<double>();
}

VecX read_vector(const json& j, const std::string& field) {
  if (!j.is_array()) throw InputError(field, "must be an array of numbers");
  VecX v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = read_number(j[i], field + "[" + std::to_string(i) + "]");
  return v;
}

Vec3 read_vec3(const json& j, const std::string& field) {
  const VecX v = read_vector(j, field);
  if (v.size() != 3) throw InputError(field, "must have three numbers [x, y, z]");
  return v;
}

json event_json(const LimitEvent& e) {
  return json{{"joint", e.joint},         {"q_index", e.q_index}, {"t_start", e.t_start},
              {"t_end", e.t_end},         {"t_peak", e.t_peak},   {"tick", e.tick},
              {"peak_demand", num(e.peak_demand)}, {"limit", num(e.limit)}};
}

json shutdown_json(const Shutdown& e) {
  return json{{"joint", e.joint},
              {"q_index", e.q_index},
              {"t", e.t},
              {"demand", num(e.demand)},
              {"threshold", num(e.threshold)}};
}

}  // namespace

CommandTrajectory command_trajectory_from_json(const std::string& text) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("plan", std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object()) throw InputError("plan", "expected a JSON object");
  const json* j = &root;
  for (const char* key : {"trajectory", "plan"})
    if (root.contains(key) && root[key].is_object()) {
      j = &root[key];
      break;
    }
  CommandTrajectory tr;
  if (!j->contains("T_r")) throw InputError("T_r", "missing (command period in seconds)");
  tr.T_r = read_number((*j)["T_r"], "T_r");
  if (j->contains("joints")) {
    const json& names = (*j)["joints"];
    if (!names.is_array()) throw InputError("joints", "must be an array of joint names");
    for (const json& n : names) {
      if (!n.is_string()) throw InputError("joints", "must be an array of joint names");
      tr.joint_names.push_back(n.get<std::string>());
    }
  }
  if (!j->contains("q")) throw InputError("q", "missing (the commands, one row per tick)");
  const json& rows = (*j)["q"];
  if (!rows.is_array()) throw InputError("q", "must be an array of rows");
  for (std::size_t k = 0; k < rows.size(); ++k) tr.q.push_back(read_vector(rows[k], "q[" + std::to_string(k) + "]"));
  if (j->contains("q_rest")) tr.q_rest = read_vector((*j)["q_rest"], "q_rest");
  for (const char* key : {"release_index", "release_step"})
    if (j->contains(key)) {
      const json& r = (*j)[key];
      if (!r.is_number_integer()) throw InputError(key, "must be an integer tick");
      tr.release_index = r.get<int>();
      break;
    }
  if (j->contains("release")) {
    const json& r = (*j)["release"];
    if (!r.is_object()) throw InputError("release", "must be an object {\"p\": [..], \"v\": [..]}");
    if (r.contains("p")) tr.planned_release_p_W = read_vec3(r["p"], "release.p");
    if (r.contains("v")) tr.planned_release_v_W = read_vec3(r["v"], "release.v");
  }
  if (j->contains("target")) tr.target_W = read_vec3((*j)["target"], "target");
  if (j->contains("grasp_link")) {
    if (!(*j)["grasp_link"].is_string()) throw InputError("grasp_link", "must be a link name");
    tr.grasp_link = (*j)["grasp_link"].get<std::string>();
  }
  return tr;
}

std::string to_json(const CommandTrajectory& tr) {
  json j;
  j["T_r"] = tr.T_r;
  j["joints"] = tr.joint_names;
  json rows = json::array();
  for (const VecX& q : tr.q) rows.push_back(vec(q));
  j["q"] = rows;
  if (tr.q_rest.size() != 0) j["q_rest"] = vec(tr.q_rest);
  j["release_index"] = tr.release_index;
  j["release"] = json{{"p", vec(tr.planned_release_p_W)}, {"v", vec(tr.planned_release_v_W)}};
  j["target"] = vec(tr.target_W);
  j["grasp_link"] = tr.grasp_link;
  return j.dump(1);
}

std::string to_json(const SimulationResult& r, bool with_series, int indent) {
  json j;
  j["status"] = to_string(r.status);
  if (!r.message.empty()) j["message"] = r.message;
  j["t_end"] = r.t_end;
  j["steps"] = r.steps;
  j["dt"] = r.dt;
  j["wall_seconds"] = r.wall_seconds;
  j["real_time_factor"] = r.real_time_factor;
  json gains = json::object();
  for (const JointSeries& s : r.joints) {
    gains[s.name] = json{{"kp", num(r.kp[s.q_index])}, {"kd", num(r.kd[s.q_index])}};
    if (r.armature.size() == r.kp.size()) gains[s.name]["armature"] = num(r.armature[s.q_index]);
  }
  j["gains"] = gains;
  j["release"] = json{{"released", r.released},
                      {"t", r.t_release},
                      {"p", vec(r.release_p_W)},
                      {"v", vec(r.release_v_W)},
                      {"speed", r.release_v_W.norm()},
                      {"planned_p", vec(r.planned_release_p_W)},
                      {"planned_v", vec(r.planned_release_v_W)},
                      {"p_error", vec(r.release_p_error)},
                      {"v_error", vec(r.release_v_error)},
                      {"p_error_norm", num(r.release_p_error.norm())},
                      {"v_error_norm", num(r.release_v_error.norm())}};
  j["landing"] = json{{"landed", r.landed},
                      {"t", r.t_landing},
                      {"p", vec(r.landing_p_W)},
                      {"target", vec(r.target_W)},
                      {"error", r.landed ? num(r.landing_error) : json(nullptr)},
                      {"ballistic_from_achieved_release", vec(r.ballistic_landing_achieved_W)},
                      {"ballistic_from_planned_release", vec(r.ballistic_landing_planned_W)}};
  j["target_plane"] = json{{"crossed", r.target_plane_crossed},
                           {"extrapolated", r.target_plane_extrapolated},
                           {"t", r.target_plane_crossed ? json(r.t_target_plane) : json(nullptr)},
                           {"p", r.target_plane_crossed ? vec(r.target_plane_p_W) : json(nullptr)},
                           {"error", r.target_plane_crossed ? num(r.target_plane_error) : json(nullptr)}};
  json te = json::array(), ve = json::array();
  for (const LimitEvent& e : r.torque_events) te.push_back(event_json(e));
  for (const LimitEvent& e : r.velocity_events) ve.push_back(event_json(e));
  j["torque_events"] = te;
  j["velocity_events"] = ve;
  json sd = json::array();
  for (const Shutdown& e : r.shutdowns) sd.push_back(shutdown_json(e));
  j["shutdowns"] = sd;
  j["reaction"] = json{{"robot_mass", r.robot_mass},
                       {"peak_horizontal_force", r.peak_horizontal_force},
                       {"peak_moment", r.peak_moment},
                       {"peak_cop_offset", r.peak_cop_offset},
                       {"support_known", r.support_known},
                       {"support_min", vec(r.support_min_W)},
                       {"support_max", vec(r.support_max_W)},
                       {"cop_left_support", r.cop_left_support}};
  json path = json::array();
  for (std::size_t i = 0; i < r.ball_t.size(); ++i)
    path.push_back(json::array({r.ball_t[i], num(r.ball_p_W[i].x()), num(r.ball_p_W[i].y()), num(r.ball_p_W[i].z())}));
  j["ball_path"] = path;
  if (with_series) {
    json s;
    s["t"] = r.t;
    json joints = json::array();
    for (const JointSeries& js : r.joints)
      joints.push_back(json{{"name", js.name},       {"q_cmd", js.q_cmd}, {"q", js.q},
                            {"qd_cmd", js.qd_cmd},   {"qd", js.qd},       {"qdd_cmd", js.qdd_cmd},
                            {"qdd", js.qdd},         {"tau", js.tau},     {"tau_demand", js.tau_demand}});
    s["joints"] = joints;
    json com = json::array(), F = json::array(), M = json::array(), cop = json::array(), ball = json::array();
    for (std::size_t i = 0; i < r.t.size(); ++i) {
      if (i < r.ball_W.size()) ball.push_back(vec(r.ball_W[i]));
      com.push_back(vec(r.com_W[i]));
      F.push_back(vec(r.base_force_W[i]));
      M.push_back(vec(r.base_moment_W[i]));
      cop.push_back(vec(r.cop_W[i]));
    }
    s["com"] = com;
    s["base_force"] = F;
    s["base_moment"] = M;
    s["cop"] = cop;
    s["ball"] = ball;
    s["energy"] = r.energy;
    s["actuator_work"] = r.actuator_work;
    j["series"] = s;
  }
  return j.dump(indent);
}

std::string to_json(const MonteCarloResult& r, int indent) {
  json j;
  j["runs"] = r.runs.size();
  j["landed"] = r.landed;
  j["mean_landing"] = vec(r.mean_landing_W);
  j["std_x"] = r.std_x;
  j["std_y"] = r.std_y;
  j["cep50"] = r.cep50;
  j["mean_error"] = r.mean_error;
  j["rms_error"] = r.rms_error;
  j["median_error"] = r.median_error;
  j["max_error"] = r.max_error;
  j["runs_with_torque_events"] = r.runs_with_torque_events;
  j["runs_with_shutdown"] = r.runs_with_shutdown;
  j["shutdown_rate"] = r.shutdown_rate;
  json counts = json::object();
  for (const JointCount& c : r.shutdown_counts) counts[c.joint] = c.runs;
  j["shutdown_counts"] = counts;
  j["target_plane_crossed"] = r.target_plane_crossed;
  j["median_target_plane_error"] = r.median_target_plane_error;
  j["max_target_plane_error"] = r.max_target_plane_error;
  j["wall_seconds"] = r.wall_seconds;
  json runs = json::array();
  for (const MonteCarloRun& run : r.runs) {
    json sd = json::array();
    for (const Shutdown& e : run.shutdowns) sd.push_back(shutdown_json(e));
    runs.push_back(json{{"status", to_string(run.status)},
                        {"release_delay", run.release_delay},
                        {"landing", vec(run.landing_p_W)},
                        {"error", num(run.landing_error)},
                        {"target_plane_error", run.target_plane_crossed ? num(run.target_plane_error) : json(nullptr)},
                        {"torque_events", run.torque_events},
                        {"shutdowns", sd}});
  }
  j["samples"] = runs;
  return j.dump(indent);
}

std::string time_series_csv(const SimulationResult& r) {
  std::ostringstream out;
  out << std::setprecision(9);
  out << "t";
  for (const JointSeries& s : r.joints)
    for (const char* c : {"q_cmd", "q", "qd_cmd", "qd", "qdd_cmd", "qdd", "tau", "tau_demand"}) out << ',' << s.name << '.' << c;
  out << ",com_x,com_y,com_z,base_fx,base_fy,base_fz,base_mx,base_my,base_mz,cop_x,cop_y,ball_x,ball_y,ball_z,energy,"
         "actuator_work\n";
  auto put = [&out](double v) {
    out << ',';
    if (std::isfinite(v)) out << v;
  };
  for (std::size_t i = 0; i < r.t.size(); ++i) {
    out << r.t[i];
    for (const JointSeries& s : r.joints)
      for (const std::vector<double>* c : {&s.q_cmd, &s.q, &s.qd_cmd, &s.qd, &s.qdd_cmd, &s.qdd, &s.tau, &s.tau_demand})
        put((*c)[i]);
    for (const Vec3* v : {&r.com_W[i], &r.base_force_W[i], &r.base_moment_W[i]})
      for (int k = 0; k < 3; ++k) put((*v)[k]);
    put(r.cop_W[i].x());
    put(r.cop_W[i].y());
    for (int k = 0; k < 3; ++k) put(r.ball_W[i][k]);
    put(r.energy[i]);
    put(r.actuator_work[i]);
    out << '\n';
  }
  return out.str();
}

}  // namespace throwmap

#include "throwmap/render/simulation_track.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "throwmap/error.hpp"

namespace throwmap::render {

using nlohmann::json;

const SimulationTrack::Joint* SimulationTrack::find(const std::string& name) const {
  for (const Joint& j : joints)
    if (j.name == name) return &j;
  return nullptr;
}

std::size_t SimulationTrack::index_at(double t_s) const {
  if (t.empty()) return 0;
  const auto it = std::lower_bound(t.begin(), t.end(), t_s);
  return std::min(static_cast<std::size_t>(it - t.begin()), t.size() - 1);
}

VecX SimulationTrack::configuration_at(double t_s, const Model& model, const VecX& base) const {
  VecX q = base;
  for (const auto& [name, v] : q_rest)
    if (const auto qi = model.find_q(name)) q[*qi] = v;
  const std::size_t i = index_at(t_s);
  for (const Joint& j : joints)
    if (const auto qi = model.find_q(j.name); qi && i < j.q.size() && std::isfinite(j.q[i])) q[*qi] = j.q[i];
  return q;
}

SimulationTrack simulation_track_from_result(const SimulationResult& r) {
  SimulationTrack s;
  s.t = r.t;
  for (const JointSeries& js : r.joints) s.joints.push_back({js.name, js.q_cmd, js.q, js.qd_cmd, js.qd, js.qdd_cmd, js.qdd});
  s.ball_t = r.ball_t;
  s.ball_p_W = r.ball_p_W;
  s.released = r.released;
  s.t_release = r.t_release;
  s.landed = r.landed;
  s.landing_p_W = r.landing_p_W;
  s.target_W = r.target_W;
  return s;
}

namespace {

// JSON writes non-finite numbers as null: read them back as NaN.
std::vector<double> series(const json& obj, const char* key, const std::string& where, std::size_t n) {
  const auto it = obj.find(key);
  if (it == obj.end() || !it->is_array()) throw InputError(where + "." + key, "missing or not an array");
  if (it->size() != n) throw InputError(where + "." + key, "has " + std::to_string(it->size()) + " values for " +
                                                               std::to_string(n) + " times");
  std::vector<double> v;
  v.reserve(n);
  for (const auto& x : *it) v.push_back(x.is_number() ? x.get<double>() : std::nan(""));
  return v;
}

Vec3 vec3_or_nan(const json& j) {
  if (!j.is_array() || j.size() != 3) return Vec3::Constant(std::nan(""));
  Vec3 v;
  for (int i = 0; i < 3; ++i) v[i] = j[static_cast<std::size_t>(i)].is_number() ? j[static_cast<std::size_t>(i)].get<double>() : std::nan("");
  return v;
}

}  // namespace

SimulationTrack simulation_track_from_json(const std::string& text) {
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {
    throw InputError("simulation", std::string("not valid JSON: ") + e.what());
  }
  if (!root.is_object() || !root.contains("status")) throw InputError("simulation", "not a simulation result");
  SimulationTrack s;
  if (const auto it = root.find("release"); it != root.end() && it->is_object()) {
    s.released = it->value("released", false);
    s.t_release = (*it)["t"].is_number() ? (*it)["t"].get<double>() : 0.0;
  }
  if (const auto it = root.find("landing"); it != root.end() && it->is_object()) {
    s.landed = it->value("landed", false);
    s.landing_p_W = vec3_or_nan((*it)["p"]);
    s.target_W = vec3_or_nan((*it)["target"]);
  }
  if (const auto it = root.find("q_rest"); it != root.end() && it->is_object())
    for (const auto& [name, v] : it->items())
      if (v.is_number()) s.q_rest[name] = v.get<double>();
  if (const auto it = root.find("ball_path"); it != root.end() && it->is_array())
    for (const auto& row : *it) {
      if (!row.is_array() || row.size() != 4 || !row[0].is_number()) throw InputError("ball_path", "rows must be [t, x, y, z]");
      s.ball_t.push_back(row[0].get<double>());
      s.ball_p_W.push_back(vec3_or_nan(json::array({row[1], row[2], row[3]})));
    }
  if (const auto it = root.find("series"); it != root.end() && it->is_object()) {
    const json& t = (*it)["t"];
    if (!t.is_array()) throw InputError("series.t", "missing or not an array");
    for (const auto& x : t) {
      if (!x.is_number()) throw InputError("series.t", "must be numbers");
      s.t.push_back(x.get<double>());
    }
    const json& joints = (*it)["joints"];
    if (!joints.is_array()) throw InputError("series.joints", "missing or not an array");
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const std::string where = "series.joints[" + std::to_string(k) + "]";
      const json& j = joints[k];
      if (!j.is_object() || !j.contains("name") || !j["name"].is_string()) throw InputError(where, "needs a name");
      const std::size_t n = s.t.size();
      s.joints.push_back({j["name"].get<std::string>(), series(j, "q_cmd", where, n), series(j, "q", where, n),
                          series(j, "qd_cmd", where, n), series(j, "qd", where, n), series(j, "qdd_cmd", where, n),
                          series(j, "qdd", where, n)});
    }
  }
  return s;
}

}  // namespace throwmap::render

#include "throwmap/actuator_limits.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "throwmap/error.hpp"

namespace throwmap {

VecX ActuatorLimits::armature() const {
  VecX a = VecX::Zero(max_velocity.size());
  for (Eigen::Index i = 0; i < a.size(); ++i)
    if (i < rotor_inertia.size() && i < reduction.size()) a[i] = rotor_inertia[i] * reduction[i] * reduction[i];
  return a;
}

ActuatorLimits urdf_actuator_limits(const Model& model) {
  const int n = model.nq();
  ActuatorLimits a;
  a.max_velocity = VecX::Zero(n);
  a.max_torque = VecX::Zero(n);
  a.continuous_torque = VecX::Zero(n);
  a.reduction = VecX::Zero(n);
  a.rotor_inertia = VecX::Zero(n);
  a.shutdown_torque = VecX::Zero(n);
  a.caps.max_velocity = VecX::Zero(n);
  a.caps.max_acceleration = VecX::Zero(n);
  a.source.assign(static_cast<std::size_t>(n), "urdf");
  for (int i = 0; i < n; ++i) {
    a.max_velocity[i] = model.q_joint(i).max_velocity;
    a.max_torque[i] = model.q_joint(i).max_effort;
  }
  return a;
}

ActuatorLimits load_actuator_limits(const Model& model, const std::filesystem::path& sidecar) {
  std::ifstream in(sidecar);
  if (!in) throw InputError(sidecar.string(), "cannot open actuator limits");
  nlohmann::json j;
  try {
    in >> j;
  } catch (const nlohmann::json::exception& e) {
    throw InputError(sidecar.string(), std::string("not valid JSON: ") + e.what());
  }
  ActuatorLimits a = actuator_limits_from_json(model, j, sidecar.string());
  a.sidecar_path = sidecar.string();
  return a;
}

ActuatorLimits actuator_limits_from_json(const Model& model, const nlohmann::json& j, const std::string& where_from) {
  if (!j.is_object()) throw InputError(where_from, "must be a JSON object");
  const nlohmann::json& joints = j.contains("joints") ? j["joints"] : j;
  if (!joints.is_object()) throw InputError(where_from + " joints", "must be an object");
  ActuatorLimits a = urdf_actuator_limits(model);
  auto number = [&](const nlohmann::json& v, const std::string& where) {
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
      throw InputError(where_from + " " + where, "must be a finite number >= 0");
    return v.get<double>();
  };
  if (j.contains("shutdown_window_s")) a.shutdown_window_s = number(j["shutdown_window_s"], "shutdown_window_s");
  if (j.contains("caps_profile") && j["caps_profile"].is_object()) {
    const auto& c = j["caps_profile"];
    if (c.contains("name") && c["name"].is_string()) a.caps.name = c["name"].get<std::string>();
    if (c.contains("source") && c["source"].is_string()) a.caps.source = c["source"].get<std::string>();
  }
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    if (!it.value().is_object()) continue;  // notes such as "left_arm": "mirror ..."
    const auto qi = model.find_q(it.key());
    if (!qi) {
      a.unmatched.push_back(it.key());
      continue;
    }
    auto take = [&](const char* key, VecX& dst) {
      if (!it.value().contains(key)) return false;
      dst[*qi] = number(it.value()[key], it.key() + "." + key);
      return true;
    };
    const bool v = take("max_velocity_rad_s", a.max_velocity);
    const bool acc = take("max_acceleration_rad_s2", a.caps.max_acceleration);
    const bool t = take("max_torque_Nm", a.max_torque);
    take("continuous_torque_Nm", a.continuous_torque);
    take("reduction", a.reduction);
    take("rotor_inertia_kgm2", a.rotor_inertia);
    take("shutdown_torque_Nm", a.shutdown_torque);
    if (!take("cap_velocity_rad_s", a.caps.max_velocity) && acc) a.caps.max_velocity[*qi] = a.max_velocity[*qi];
    auto& src = a.source[static_cast<std::size_t>(*qi)];
    src = (v && t) ? "actuators.json" : (acc || v || t) ? "urdf+actuators.json" : "urdf";
  }
  return a;
}

std::filesystem::path default_actuators_path(const Model& model) {
  return std::filesystem::path(model.source_path).parent_path() / "actuators.json";
}

ActuatorLimits default_actuator_limits(const Model& model) {
  const auto p = default_actuators_path(model);
  if (!model.source_path.empty() && std::filesystem::exists(p)) return load_actuator_limits(model, p);
  return urdf_actuator_limits(model);
}

}  // namespace throwmap

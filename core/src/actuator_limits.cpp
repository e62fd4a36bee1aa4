#include "throwmap/actuator_limits.hpp"

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>

#include "throwmap/error.hpp"

namespace throwmap {

ActuatorLimits urdf_actuator_limits(const Model& model) {
  const int n = model.nq();
  ActuatorLimits a;
  a.max_velocity = VecX::Zero(n);
  a.max_acceleration = VecX::Zero(n);
  a.max_torque = VecX::Zero(n);
  a.reduction = VecX::Zero(n);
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
  if (!j.is_object()) throw InputError(sidecar.string(), "must be a JSON object");
  const nlohmann::json& joints = j.contains("joints") ? j["joints"] : j;
  if (!joints.is_object()) throw InputError(sidecar.string() + " joints", "must be an object");
  ActuatorLimits a = urdf_actuator_limits(model);
  a.sidecar_path = sidecar.string();
  for (auto it = joints.begin(); it != joints.end(); ++it) {
    if (!it.value().is_object()) continue;  // notes such as "left_arm": "mirror ..."
    const auto qi = model.find_q(it.key());
    if (!qi) {
      a.unmatched.push_back(it.key());
      continue;
    }
    auto take = [&](const char* key, VecX& dst) {
      if (!it.value().contains(key)) return false;
      const auto& v = it.value()[key];
      if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < 0)
        throw InputError(sidecar.string() + " " + it.key() + "." + key, "must be a finite number >= 0");
      dst[*qi] = v.get<double>();
      return true;
    };
    const bool v = take("max_velocity_rad_s", a.max_velocity);
    const bool acc = take("max_acceleration_rad_s2", a.max_acceleration);
    const bool t = take("max_torque_Nm", a.max_torque);
    take("reduction", a.reduction);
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

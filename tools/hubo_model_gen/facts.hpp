// Reading numbers out of the published facts JSON.
#pragma once

#include <nlohmann/json.hpp>

#include "vec3.hpp"

namespace genmodel {

inline Vec3 vec3_of(const nlohmann::json& j) { return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()}; }

}  // namespace genmodel

// Locale-independent, fixed number formatting (std::to_chars) so the output is bit-for-bit
// reproducible.
#pragma once

#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>
#include <system_error>

#include "vec3.hpp"

namespace genmodel {

// Shortest text that reads back to exactly `v` (used for numbers copied from the facts and
// for angles). -0 prints as 0.
inline std::string exact(double v) {
  if (!std::isfinite(v)) throw std::runtime_error("non-finite number in output");
  if (v == 0.0) v = 0.0;
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  if (res.ec != std::errc()) throw std::runtime_error("to_chars failed");
  return std::string(buf, res.ptr);
}

// 12 significant digits, for derived quantities (differences of published 6-7 decimal
// coordinates, computed inertias): removes binary noise such as 0.0795 - 1e-17 while
// keeping far more digits than the inputs have. |v| < 1e-15 is rounding noise of a true
// zero (no length or inertia in this model is that small) and prints as 0.
inline std::string derived(double v) {
  if (!std::isfinite(v)) throw std::runtime_error("non-finite number in output");
  if (std::abs(v) < 1e-15) v = 0.0;
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 12);
  if (res.ec != std::errc()) throw std::runtime_error("to_chars failed");
  return std::string(buf, res.ptr);
}

inline std::string derived3(const Vec3& v) { return derived(v.x) + " " + derived(v.y) + " " + derived(v.z); }
inline std::string exact3(const Vec3& v) { return exact(v.x) + " " + exact(v.y) + " " + exact(v.z); }

}  // namespace genmodel

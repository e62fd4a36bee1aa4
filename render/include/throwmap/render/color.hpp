// 8-bit RGBA colours and the colour ramp used for per-point measures.
#pragma once

#include <cstdint>
#include <string>

namespace throwmap::render {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

// "#rrggbb", "#rrggbbaa" or "r,g,b" (0..255); InputError naming `field` otherwise.
Rgba parse_color(const std::string& text, const std::string& field);

// Viridis at t in [0, 1] (clamped): dark blue -> green -> yellow.
Rgba viridis(double t);

}  // namespace throwmap::render

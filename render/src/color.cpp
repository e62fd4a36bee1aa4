#include "throwmap/render/color.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "throwmap/error.hpp"

namespace throwmap::render {

namespace {

bool parse_byte(std::string_view s, int base, std::uint8_t& out) {
  int v = 0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v, base);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || v < 0 || v > 255) return false;
  out = static_cast<std::uint8_t>(v);
  return true;
}

}  // namespace

Rgba parse_color(const std::string& text, const std::string& field) {
  Rgba c;
  const std::string_view s(text);
  if (!s.empty() && s[0] == '#' && (s.size() == 7 || s.size() == 9)) {
    bool ok = parse_byte(s.substr(1, 2), 16, c.r) && parse_byte(s.substr(3, 2), 16, c.g) &&
              parse_byte(s.substr(5, 2), 16, c.b) && (s.size() == 7 || parse_byte(s.substr(7, 2), 16, c.a));
    if (ok) return c;
  } else {
    std::array<std::uint8_t*, 3> parts{&c.r, &c.g, &c.b};
    std::size_t start = 0;
    bool ok = true;
    for (std::size_t i = 0; i < 3 && ok; ++i) {
      const std::size_t end = i < 2 ? s.find(',', start) : s.size();
      ok = end != std::string_view::npos && parse_byte(s.substr(start, end - start), 10, *parts[i]);
      start = end + 1;
    }
    if (ok) return c;
  }
  throw InputError(field, "'" + text + "' is not a colour (#rrggbb, #rrggbbaa or r,g,b)");
}

Rgba viridis(double t) {
  // Nine stops of matplotlib's viridis, linearly interpolated.
  static constexpr std::array<std::array<double, 3>, 9> kStops{{{68, 1, 84},
                                                                 {71, 44, 122},
                                                                 {59, 81, 139},
                                                                 {44, 113, 142},
                                                                 {33, 144, 141},
                                                                 {39, 173, 129},
                                                                 {92, 200, 99},
                                                                 {170, 220, 50},
                                                                 {253, 231, 37}}};
  if (!std::isfinite(t)) t = 0.0;
  const double x = std::clamp(t, 0.0, 1.0) * (kStops.size() - 1);
  const auto i = std::min(static_cast<std::size_t>(x), kStops.size() - 2);
  const double f = x - static_cast<double>(i);
  Rgba c;
  std::uint8_t* out[3] = {&c.r, &c.g, &c.b};
  for (int k = 0; k < 3; ++k)
    *out[k] = static_cast<std::uint8_t>(std::lround(kStops[i][k] * (1 - f) + kStops[i + 1][k] * f));
  return c;
}

}  // namespace throwmap::render

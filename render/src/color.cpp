#include "throwmap/render/color.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>

#include "throwmap/color_map.hpp"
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
  const auto rgb = throwmap::viridis(t);
  return Rgba{rgb[0], rgb[1], rgb[2], 255};
}

}  // namespace throwmap::render

#include "throwmap/color_map.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace throwmap {

std::array<unsigned char, 3> viridis(double t) {
  static constexpr std::array<std::array<double, 3>, 9> kStops{{{68, 1, 84},
                                                                 {71, 44, 122},
                                                                 {59, 81, 139},
                                                                 {44, 113, 142},
                                                                 {33, 144, 141},
                                                                 {39, 173, 129},
                                                                 {92, 200, 99},
                                                                 {170, 220, 50},
                                                                 {253, 231, 37}}};
  t = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) * 8.0 : 0.0;
  const auto k = std::min<std::size_t>(static_cast<std::size_t>(t), 7);
  const double f = t - static_cast<double>(k);
  std::array<unsigned char, 3> c{};
  for (std::size_t j = 0; j < 3; ++j)
    c[j] = static_cast<unsigned char>(std::lround(kStops[k][j] + f * (kStops[k + 1][j] - kStops[k][j])));
  return c;
}

}  // namespace throwmap

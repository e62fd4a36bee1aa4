// Colour maps for exported point clouds and rendered figures.
#pragma once

#include <array>

namespace throwmap {

// matplotlib's viridis (nine stops, linear in between) at t in [0, 1] (clamped; NaN -> 0),
// as 8-bit RGB.
std::array<unsigned char, 3> viridis(double t);

}  // namespace throwmap

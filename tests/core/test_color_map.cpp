// The viridis map against matplotlib's published stops: the ends, a stop in the middle,
// linear interpolation between stops, clamping and NaN.
#include <gtest/gtest.h>

#include <cmath>

#include "throwmap/color_map.hpp"

namespace throwmap {
namespace {

using Rgb = std::array<unsigned char, 3>;

TEST(ColorMap, ViridisHitsMatplotlibStops) {
  EXPECT_EQ(viridis(0.0), (Rgb{68, 1, 84}));
  EXPECT_EQ(viridis(0.5), (Rgb{33, 144, 141}));  // stop 4 of 0..8
  EXPECT_EQ(viridis(1.0), (Rgb{253, 231, 37}));
  // Halfway between stops 0 (68, 1, 84) and 1 (71, 44, 122): t = 1/16.
  EXPECT_EQ(viridis(1.0 / 16.0), (Rgb{70, 23, 103}));
}

TEST(ColorMap, ViridisClampsAndMapsNanToTheLowEnd) {
  EXPECT_EQ(viridis(-3.0), viridis(0.0));
  EXPECT_EQ(viridis(7.0), viridis(1.0));
  EXPECT_EQ(viridis(std::nan("")), viridis(0.0));
}

}  // namespace
}  // namespace throwmap

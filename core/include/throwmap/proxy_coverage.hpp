// How well the inflated proxies enclose the render shells: per link, the fraction of
// the shell's (visual mesh) vertices inside the union of that link's proxies, at the
// zero pose in the link frame.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "throwmap/collision_world.hpp"

namespace throwmap {

struct LinkCoverage {
  int link = -1;
  std::string name;
  std::size_t vertices = 0;  // shell vertices (all visuals of the link)
  std::size_t inside = 0;    // of those, inside some proxy (within tol)
  std::size_t proxies = 0;   // proxy shapes of the link
  double fraction = 1.0;     // inside / vertices (1 when the link has no shell)
  double worst_outside = 0.0;  // [m] largest excess of an outside vertex past the nearest proxy
  // Inside this link's proxies or its parent link's (at the zero pose): the Hubo's published
  // primitives cover a joint from the parent side, so a shell vertex there is covered.
  std::size_t inside_with_parent = 0;
  bool full() const { return inside == vertices; }
  double fraction_with_parent() const {
    return vertices == 0 ? 1.0 : static_cast<double>(inside_with_parent) / static_cast<double>(vertices);
  }
};

struct CoverageReport {
  double inflation = 0.0;
  std::vector<LinkCoverage> links;  // every link with a shell or a proxy, model order
  std::size_t vertices = 0;
  std::size_t inside = 0;
  std::size_t inside_with_parent = 0;
  double fraction() const { return vertices == 0 ? 1.0 : static_cast<double>(inside) / static_cast<double>(vertices); }
  double fraction_with_parent() const {
    return vertices == 0 ? 1.0 : static_cast<double>(inside_with_parent) / static_cast<double>(vertices);
  }
};

// `proxy_world` must be a proxy-mode world (InputError otherwise). Exact point-in-box,
// -cylinder, -sphere and -hull tests with tolerance `tol`; the Bullet margin is not counted.
CoverageReport proxy_coverage(const CollisionWorld& proxy_world, double tol = 1e-9);

// Exact membership of a link-frame point in one proxy shape (hulls: kMesh with the hull's
// vertices and outward-wound triangles, as link_shapes() gives them).
bool point_in_shape(const Shape& shape, const Vec3& p_L, double tol);
// How far p_L lies outside the shape [m] (0 inside; hulls: the largest face-plane excess).
double distance_outside(const Shape& shape, const Vec3& p_L);

}  // namespace throwmap

// Meshes of the small test robot tests/data/mesh_only_arm (its URDF and package.xml are
// hand-written next to them). Generated so they are reproducible and provably closed.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "mesh.hpp"

namespace genmodel {

// Closed L-shaped prism: the profile polygon (x, z), counter-clockwise seen with x right
// and z up, each edge split into `per_edge` pieces, extruded over y in [y0, y1] in
// `slices` steps. The profile must be star-shaped about `fan` (the caps are fans from it).
inline Mesh extruded_profile(const std::vector<std::pair<double, double>>& corners, int per_edge, double y0, double y1,
                             int slices, std::pair<double, double> fan) {
  std::vector<std::pair<double, double>> ring;
  const std::size_t nc = corners.size();
  for (std::size_t c = 0; c < nc; ++c) {
    const auto [xa, za] = corners[c];
    const auto [xb, zb] = corners[(c + 1) % nc];
    for (int k = 0; k < per_edge; ++k) {
      const double s = static_cast<double>(k) / static_cast<double>(per_edge);
      ring.emplace_back(xa + s * (xb - xa), za + s * (zb - za));
    }
  }
  const int p = to_int(ring.size());
  Mesh m;
  for (int s = 0; s <= slices; ++s) {
    const double y = y0 + (y1 - y0) * static_cast<double>(s) / static_cast<double>(slices);
    for (const auto& [x, z] : ring) m.vertices.push_back({x, y, z});
  }
  auto at = [p](int s, int k) { return s * p + (k % p); };
  // Side walls: for a counter-clockwise (x, z) profile the outward normal of an edge e is
  // (e_z, 0, -e_x) = y x e, so each quad A(s,k) B(s,k+1) C(s+1,k+1) D(s+1,k) splits into ADC, ACB.
  for (int s = 0; s < slices; ++s) {
    for (int k = 0; k < p; ++k) {
      m.triangles.push_back({at(s, k), at(s + 1, k), at(s + 1, k + 1)});
      m.triangles.push_back({at(s, k), at(s + 1, k + 1), at(s, k + 1)});
    }
  }
  // Caps: (q_k - c) x (q_{k+1} - c) points along -y for a counter-clockwise profile.
  const int c0 = to_int(m.vertices.size());
  m.vertices.push_back({fan.first, y0, fan.second});
  const int c1 = c0 + 1;
  m.vertices.push_back({fan.first, y1, fan.second});
  for (int k = 0; k < p; ++k) {
    m.triangles.push_back({c0, at(0, k), at(0, k + 1)});
    m.triangles.push_back({c1, at(slices, k + 1), at(slices, k)});
  }
  return m;
}

struct NamedMesh {
  std::string file;
  Mesh mesh;
};

inline std::vector<NamedMesh> mesh_only_arm_meshes() {
  std::vector<NamedMesh> out;
  // base: rounded 0.2 x 0.2 x 0.1 block centred on the base frame.
  out.push_back({"base.stl", superquadric_in_box({2, 4.0, 4.0}, choose_grid(320), {{-0.1, -0.1, -0.05}, {0.1, 0.1, 0.05}})});
  // link1: round post, radius 0.03, from the j1 frame up 0.3 m to j2.
  out.push_back({"link1.stl", superquadric_in_box({2, 2.0, 4.0}, choose_grid(320), {{-0.03, -0.03, 0.0}, {0.03, 0.03, 0.3}})});
  // link2: concave L, a 0.31 m arm along x and a 0.18 m leg up at its far end; j3 at (0.25, 0, 0.12).
  out.push_back({"link2_L.stl", extruded_profile({{-0.03, -0.03}, {0.28, -0.03}, {0.28, 0.15}, {0.22, 0.15}, {0.22, 0.03}, {-0.03, 0.03}},
                                                  4, -0.025, 0.025, 6, {0.25, 0.0})});
  // tip: small rounded block ahead of j3 (referenced by a plain relative path).
  out.push_back({"tip.stl", superquadric_in_box({0, 2.0, 4.0}, choose_grid(240), {{0.0, -0.02, -0.02}, {0.08, 0.02, 0.02}})});
  return out;
}

}  // namespace genmodel

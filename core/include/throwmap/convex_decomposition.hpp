// Convex decomposition of a concave link mesh into parts whose union contains the mesh.
// One hull per link swallows what lies in its concavities (a torso's hull reaches over
// the shoulders); a few convex parts follow the mesh instead.
//
// The mesh is first simplified (meshoptimizer's quadric simplification: HACD's cost grows
// quickly with the triangle count), then decomposed by HACD (Bullet's extras; Mamou and
// Ghorbel 2009, hierarchical approximate convex decomposition). The simplified surface
// lies up to a few millimetres inside the original in places, so every original vertex
// outside all parts is then added to the part it lies least outside of: each part is the
// hull of its points, and every vertex of the input is a point of some part.
#pragma once

#include <cstddef>
#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

struct ConvexDecompositionOptions {
  // Triangles HACD works on (the input is simplified to about this many). HACD's time per
  // mesh was measured at 0.1-0.4 s for 400 triangles on the Hubo's shells, 1 s for 800.
  std::size_t target_triangles = 400;
  // HACD's concavity threshold (its own units, the mesh normalised internally): 1 gave
  // 8-18 parts per Hubo shell; 0.1 gives 30-46, 20 gives 2.
  double concavity = 1.0;
  // Meshes with fewer triangles than this, or a single part, stay one hull.
  std::size_t min_triangles = 16;
};

// The convex parts, each the hull of its points (vertices in the input's frame, outward
// triangles); every input vertex is a vertex or an interior point of at least one part.
// Deterministic. An input with fewer than 4 distinct points gives no part.
std::vector<MeshData> convex_decomposition(const std::vector<Vec3>& vertices,
                                           const std::vector<Eigen::Vector3i>& triangles,
                                           const ConvexDecompositionOptions& options = {});

}  // namespace throwmap

// Exact convex hull of a point set (Bullet's btConvexHullComputer), shared by the proxy
// builder and the convex decomposition. Internal to core.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "throwmap/model.hpp"

namespace throwmap {

// The hull as a triangle mesh with outward winding, its vertices input points (so every
// input point lies inside or on it exactly); empty for fewer than 4 points.
std::shared_ptr<MeshData> convex_hull(const std::vector<Vec3>& points, const std::string& path);

// Largest signed distance of p past the face planes of a hull with outward triangles
// (<= 0 inside); degenerate triangles (slivers of a fan) are skipped.
double hull_excess(const MeshData& hull, const Vec3& p);

}  // namespace throwmap

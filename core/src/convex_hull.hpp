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

}  // namespace throwmap

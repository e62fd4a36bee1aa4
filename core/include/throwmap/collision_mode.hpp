// Which geometry a self-collision query uses.
#pragma once

#include <string>

namespace throwmap {

enum class CollisionMode {
  kProxy,  // the URDF <collision> primitives (meshes as convex hulls), inflated
  kMesh,   // the high-poly <visual> shells, triangle against triangle
};
const char* to_string(CollisionMode mode);
CollisionMode collision_mode_from_string(const std::string& s);  // "proxy" | "mesh"; throws InputError

}  // namespace throwmap

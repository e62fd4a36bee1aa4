// Private: one collision world per mode with its scratch pool (routes_collision.cpp, routes_srm.cpp).
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "throwmap/collision_world.hpp"
#include "throwmap/server/app.hpp"

namespace throwmap::server {

struct App::CollisionEntry {
  std::string mode;
  std::unique_ptr<CollisionWorld> world;
  std::string acm_source;  // "acm.json" or "adjacent links only (why)"
  std::mutex pool_mutex;
  std::vector<std::unique_ptr<CollisionScratch>> pool;
};

}  // namespace throwmap::server

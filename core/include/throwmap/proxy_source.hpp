// Where a link's collision proxies come from.
//   published:  the URDF's own <collision> elements (a mesh becomes its convex hull). The
//               Hubo's published primitives are the paper's proxies.
//   decomposed: every link with a mesh (its visual meshes, the shells; else its collision
//               meshes) gets the convex parts of those meshes (convex_decomposition.hpp),
//               so a concave torso no longer swallows the shoulders and a hand with only a
//               <visual> still collides; links without meshes keep their primitives.
//   auto:       published when the robot ships an ACM sampled for its URDF's collision
//               elements (acm.json beside the URDF, carrying the model's hash: the authors
//               validated that collision model, as for the Hubo), else decomposed.
// Collision-world options (the 5 % inflation, margins) apply on top, as for any proxy.
#pragma once

#include <filesystem>
#include <string>

#include "throwmap/convex_decomposition.hpp"
#include "throwmap/model.hpp"

namespace throwmap {

enum class ProxySource { kPublished, kDecomposed, kAuto };

const char* to_string(ProxySource source);
// "published", "decomposed" or "auto"; InputError naming `field` otherwise.
ProxySource proxy_source_from_string(const std::string& s, const std::string& field = "proxies");

// Applies `source` to the model's collision shapes and returns what was applied (kAuto
// resolved). Links are decomposed on up to `threads` threads (<= 0: all cores); the result
// does not depend on the thread count. With a `cache_dir`, the parts are kept in
// cache_dir/proxies/<model hash>-decomposed.json (written atomically; an unreadable,
// damaged or foreign entry is decomposed again and replaced; an unwritable directory only
// loses the cache) and read from there next time: decomposing the Hubo takes seconds.
ProxySource apply_proxy_source(Model& model, ProxySource source, int threads = 0,
                               const ConvexDecompositionOptions& options = {},
                               const std::filesystem::path& cache_dir = {});

}  // namespace throwmap

// One render request as the server's query string and the CLI's flags give it
// (the same names: camera, eye, look_at, up, fov_deg, projection, ortho_height, width,
// height, show, q, pose, t, figure, srm_color), and the scene it becomes.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>

#include "throwmap/render/renderer.hpp"
#include "throwmap/render/robot_geometry.hpp"
#include "throwmap/render/scene_builder.hpp"

namespace throwmap::render {

enum class Figure { kNone, kFig2, kFig3 };

struct RenderRequest {
  int width = 1280, height = 720;
  CameraPreset preset = CameraPreset::kOblique;
  std::optional<Vec3> eye, look_at;
  Vec3 up = Vec3::UnitZ();
  double fov_deg = 40.0;
  Projection projection = Projection::kPerspective;
  std::optional<double> ortho_height;
  std::optional<ShowSet> show;  // unset: robot shells, ground, and whatever sources are given
  VecX q;                       // empty: from the plan / simulation at t, else the home pose
  std::optional<double> t;      // [s] into the plan / simulation; unset: the release
  Figure figure = Figure::kNone;
  SrmColoring srm_coloring = SrmColoring::kHeight;
  // Figure tweaks (not request parameters): a thinned map, the paths drawn over everything.
  std::size_t srm_max_points = 0;
  bool trajectory_on_top = false;
};

// InputError naming the parameter for anything malformed or out of range. `q` is
// "{\"RSP\": -0.5}" (JSON object over the home pose) or "RSP:-0.5,REP:-1"; `pose` a named pose.
RenderRequest render_request_from_params(const std::map<std::string, std::string, std::less<>>& params,
                                         const Model& model);

// What a request may draw from. The SRM, track and simulation are optional.
struct SceneSources {
  const Model* model = nullptr;
  const RobotGeometry* geometry = nullptr;
  const SparseReachableMap* srm = nullptr;
  const ThrowTrack* track = nullptr;
  const SimulationTrack* simulation = nullptr;
};

// The scene of a plain request (no figure).
Scene build_scene(const RenderRequest& request, const SceneSources& sources);
// Renders the request: a plain scene, Fig. 2 or Fig. 3 (see figure.hpp).
Image render_request(Renderer& renderer, const RenderRequest& request, const SceneSources& sources);

}  // namespace throwmap::render

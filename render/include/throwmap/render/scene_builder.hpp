// Turns core objects (Model + q, SRM, ThrowTrack, SimulationTrack) into scene items.
// Everything but the ground extends Scene::subject (what camera presets frame).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "throwmap/render/robot_geometry.hpp"
#include "throwmap/render/scene.hpp"
#include "throwmap/render/simulation_track.hpp"
#include "throwmap/render/throw_track.hpp"
#include "throwmap/sparse_reachable_map.hpp"

namespace throwmap::render {

// What a request shows: show=shells,proxies,srm,trajectory,ball,target,ground.
struct ShowSet {
  bool shells = false, proxies = false, srm = false, trajectory = false, ball = false, target = false, ground = false;
  bool any_robot() const { return shells || proxies; }
};
// Comma-separated names; InputError("show", ...) for an unknown one.
ShowSet parse_show(const std::string& text);

struct Palette {
  Rgba shells{185, 188, 196, 255};
  Rgba proxies{90, 160, 230, 255};
  Rgba srm{40, 90, 200, 255};
  Rgba setup{230, 120, 20, 255};     // setup-phase path of the end effector
  Rgba velocity{200, 20, 40, 255};   // velocity phase (the line)
  Rgba stop{120, 120, 120, 255};
  Rgba desired_line{20, 160, 60, 255};
  Rgba ball{250, 210, 30, 255};
  Rgba target{220, 30, 200, 255};
  Rgba ground{228, 230, 226, 255};
};

void add_robot(Scene& scene, const RobotGeometry& geometry, const Model& model, const VecX& q, RobotView view,
               Rgba color);

enum class SrmColoring { kUniform, kHeight, kMeasure };
struct SrmStyle {
  SrmColoring coloring = SrmColoring::kHeight;
  Rgba color{40, 90, 200, 255};  // kUniform
  std::vector<float> measure;    // kMeasure: one value per sample (srm_measure)
  float size_px = 2.0f;
  std::size_t max_points = 0;  // > 0: every k-th sample so that at most this many are drawn
  // Keep only samples whose base-frame coordinate `axis` lies in [lo, hi] (Fig. 2 slab).
  std::optional<int> slab_axis;
  double slab_lo = 0.0, slab_hi = 0.0;
};
// Points in W: X_WB at the map's static joint values (InputError when the map is not of this model).
void add_srm(Scene& scene, const Model& model, const SparseReachableMap& map, const SrmStyle& style);

// The end effector's commanded path, one polyline per phase, and the desired line.
void add_throw_track(Scene& scene, const Model& model, const ThrowTrack& track, const Palette& palette,
                     float width_px = 3.0f, bool on_top = false);
// Drag-free arc from the planned release to the target's height (or the floor).
std::vector<Vec3> ballistic_arc(const Vec3& p0_W, const Vec3& v0_W, double gravity, double z_end);

void add_polyline(Scene& scene, std::vector<Vec3> p_W, Rgba color, float width_px, bool on_top = false);
void add_sphere(Scene& scene, const Vec3& p_W, double radius, Rgba color);
// A grid-shaded square of half size `half_size` in z = z_W, centred under `center_W`.
void add_ground(Scene& scene, const Vec3& center_W, double z_W, double half_size, Rgba color, double grid = 0.25);

// Sets scene.camera from the preset so that Scene::subject fills the view.
void frame_camera(Scene& scene, CameraPreset preset, Projection projection = Projection::kPerspective);

}  // namespace throwmap::render

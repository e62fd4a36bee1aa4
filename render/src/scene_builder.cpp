#include "throwmap/render/scene_builder.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"

namespace throwmap::render {

namespace {

void extend_by_mesh(Bounds& b, const MeshInstance& m) {
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3f c((i & 1) ? m.mesh->max.x() : m.mesh->min.x(), (i & 2) ? m.mesh->max.y() : m.mesh->min.y(),
                            (i & 4) ? m.mesh->max.z() : m.mesh->min.z());
    b.extend(m.X_WM * c.cast<double>());
  }
}

void add_mesh(Scene& scene, MeshInstance m, bool subject) {
  extend_by_mesh(scene.extent, m);
  if (subject) extend_by_mesh(scene.subject, m);
  scene.meshes.push_back(std::move(m));
}

}  // namespace

ShowSet parse_show(const std::string& text) {
  ShowSet s;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    if (item == "shells") s.shells = true;
    else if (item == "proxies") s.proxies = true;
    else if (item == "srm") s.srm = true;
    else if (item == "trajectory") s.trajectory = true;
    else if (item == "ball") s.ball = true;
    else if (item == "target") s.target = true;
    else if (item == "ground") s.ground = true;
    else if (!item.empty())
      throw InputError("show", "'" + item + "' is not one of shells, proxies, srm, trajectory, ball, target, ground");
  }
  return s;
}

void add_robot(Scene& scene, const RobotGeometry& geometry, const Model& model, const VecX& q, RobotView view,
               Rgba color) {
  if (q.size() != model.nq()) throw InputError("q", "needs " + std::to_string(model.nq()) + " joint values");
  KinematicsData data(model);
  forward_kinematics(model, q, data);
  for (const RobotPart& part : geometry.parts(view)) {
    MeshInstance m;
    m.mesh = part.mesh;
    m.X_WM = Eigen::Affine3d(data.X_WL[static_cast<std::size_t>(part.link)].matrix()) * part.X_LM;
    m.color = color;
    add_mesh(scene, std::move(m), true);
  }
}

void add_srm(Scene& scene, const Model& model, const SparseReachableMap& map, const SrmStyle& style) {
  const SrmBinding binding = bind_srm(model, map.header);
  KinematicsData data(model);
  forward_kinematics(model, binding.q_template, data);
  const Iso3 X_WB = data.X_WL[static_cast<std::size_t>(binding.chain.base_link)];
  if (style.coloring == SrmColoring::kMeasure && style.measure.size() != map.size())
    throw InputError("srm_color", "the measure has " + std::to_string(style.measure.size()) + " values for " +
                                      std::to_string(map.size()) + " samples");
  PointSet ps;
  ps.size_px = style.size_px;
  std::vector<std::size_t> kept;
  kept.reserve(map.size());
  const Eigen::Matrix3f R = X_WB.rotation().cast<float>();
  const Eigen::Vector3f p = X_WB.translation().cast<float>();
  const std::size_t stride =
      style.max_points > 0 ? std::max<std::size_t>(1, (map.size() + style.max_points - 1) / style.max_points) : 1;
  for (std::size_t i = 0; i < map.size(); i += stride) {
    const Eigen::Vector3f p_B = map.point(i);
    if (style.slab_axis && (p_B[*style.slab_axis] < style.slab_lo || p_B[*style.slab_axis] > style.slab_hi)) continue;
    kept.push_back(i);
    ps.p_W.push_back(R * p_B + p);
  }
  if (ps.p_W.empty()) return;
  if (style.coloring == SrmColoring::kUniform) {
    ps.colors = {style.color};
  } else {
    std::vector<float> v(kept.size());
    for (std::size_t k = 0; k < kept.size(); ++k)
      v[k] = style.coloring == SrmColoring::kHeight ? ps.p_W[k].z() : style.measure[kept[k]];
    const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
    const double span = std::max(1e-12, static_cast<double>(*hi - *lo));
    ps.colors.reserve(v.size());
    for (float x : v) ps.colors.push_back(viridis((x - *lo) / span));
  }
  for (const auto& q : ps.p_W) {
    scene.subject.extend(q.cast<double>());
    scene.extent.extend(q.cast<double>());
  }
  scene.points.push_back(std::move(ps));
}

void add_polyline(Scene& scene, std::vector<Vec3> p_W, Rgba color, float width_px, bool on_top) {
  for (const Vec3& p : p_W) {
    scene.subject.extend(p);
    scene.extent.extend(p);
  }
  scene.lines.push_back({std::move(p_W), color, width_px, on_top});
}

void add_throw_track(Scene& scene, const Model& model, const ThrowTrack& track, const Palette& palette,
                     float width_px, bool on_top) {
  const std::vector<Vec3> path = tip_path_W(track, model);
  // One polyline per run of equal phase; each starts at the previous one's last point.
  std::size_t start = 0;
  for (std::size_t k = 1; k <= path.size(); ++k) {
    if (k < path.size() && track.phase[k] == track.phase[start]) continue;
    std::vector<Vec3> seg(path.begin() + static_cast<std::ptrdiff_t>(start > 0 ? start - 1 : 0),
                          path.begin() + static_cast<std::ptrdiff_t>(k));
    const Phase ph = track.phase[start];
    const Rgba c = ph == Phase::kSetup ? palette.setup : (ph == Phase::kVelocity ? palette.velocity : palette.stop);
    add_polyline(scene, std::move(seg), c, width_px, on_top);
    start = k;
  }
  if (track.line_W.size() >= 2) add_polyline(scene, track.line_W, palette.desired_line, 0.6f * width_px, on_top);
}

std::vector<Vec3> ballistic_arc(const Vec3& p0_W, const Vec3& v0_W, double gravity, double z_end) {
  std::vector<Vec3> out;
  if (!p0_W.allFinite() || !v0_W.allFinite() || gravity <= 0) return out;
  // Time to reach z_end on the way down: z0 + vz t - g t^2 / 2 = z_end.
  const double a = 0.5 * gravity, b = -v0_W.z(), c = z_end - p0_W.z();
  const double disc = b * b - 4 * a * c;
  if (disc < 0) return out;
  const double t_end = (-b + std::sqrt(disc)) / (2 * a);
  if (!(t_end > 0)) return out;
  const int n = 64;
  for (int i = 0; i <= n; ++i) {
    const double t = t_end * i / n;
    out.push_back(p0_W + v0_W * t - Vec3(0, 0, 0.5 * gravity * t * t));
  }
  return out;
}

void add_sphere(Scene& scene, const Vec3& p_W, double radius, Rgba color) {
  MeshInstance m;
  m.mesh = unit_sphere();
  m.X_WM = Eigen::Translation3d(p_W) * Eigen::Scaling(radius);
  m.color = color;
  add_mesh(scene, std::move(m), true);
}

void add_ground(Scene& scene, const Vec3& center_W, double z_W, double half_size, Rgba color, double grid) {
  MeshInstance m;
  m.mesh = unit_quad();
  m.X_WM = Eigen::Translation3d(center_W.x(), center_W.y(), z_W) * Eigen::Scaling(Vec3(half_size, half_size, 1.0));
  m.color = color;
  m.shading = Shading::kGrid;
  m.grid_spacing = grid;
  add_mesh(scene, std::move(m), false);
}

void frame_camera(Scene& scene, CameraPreset preset, Projection projection) {
  scene.camera = preset_camera(preset, scene.subject, static_cast<double>(scene.width) / scene.height, projection,
                               scene.extent);
}

}  // namespace throwmap::render

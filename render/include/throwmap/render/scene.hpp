// The scene description the renderer draws: plain data, no GL. Meshes with world
// transforms and colours, point sets with per-point colours, polylines, a camera and
// the image size. Built by hand (tests) or from core objects (scene_builder.hpp).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "throwmap/render/camera.hpp"
#include "throwmap/render/color.hpp"
#include "throwmap/render/triangle_mesh.hpp"

namespace throwmap::render {

enum class Shading {
  kLit,   // flat-shaded facets, light from behind the camera
  kFlat,  // the colour as is (silhouettes, tests)
  kGrid,  // the colour with darker grid lines every grid_spacing along grid_u / grid_v
};

struct MeshInstance {
  std::shared_ptr<const TriangleMesh> mesh;  // shared: the renderer keeps its buffers per mesh
  Eigen::Affine3d X_WM = Eigen::Affine3d::Identity();  // may scale (unit primitives)
  Rgba color{180, 180, 190, 255};                    // alpha < 255 draws blended after opaque ones
  Shading shading = Shading::kLit;
  double grid_spacing = 0.1;  // [m], kGrid
  Vec3 grid_u = Vec3::UnitX(), grid_v = Vec3::UnitY();
};

struct PointSet {
  std::vector<Eigen::Vector3f> p_W;
  std::vector<Rgba> colors;  // one per point, or a single colour for all
  float size_px = 3.0f;
  bool round = false;  // discs instead of squares
};

struct Polyline {
  std::vector<Vec3> p_W;
  Rgba color{255, 0, 0, 255};
  float width_px = 3.0f;
  bool on_top = false;  // drawn without the depth test (overlays)
};

struct Scene {
  int width = 1280;
  int height = 720;
  Camera camera;
  Rgba background{255, 255, 255, 255};
  std::vector<MeshInstance> meshes;
  std::vector<PointSet> points;
  std::vector<Polyline> lines;
  // What camera presets frame (the builder extends it with everything but the ground),
  // and everything that must lie between near and far.
  Bounds subject;
  Bounds extent;
};

}  // namespace throwmap::render

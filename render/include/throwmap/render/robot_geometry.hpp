// The robot's drawable geometry, built once per Model: every link's render shells
// (visuals) and collision proxies as shared meshes with their link-frame transforms.
#pragma once

#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "throwmap/model.hpp"
#include "throwmap/render/triangle_mesh.hpp"

namespace throwmap::render {

struct RobotPart {
  int link = -1;
  std::shared_ptr<const TriangleMesh> mesh;
  Eigen::Affine3d X_LM = Eigen::Affine3d::Identity();  // mesh in the link frame (scales unit primitives)
};

enum class RobotView { kShells, kProxies };

class RobotGeometry {
 public:
  explicit RobotGeometry(const Model& model);
  const std::vector<RobotPart>& parts(RobotView view) const { return view == RobotView::kShells ? shells_ : proxies_; }
  std::size_t triangle_count(RobotView view) const;

 private:
  std::vector<RobotPart> shells_;
  std::vector<RobotPart> proxies_;
};

}  // namespace throwmap::render

#include "convex_hull.hpp"

#include <LinearMath/btConvexHullComputer.h>

#include <algorithm>
#include <limits>

namespace throwmap {

std::shared_ptr<MeshData> convex_hull(const std::vector<Vec3>& points, const std::string& path) {
  auto hull = std::make_shared<MeshData>();
  hull->path = path;
  if (points.size() < 4) return hull;
  btConvexHullComputer computer;
  computer.compute(points.front().data(), static_cast<int>(sizeof(Vec3)), static_cast<int>(points.size()), 0, 0);
  // The computer rounds through integer coordinates; snap every hull vertex back to the
  // input point it came from so that the input stays exactly inside.
  for (int i = 0; i < computer.vertices.size(); ++i) {
    const Vec3 v = Vec3(computer.vertices[i].x(), computer.vertices[i].y(), computer.vertices[i].z());
    std::size_t best = 0;
    double best_d2 = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double d2 = (points[k] - v).squaredNorm();
      if (d2 < best_d2) {
        best_d2 = d2;
        best = k;
      }
    }
    hull->vertices.push_back(points[best].cast<float>());
  }
  Vec3 mean = Vec3::Zero();
  for (const auto& v : hull->vertices) mean += v.cast<double>();
  mean /= std::max<double>(1.0, static_cast<double>(hull->vertices.size()));
  for (int f = 0; f < computer.faces.size(); ++f) {
    const btConvexHullComputer::Edge* first = &computer.edges[computer.faces[f]];
    std::vector<int> loop;
    const btConvexHullComputer::Edge* e = first;
    do {
      loop.push_back(e->getSourceVertex());
      e = e->getNextEdgeOfFace();
    } while (e != first && loop.size() < 4096);
    for (std::size_t k = 1; k + 1 < loop.size(); ++k) {
      Eigen::Vector3i tri(loop[0], loop[k], loop[k + 1]);
      const Vec3 a = hull->vertices[static_cast<std::size_t>(tri[0])].cast<double>();
      const Vec3 b = hull->vertices[static_cast<std::size_t>(tri[1])].cast<double>();
      const Vec3 c = hull->vertices[static_cast<std::size_t>(tri[2])].cast<double>();
      // Outward: the normal points away from an interior point (hull is convex).
      if ((b - a).cross(c - a).dot(a - mean) < 0) std::swap(tri[1], tri[2]);
      hull->triangles.push_back(tri);
    }
  }
  return hull;
}

double hull_excess(const MeshData& hull, const Vec3& p) {
  double worst = -std::numeric_limits<double>::infinity();
  for (const auto& t : hull.triangles) {
    const Vec3 a = hull.vertices[static_cast<std::size_t>(t[0])].cast<double>();
    const Vec3 b = hull.vertices[static_cast<std::size_t>(t[1])].cast<double>();
    const Vec3 c = hull.vertices[static_cast<std::size_t>(t[2])].cast<double>();
    const Vec3 n = (b - a).cross(c - a);
    const double len = n.norm();
    if (len <= 0) continue;  // sliver from a fan triangulation: its face has other triangles
    worst = std::max(worst, n.dot(p - a) / len);
  }
  return worst;
}

}  // namespace throwmap

// Convex decomposition: parts that together contain the mesh and leave its concavity free.
#include "throwmap/convex_decomposition.hpp"

#include <gtest/gtest.h>

#include "throwmap/proxy_coverage.hpp"

namespace throwmap {
namespace {

// A closed box mesh [lo, hi] appended to (v, t), outward triangles.
void add_box(const Vec3& lo, const Vec3& hi, std::vector<Vec3>& v, std::vector<Eigen::Vector3i>& t) {
  const int b = static_cast<int>(v.size());
  for (int i = 0; i < 8; ++i) v.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z());
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    t.emplace_back(b + q[0], b + q[1], b + q[2]);
    t.emplace_back(b + q[0], b + q[2], b + q[3]);
  }
}

// A finely tessellated U (a torso with a notch for the head, say): three boxes, each face
// split into an n x n grid so HACD has a surface to work on.
void u_shape(std::vector<Vec3>& v, std::vector<Eigen::Vector3i>& t) {
  auto fine_box = [&](const Vec3& lo, const Vec3& hi) {
    const int n = 8;
    for (int axis = 0; axis < 3; ++axis)
      for (int side = 0; side < 2; ++side) {
        const int u = (axis + 1) % 3, w = (axis + 2) % 3;
        const int base = static_cast<int>(v.size());
        for (int i = 0; i <= n; ++i)
          for (int j = 0; j <= n; ++j) {
            Vec3 p;
            p[axis] = side ? hi[axis] : lo[axis];
            p[u] = lo[u] + (hi[u] - lo[u]) * i / n;
            p[w] = lo[w] + (hi[w] - lo[w]) * j / n;
            v.push_back(p);
          }
        for (int i = 0; i < n; ++i)
          for (int j = 0; j < n; ++j) {
            const int a = base + i * (n + 1) + j, b = a + n + 1;
            if (side) {
              t.emplace_back(a, b, b + 1);
              t.emplace_back(a, b + 1, a + 1);
            } else {
              t.emplace_back(a, b + 1, b);
              t.emplace_back(a, a + 1, b + 1);
            }
          }
      }
  };
  fine_box(Vec3(-0.15, -0.05, 0.0), Vec3(0.15, 0.05, 0.1));   // base
  fine_box(Vec3(-0.15, -0.05, 0.1), Vec3(-0.1, 0.05, 0.3));   // left post
  fine_box(Vec3(0.1, -0.05, 0.1), Vec3(0.15, 0.05, 0.3));     // right post
  // Parts store float vertices, as meshes from files do: give the input float values too.
  for (Vec3& p : v) p = p.cast<float>().cast<double>();
}

bool inside_some(const std::vector<MeshData>& parts, const Vec3& p, double tol) {
  for (const MeshData& m : parts) {
    Shape s;
    s.type = ShapeType::kMesh;
    s.mesh = std::make_shared<const MeshData>(m);
    if (point_in_shape(s, p, tol)) return true;
  }
  return false;
}

TEST(ConvexDecomposition, PartsContainEveryVertexAndLeaveTheNotchFree) {
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> t;
  u_shape(v, t);
  const auto parts = convex_decomposition(v, t);
  ASSERT_GE(parts.size(), 3u);
  for (const MeshData& m : parts) ASSERT_FALSE(m.triangles.empty());
  // Every input vertex lies in a part (the parts are hulls of input points: exact).
  for (const Vec3& p : v) ASSERT_TRUE(inside_some(parts, p, 1e-9)) << p.transpose();
  // One hull of the U would fill the notch between the posts (where a head would sit);
  // the parts leave its middle free.
  EXPECT_FALSE(inside_some(parts, Vec3(0, 0, 0.22), 1e-9));
  EXPECT_FALSE(inside_some(parts, Vec3(0, 0, 0.15), 1e-9));
}

TEST(ConvexDecomposition, ConvexMeshStaysOneHull) {
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> t;
  add_box(Vec3(-1, -2, -3), Vec3(1, 2, 3), v, t);
  const auto parts = convex_decomposition(v, t);
  ASSERT_EQ(parts.size(), 1u);
  EXPECT_EQ(parts[0].vertices.size(), 8u);
}

TEST(ConvexDecomposition, DegenerateInputGivesNoPart) {
  std::vector<Vec3> v{Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0)};
  std::vector<Eigen::Vector3i> t{Eigen::Vector3i(0, 1, 2)};
  EXPECT_TRUE(convex_decomposition(v, t).empty());
  EXPECT_TRUE(convex_decomposition({}, {}).empty());
}

TEST(ConvexDecomposition, Deterministic) {
  std::vector<Vec3> v;
  std::vector<Eigen::Vector3i> t;
  u_shape(v, t);
  const auto a = convex_decomposition(v, t), b = convex_decomposition(v, t);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k].vertices, b[k].vertices);
}

}  // namespace
}  // namespace throwmap

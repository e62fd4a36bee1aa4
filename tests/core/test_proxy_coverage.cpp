#include "throwmap/proxy_coverage.hpp"

#include <gtest/gtest.h>

#include "test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/model_loader.hpp"

namespace throwmap {
namespace {

CollisionOptions proxy(double inflation, MeshProxyFit fit = MeshProxyFit::kConvexHull) {
  CollisionOptions o;
  o.inflation = inflation;
  o.mesh_fit = fit;
  return o;
}

TEST(ProxyCoverage, PointInShapes) {
  Shape box;
  box.type = ShapeType::kBox;
  box.half_extents = Vec3(0.1, 0.2, 0.3);
  box.X_LG.translation() = Vec3(1, 0, 0);
  EXPECT_TRUE(point_in_shape(box, Vec3(1.1, 0.2, -0.3), 1e-9));
  EXPECT_FALSE(point_in_shape(box, Vec3(1.1 + 1e-6, 0, 0), 1e-9));
  EXPECT_NEAR(distance_outside(box, Vec3(1.2, 0, 0)), 0.1, 1e-12);
  Shape cyl;
  cyl.type = ShapeType::kCylinder;
  cyl.radius = 0.05;
  cyl.length = 0.2;
  EXPECT_TRUE(point_in_shape(cyl, Vec3(0.03, 0.04, 0.1), 1e-9));
  EXPECT_FALSE(point_in_shape(cyl, Vec3(0.03, 0.04, 0.1001), 1e-9));
  EXPECT_FALSE(point_in_shape(cyl, Vec3(0.04, 0.04, 0), 1e-9));
  Shape sphere;
  sphere.type = ShapeType::kSphere;
  sphere.radius = 0.5;
  EXPECT_TRUE(point_in_shape(sphere, Vec3(0.3, 0.4, 0), 1e-9));
  EXPECT_NEAR(distance_outside(sphere, Vec3(0, 0, 1)), 0.5, 1e-12);
}

TEST(ProxyCoverage, MeshOnlyRobotIsFullyCovered) {
  const Model m = load_model(test::data_dir() / "mesh_only_arm" / "mesh_only_arm.urdf");
  for (MeshProxyFit fit : {MeshProxyFit::kConvexHull, MeshProxyFit::kPrimitive}) {
    for (double inflation : {0.0, 0.05}) {
      const CollisionWorld world(m, proxy(inflation, fit), {});
      // Uninflated, the hull's faces pass through float mesh vertices and
      // btConvexHullComputer merges points within ~1e-7 m: that case gets 1e-6.
      const CoverageReport report = proxy_coverage(world, inflation == 0.0 ? 1e-6 : 1e-9);
      ASSERT_EQ(report.links.size(), m.links.size());
      for (const LinkCoverage& c : report.links) {
        EXPECT_GT(c.vertices, 0u);
        EXPECT_EQ(c.inside, c.vertices) << c.name << " fit " << static_cast<int>(fit) << " inflation " << inflation
                                        << " worst " << c.worst_outside;
      }
      EXPECT_DOUBLE_EQ(report.fraction(), 1.0);
    }
  }
}

TEST(ProxyCoverage, NeedsProxyMode) {
  const Model m = load_model(test::data_dir() / "mesh_only_arm" / "mesh_only_arm.urdf");
  CollisionOptions o;
  o.mode = CollisionMode::kMesh;
  const CollisionWorld world(m, o, {});
  EXPECT_THROW(proxy_coverage(world), InputError);
}

TEST(ProxyCoverage, HuboReportRuns) {
  const Model m = load_model(test::hubo_urdf());
  const CollisionWorld world(m, proxy(0.05), {});
  const CoverageReport report = proxy_coverage(world);
  EXPECT_GT(report.vertices, 10000u);
  std::size_t shells = 0;
  for (const LinkCoverage& c : report.links) {
    EXPECT_GE(c.fraction, 0.0);
    EXPECT_LE(c.fraction, 1.0);
    EXPECT_LE(c.inside, c.vertices);
    shells += c.vertices > 0 ? 1 : 0;
  }
  EXPECT_GT(shells, 20u);
  EXPECT_GT(report.fraction(), 0.5);
}

}  // namespace
}  // namespace throwmap

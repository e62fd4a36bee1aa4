// Self-collision world: shapes per link, the fast ACM-filtered pair loop with cached
// results, and the btCollisionWorld reference path.
#include "throwmap/collision_world.hpp"

#include <BulletCollision/Gimpact/btGImpactCollisionAlgorithm.h>
#include <BulletCollision/Gimpact/btGImpactShape.h>
#include <BulletCollision/Gimpact/btTriangleShapeEx.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkEpa2.h>
#include <BulletCollision/NarrowPhaseCollision/btGjkPairDetector.h>
#include <BulletCollision/CollisionShapes/btShapeHull.h>
#include <LinearMath/btConvexHullComputer.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "collision_world_impl.hpp"
#include "convex_hull.hpp"
#include "throwmap/acm_sampler.hpp"
#include "throwmap/atomic_file.hpp"
#include "throwmap/error.hpp"

namespace throwmap {

const char* to_string(CollisionMode mode) {
  switch (mode) {
    case CollisionMode::kProxy: return "proxy";
    case CollisionMode::kMesh: return "mesh";
  }
  return "?";
}

CollisionMode collision_mode_from_string(const std::string& s) {
  if (s == "proxy") return CollisionMode::kProxy;
  if (s == "mesh") return CollisionMode::kMesh;
  throw InputError("mode", "expected 'proxy' or 'mesh', got '" + s + "'");
}

namespace {

constexpr double kPi = 3.14159265358979323846;

// ---- geometry helpers (double, link frame) -------------------------------------------

std::vector<Vec3> mesh_points_in_link(const Shape& shape) {
  std::vector<Vec3> points;
  points.reserve(shape.mesh->vertices.size());
  for (const Eigen::Vector3f& v : shape.mesh->vertices) points.push_back(shape.X_LG * v.cast<double>());
  return points;
}

// GJK's support search is linear in the vertices, so hulls above this size are bounded
// by a smaller polytope that still contains them (see simplify_hull_conservative).
constexpr int kMaxHullVertices = 64;

// btShapeHull picks <= 42 support points (not conservative); the faces of their hull are
// then pushed outward until each touches the exact hull, and the polytope of those planes
// is returned: it encloses every input point, with few vertices. (Float rounding of the
// corners is covered by the 1e-7 m push.)
std::shared_ptr<MeshData> simplify_hull_conservative(const MeshData& hull) {
  std::vector<btVector3> exact;
  for (const auto& v : hull.vertices) exact.emplace_back(v.x(), v.y(), v.z());
  btConvexHullShape shape(exact.front().m_floats, static_cast<int>(exact.size()), static_cast<int>(sizeof(btVector3)));
  shape.setMargin(0);
  btShapeHull simplified(&shape);
  simplified.buildHull(0);
  std::vector<Vec3> few;
  for (int i = 0; i < simplified.numVertices(); ++i) few.push_back(to_eigen(simplified.getVertexPointer()[i]));
  const auto coarse = convex_hull(few, "");
  // Face planes n.x <= d (unit n), pushed out to the farthest exact vertex.
  std::vector<std::pair<Vec3, double>> planes;
  for (const auto& t : coarse->triangles) {
    const Vec3 a = coarse->vertices[static_cast<std::size_t>(t[0])].cast<double>();
    const Vec3 b = coarse->vertices[static_cast<std::size_t>(t[1])].cast<double>();
    const Vec3 c = coarse->vertices[static_cast<std::size_t>(t[2])].cast<double>();
    Vec3 n = (b - a).cross(c - a);
    if (n.norm() < 1e-12) continue;
    n.normalize();
    bool duplicate = false;
    for (const auto& pl : planes) duplicate = duplicate || pl.first.dot(n) > 1 - 1e-9;
    if (duplicate) continue;
    double reach = -std::numeric_limits<double>::infinity();
    for (const auto& v : hull.vertices) reach = std::max(reach, n.dot(v.cast<double>()));
    planes.emplace_back(n, reach + 1e-7);
  }
  // Corners: intersections of plane triples that lie inside every plane.
  std::vector<Vec3> corners;
  const std::size_t np = planes.size();
  for (std::size_t i = 0; i < np; ++i)
    for (std::size_t j = i + 1; j < np; ++j)
      for (std::size_t k = j + 1; k < np; ++k) {
        Mat3 A;
        A.row(0) = planes[i].first.transpose();
        A.row(1) = planes[j].first.transpose();
        A.row(2) = planes[k].first.transpose();
        if (std::abs(A.determinant()) < 1e-9) continue;
        const Vec3 x = A.inverse() * Vec3(planes[i].second, planes[j].second, planes[k].second);
        bool inside = true;
        for (const auto& pl : planes) inside = inside && pl.first.dot(x) <= pl.second + 1e-9;
        if (inside) corners.push_back(x);
      }
  auto out = convex_hull(corners, hull.path);
  if (out->triangles.empty() || out->vertices.size() >= hull.vertices.size()) return std::make_shared<MeshData>(hull);
  return out;
}

// Volume centroid of a closed, outward-wound triangle mesh (falls back to the vertex mean).
Vec3 mesh_centroid(const MeshData& mesh) {
  Vec3 mean = Vec3::Zero();
  for (const auto& v : mesh.vertices) mean += v.cast<double>();
  mean /= std::max<double>(1.0, static_cast<double>(mesh.vertices.size()));
  double volume = 0;
  Vec3 weighted = Vec3::Zero();
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.vertices[static_cast<std::size_t>(t[0])].cast<double>() - mean;
    const Vec3 b = mesh.vertices[static_cast<std::size_t>(t[1])].cast<double>() - mean;
    const Vec3 c = mesh.vertices[static_cast<std::size_t>(t[2])].cast<double>() - mean;
    const double v = a.dot(b.cross(c)) / 6.0;
    volume += v;
    weighted += v * (a + b + c) / 4.0;
  }
  if (volume <= 1e-15) return mean;
  return mean + weighted / volume;
}

// Smaller-volume enclosing box or cylinder in the PCA frame of the points.
Shape fit_primitive(const std::vector<Vec3>& points) {
  Shape out;
  out.type = ShapeType::kSphere;
  if (points.empty()) return out;
  Vec3 mean = Vec3::Zero();
  for (const auto& p : points) mean += p;
  mean /= static_cast<double>(points.size());
  Mat3 cov = Mat3::Zero();
  for (const auto& p : points) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Mat3> eig(cov);
  Mat3 R_LP = eig.eigenvectors();
  if (R_LP.determinant() < 0) R_LP.col(0) = -R_LP.col(0);
  std::vector<Vec3> local;
  local.reserve(points.size());
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity());
  Vec3 hi = -lo;
  for (const auto& p : points) {
    local.push_back(R_LP.transpose() * (p - mean));
    lo = lo.cwiseMin(local.back());
    hi = hi.cwiseMax(local.back());
  }
  // A flat or degenerate cloud still gets a box with a tiny thickness.
  const Vec3 half = ((hi - lo) / 2).cwiseMax(Vec3::Constant(1e-6));
  const Vec3 mid_P = (hi + lo) / 2;
  out.type = ShapeType::kBox;
  out.half_extents = half;
  out.X_LG.linear() = R_LP;
  out.X_LG.translation() = mean + R_LP * mid_P;
  double best = 8 * half.prod();
  for (int k = 0; k < 3; ++k) {
    const int i = (k + 1) % 3, j = (k + 2) % 3;  // cyclic: keeps the frame right-handed
    const double ci = mid_P[i], cj = mid_P[j];
    double r2 = 0;
    for (const auto& p : local) r2 = std::max(r2, (p[i] - ci) * (p[i] - ci) + (p[j] - cj) * (p[j] - cj));
    const double radius = std::max(std::sqrt(r2), 1e-6);
    const double length = 2 * half[k];
    const double volume = kPi * radius * radius * length;
    if (volume < best) {
      best = volume;
      Mat3 R_LG;
      R_LG << R_LP.col(i), R_LP.col(j), R_LP.col(k);
      Vec3 c_P;
      c_P[i] = ci;
      c_P[j] = cj;
      c_P[k] = mid_P[k];
      out = Shape{};
      out.type = ShapeType::kCylinder;
      out.radius = radius;
      out.length = length;
      out.X_LG.linear() = R_LG;
      out.X_LG.translation() = mean + R_LP * c_P;
    }
  }
  return out;
}

// Every size scaled by s about the primitive's centre (hulls: their volume centroid).
Shape inflate(const Shape& in, double s) {
  Shape out = in;
  switch (in.type) {
    case ShapeType::kBox: out.half_extents = in.half_extents * s; break;
    case ShapeType::kCylinder:
      out.radius = in.radius * s;
      out.length = in.length * s;
      break;
    case ShapeType::kSphere: out.radius = in.radius * s; break;
    case ShapeType::kMesh: {
      auto mesh = std::make_shared<MeshData>(*in.mesh);
      const Vec3 c = mesh_centroid(*mesh);
      for (auto& v : mesh->vertices) v = (c + s * (v.cast<double>() - c)).cast<float>();
      out.mesh = mesh;
      break;
    }
  }
  return out;
}

// Bounding sphere (link frame) of a shape.
void bounding_sphere(const Shape& shape, Vec3& c_L, double& radius) {
  switch (shape.type) {
    case ShapeType::kBox:
      c_L = shape.X_LG.translation();
      radius = shape.half_extents.norm();
      return;
    case ShapeType::kCylinder:
      c_L = shape.X_LG.translation();
      radius = std::hypot(shape.radius, shape.length / 2);
      return;
    case ShapeType::kSphere:
      c_L = shape.X_LG.translation();
      radius = shape.radius;
      return;
    case ShapeType::kMesh: {
      Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
      const auto points = mesh_points_in_link(shape);
      for (const auto& p : points) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      c_L = points.empty() ? Vec3::Zero() : Vec3((lo + hi) / 2);
      radius = 0;
      for (const auto& p : points) radius = std::max(radius, (p - c_L).norm());
      return;
    }
  }
}

// Bounding capsule (link frame) of a primitive: the cylinder's own axis, a box's longest
// axis (radius: the half-diagonal of the other two); the sphere (c, r) otherwise.
void bounding_capsule(const Shape& shape, const Vec3& c_L, double r, btVector3& a_L, btVector3& b_L, btScalar& radius) {
  Vec3 a = c_L, b = c_L;
  double rad = r;
  if (shape.type == ShapeType::kCylinder) {
    const Vec3 h_L = shape.X_LG.linear() * Vec3(0, 0, shape.length / 2);
    a = shape.X_LG.translation() - h_L;
    b = shape.X_LG.translation() + h_L;
    rad = shape.radius;
  } else if (shape.type == ShapeType::kBox) {
    int k = 0;
    shape.half_extents.maxCoeff(&k);
    Vec3 axis = Vec3::Zero();
    axis[k] = shape.half_extents[k];
    const Vec3 h_L = shape.X_LG.linear() * axis;
    a = shape.X_LG.translation() - h_L;
    b = shape.X_LG.translation() + h_L;
    rad = std::sqrt(shape.half_extents.squaredNorm() - shape.half_extents[k] * shape.half_extents[k]);
  }
  a_L = to_bt(a);
  b_L = to_bt(b);
  radius = static_cast<btScalar>(rad);
}

// Triangles of a primitive visual, so mesh mode also covers box/cylinder/sphere shells.
void tessellate(const Shape& shape, std::vector<Vec3>& vertices, std::vector<Eigen::Vector3i>& triangles) {
  const int base = static_cast<int>(vertices.size());
  auto add_tri = [&](int a, int b, int c) { triangles.emplace_back(base + a, base + b, base + c); };
  switch (shape.type) {
    case ShapeType::kMesh:
      for (const auto& p : mesh_points_in_link(shape)) vertices.push_back(p);
      for (const auto& t : shape.mesh->triangles) triangles.emplace_back(t.array() + base);
      return;
    case ShapeType::kBox: {
      const Vec3& h = shape.half_extents;
      for (int i = 0; i < 8; ++i)
        vertices.push_back(shape.X_LG * Vec3((i & 1) ? h.x() : -h.x(), (i & 2) ? h.y() : -h.y(), (i & 4) ? h.z() : -h.z()));
      const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
      for (const auto& q : quads) {
        add_tri(q[0], q[1], q[2]);
        add_tri(q[0], q[2], q[3]);
      }
      return;
    }
    case ShapeType::kCylinder: {
      const int n = 32;
      for (int i = 0; i < n; ++i) {
        const double a = 2 * kPi * i / n;
        for (double z : {-shape.length / 2, shape.length / 2})
          vertices.push_back(shape.X_LG * Vec3(shape.radius * std::cos(a), shape.radius * std::sin(a), z));
      }
      for (int i = 0; i < n; ++i) {
        const int j = (i + 1) % n;
        add_tri(2 * i, 2 * j, 2 * j + 1);
        add_tri(2 * i, 2 * j + 1, 2 * i + 1);
        if (i > 0 && j > 0) {
          add_tri(0, 2 * j, 2 * i);
          add_tri(1, 2 * i + 1, 2 * j + 1);
        }
      }
      return;
    }
    case ShapeType::kSphere: {
      const int rings = 8, segments = 16;
      for (int r = 0; r <= rings; ++r) {
        const double th = kPi * r / rings;
        for (int k = 0; k < segments; ++k) {
          const double ph = 2 * kPi * k / segments;
          vertices.push_back(shape.X_LG * Vec3(shape.radius * std::sin(th) * std::cos(ph),
                                               shape.radius * std::sin(th) * std::sin(ph), shape.radius * std::cos(th)));
        }
      }
      for (int r = 0; r < rings; ++r)
        for (int k = 0; k < segments; ++k) {
          const int a = r * segments + k, b = r * segments + (k + 1) % segments;
          add_tri(a, a + segments, b + segments);
          add_tri(a, b + segments, b);
        }
      return;
    }
  }
}

// ---- narrow phase ----------------------------------------------------------------------

struct MinDistanceResult final : btDiscreteCollisionDetectorInterface::Result {
  btScalar distance = BT_LARGE_FLOAT;
  bool any = false;
  void setShapeIdentifiersA(int, int) override {}
  void setShapeIdentifiersB(int, int) override {}
  void addContactPoint(const btVector3&, const btVector3&, btScalar depth) override {
    distance = std::min(distance, depth);
    any = true;
  }
};

// btGjkPairDetector (GJK on the cores, margins added) was measured to report positive
// distances of 1-3 mm for Hubo cylinder pairs that overlap by 2-5 mm (checked by brute-force
// point sampling), so the fast path uses Bullet's GJK-EPA2 solver directly: GJK on the core
// shapes decides overlap, EPA (with margins) gives the depth.

// Full detector, kept as the fallback when GJK-EPA2 reports failure.
double detector_distance(const btConvexShape* a, const btTransform& X_WA, const btConvexShape* b,
                         const btTransform& X_WB, CollisionScratch::Impl& s) {
  btGjkPairDetector gjk(a, b, &s.simplex, &s.epa);
  btGjkPairDetector::ClosestPointInput input;
  input.m_transformA = X_WA;
  input.m_transformB = X_WB;
  MinDistanceResult result;
  gjk.getClosestPoints(input, result, nullptr);
  return result.any ? static_cast<double>(result.distance) : -1e-6;  // no answer: assume contact
}

// Separation of the margin-rounded shapes (> 0 apart), or <= 0 when they overlap. With
// want_depth the overlap value is minus the EPA penetration depth, else just -1e-6.
double convex_distance(const btConvexShape* a, const btTransform& X_WA, const btConvexShape* b,
                       const btTransform& X_WB, bool want_depth, CollisionScratch::Impl& s) {
  const btVector3 guess = X_WB.getOrigin() - X_WA.getOrigin();
  btGjkEpaSolver2::sResults r;
  if (btGjkEpaSolver2::Distance(a, X_WA, b, X_WB, guess, r)) {
    const double d = static_cast<double>(r.distance - a->getMargin() - b->getMargin());
    return d;  // within the margins this is already the (shallow) depth
  }
  if (r.status != btGjkEpaSolver2::sResults::Penetrating) return detector_distance(a, X_WA, b, X_WB, s);
  if (!want_depth) return -1e-6;
  btGjkEpaSolver2::sResults p;
  if (btGjkEpaSolver2::Penetration(a, X_WA, b, X_WB, guess, p)) return std::min(static_cast<double>(p.distance), -1e-6);
  return std::min(detector_distance(a, X_WA, b, X_WB, s), -1e-6);
}

// Posed bounding spheres carry their radius in w (one 16-byte load per sphere).
inline bool spheres_apart(const btVector3& ca, const btVector3& cb, btScalar extra = 0) {
  const btScalar r = ca.w() + cb.w() + extra;
  return ca.distance2(cb) > r * r;
}

// Conservative: true only when the bounding capsules of two prims are apart (by more than
// `extra`), so the prims are too. 1e-5 m of slack absorbs float rounding.
bool capsules_apart(const CollisionWorld::Impl& w, CollisionScratch::Impl& s, std::size_t a, std::size_t b,
                    btScalar extra = 0) {
  const BulletPrim& pa = w.prims[a];
  const BulletPrim& pb = w.prims[b];
  prim_capsule(w, s, a);
  prim_capsule(w, s, b);
  const btScalar r = pa.cap_radius + pb.cap_radius + extra + btScalar(1e-5);
  btScalar u = 0, v = 0;
  return segment_closest(s.cap_a_W[a], s.cap_b_W[a], s.cap_a_W[b], s.cap_b_W[b], u, v) > r * r;
}

// Shells of links a and b: do they touch? With want_depth, `depth` gets the hulls'
// penetration depth when they do.
bool mesh_pair_colliding(const CollisionWorld::Impl& w, int a, int b, CollisionScratch::Impl& s,
                         bool want_depth = false, double* depth = nullptr) {
  const LinkGeometry& ga = w.links[static_cast<std::size_t>(a)];
  const LinkGeometry& gb = w.links[static_cast<std::size_t>(b)];
  const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
  // Conservative: shells inside disjoint hulls cannot touch (the hull cores are rounded
  // by hull_tolerance against rounding).
  if (ga.hull && gb.hull && !prims_overlap(ga.hull_core, s.X_WL[ia], gb.hull_core, s.X_WL[ib])) return false;
  s.triangle_pairs.resizeNoInitialize(0);
  btGImpactQuantizedBvh::find_collision(ga.bvh.get(), s.X_WL[ia], gb.bvh.get(), s.X_WL[ib], s.triangle_pairs);
  const Iso3 X_AB = s.kinematics.X_WL[ia].inverse() * s.kinematics.X_WL[ib];
  bool hit = false;
  for (int k = 0; k < s.triangle_pairs.size(); ++k) {
    const GIM_PAIR& pr = s.triangle_pairs[k];
    const Eigen::Vector3i& ta = ga.tris->triangles[static_cast<std::size_t>(pr.m_index1)];
    const Eigen::Vector3i& tb = gb.tris->triangles[static_cast<std::size_t>(pr.m_index2)];
    Vec3 pa[3], pb[3];
    for (int i = 0; i < 3; ++i) {
      pa[i] = to_eigen(ga.tris->vertices[static_cast<std::size_t>(ta[i])]);
      pb[i] = X_AB * to_eigen(gb.tris->vertices[static_cast<std::size_t>(tb[i])]);
    }
    if (!triangles_intersect(pa, pb)) continue;
    if (!want_depth) return true;
    hit = true;
    break;
  }
  // Depth: EPA on the links' hulls. Shells lie inside their hulls, so a motion that
  // separates the hulls separates the shells: an upper bound on the shells' penetration
  // depth (exact for convex shells). Bullet's triangle-contact depth was tried and is
  // no depth (0.2 m for two 0.2 m cubes overlapping by 5 mm: a side face's extent).
  if (hit && ga.hull && gb.hull) {
    const double d = penetration_depth(ga.hull_core, s.X_WL[ia], gb.hull_core, s.X_WL[ib]);
    *depth = d >= 0 ? std::max(0.0, d - w.hull_tolerance)
                    : std::max(0.0, -convex_distance(ga.hull.get(), s.X_WL[ia], gb.hull.get(), s.X_WL[ib], true, s));
  }
  return hit;
}

}  // namespace

// ---- Bullet shapes ----------------------------------------------------------------------

Iso3 bullet_frame(const Shape& shape) {
  if (shape.type != ShapeType::kMesh) return shape.X_LG;
  Iso3 X_LB = Iso3::Identity();
  X_LB.translation() = shape.X_LG * mesh_centroid(*shape.mesh);
  return X_LB;
}

std::unique_ptr<btConvexShape> make_bullet_shape(const Shape& shape, double margin) {
  const auto m = static_cast<btScalar>(margin);
  switch (shape.type) {
    case ShapeType::kBox: {
      auto box = std::make_unique<btBoxShape>(to_bt(shape.half_extents));
      // The margin lives inside the box (outer size kept); it cannot exceed the box.
      box->setMargin(std::min(m, static_cast<btScalar>(0.5 * shape.half_extents.minCoeff())));
      return box;
    }
    case ShapeType::kCylinder: {
      const auto r = static_cast<btScalar>(shape.radius), h = static_cast<btScalar>(shape.length / 2);
      auto cyl = std::make_unique<btCylinderShapeZ>(btVector3(r, r, h));
      cyl->setMargin(std::min(m, btScalar(0.5) * std::min(r, h)));
      return cyl;
    }
    case ShapeType::kSphere: return std::make_unique<btSphereShape>(static_cast<btScalar>(shape.radius));
    case ShapeType::kMesh: {
      std::vector<btVector3> points;
      const Vec3 p_LB = bullet_frame(shape).translation();
      for (const auto& p : mesh_points_in_link(shape)) points.push_back(to_bt(Vec3(p - p_LB)));
      auto hull = std::make_unique<btConvexHullShape>(points.front().m_floats, static_cast<int>(points.size()),
                                                      static_cast<int>(sizeof(btVector3)));
      hull->setMargin(m);
      return hull;
    }
  }
  TM_ASSERT(false);
  return nullptr;
}

void LinkTriangles::get_primitive_box(int prim_index, btAABB& primbox) const {
  const Eigen::Vector3i& t = triangles[static_cast<std::size_t>(prim_index)];
  primbox.calc_from_triangle(vertices[static_cast<std::size_t>(t[0])], vertices[static_cast<std::size_t>(t[1])],
                             vertices[static_cast<std::size_t>(t[2])]);
}

void LinkTriangles::get_primitive_triangle(int prim_index, btPrimitiveTriangle& triangle) const {
  const Eigen::Vector3i& t = triangles[static_cast<std::size_t>(prim_index)];
  for (int i = 0; i < 3; ++i) triangle.m_vertices[i] = vertices[static_cast<std::size_t>(t[i])];
  triangle.m_margin = 0;
}

// ---- the reference btCollisionWorld -------------------------------------------------------

namespace {
struct AcmFilter final : btOverlapFilterCallback {
  const CollisionWorld::Impl* world = nullptr;
  bool needBroadphaseCollision(btBroadphaseProxy* p0, btBroadphaseProxy* p1) const override {
    const auto* o0 = static_cast<const btCollisionObject*>(p0->m_clientObject);
    const auto* o1 = static_cast<const btCollisionObject*>(p1->m_clientObject);
    const int a = o0->getUserIndex(), b = o1->getUserIndex();
    return a != b && world->pair_checked[static_cast<std::size_t>(a * world->num_links() + b)] != 0;
  }
};
}  // namespace

struct ReferenceWorld {
  // Declaration order matters: the world goes first on destruction, then objects and shapes.
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btTriangleIndexVertexArray>> arrays;
  std::vector<std::vector<btScalar>> vertex_storage;
  std::vector<std::vector<int>> index_storage;
  std::vector<std::unique_ptr<btCollisionObject>> objects;
  std::vector<btTransform> X_LO;  // object frame in its link frame
  btDefaultCollisionConfiguration config;
  btCollisionDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btCollisionWorld world{&dispatcher, &broadphase, &config};
  AcmFilter filter;

  explicit ReferenceWorld(const CollisionWorld::Impl& w) {
    filter.world = &w;
    // Installed before any object is added, or filtered pairs would stay cached.
    world.getPairCache()->setOverlapFilterCallback(&filter);
    if (w.options.mode == CollisionMode::kMesh) btGImpactCollisionAlgorithm::registerAlgorithm(&dispatcher);
    for (int l = 0; l < w.num_links(); ++l) {
      const LinkGeometry& g = w.links[static_cast<std::size_t>(l)];
      if (!g.has_geometry) continue;
      if (w.options.mode == CollisionMode::kProxy) {
        for (const Shape& shape : g.shapes) {
          auto bt_shape = make_bullet_shape(shape, w.options.margin);
          add(bt_shape.get(), l, to_bt(bullet_frame(shape)));
          shapes.push_back(std::move(bt_shape));
        }
      } else {
        std::vector<btScalar> verts;
        for (const btVector3& v : g.tris->vertices) verts.insert(verts.end(), {v.x(), v.y(), v.z()});
        std::vector<int> idx;
        for (const auto& t : g.tris->triangles) idx.insert(idx.end(), {t[0], t[1], t[2]});
        vertex_storage.push_back(std::move(verts));
        index_storage.push_back(std::move(idx));
        auto array = std::make_unique<btTriangleIndexVertexArray>(
            static_cast<int>(g.tris->triangles.size()), index_storage.back().data(), static_cast<int>(3 * sizeof(int)),
            static_cast<int>(g.tris->vertices.size()), vertex_storage.back().data(), static_cast<int>(3 * sizeof(btScalar)));
        auto gimpact = std::make_unique<btGImpactMeshShape>(array.get());
        gimpact->setMargin(0);
        gimpact->updateBound();
        add(gimpact.get(), l, btTransform::getIdentity());
        arrays.push_back(std::move(array));
        shapes.push_back(std::move(gimpact));
      }
    }
  }
  ~ReferenceWorld() {
    for (auto& o : objects) world.removeCollisionObject(o.get());
  }
  ReferenceWorld(const ReferenceWorld&) = delete;
  ReferenceWorld& operator=(const ReferenceWorld&) = delete;

  void add(btCollisionShape* shape, int link, const btTransform& X_LO_in) {
    auto object = std::make_unique<btCollisionObject>();
    object->setCollisionShape(shape);
    object->setUserIndex(link);
    world.addCollisionObject(object.get());
    objects.push_back(std::move(object));
    X_LO.push_back(X_LO_in);
  }
};

// ---- world construction ---------------------------------------------------------------------

void rank_pairs_by_hits(CollisionWorld::Impl& w);

CollisionWorld::Impl::Impl() = default;
CollisionWorld::Impl::~Impl() = default;

CollisionWorld::CollisionWorld(const Model& model, const CollisionOptions& options, AllowedCollisionMatrix acm)
    : impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  const int n = static_cast<int>(model.links.size());
  if (!(options.inflation > -1.0) || !std::isfinite(options.inflation))
    throw InputError("inflation", "must be finite and > -1");
  if (!(options.margin >= 0.0) || !std::isfinite(options.margin)) throw InputError("margin", "must be finite and >= 0");
  if (acm.size() == 0) acm = adjacent_acm(model);
  if (acm.size() != n)
    throw InputError("acm", "has " + std::to_string(acm.size()) + " links, the model " + std::to_string(n));
  w.model = &model;
  w.options = options;
  w.acm = std::move(acm);
  w.links.resize(static_cast<std::size_t>(n));
  const double scale = std::cbrt(1.0 + options.inflation);
  const double slack = options.margin + 1e-5;  // hull margins and float rounding

  for (int l = 0; l < n; ++l) {
    const Link& link = model.links[static_cast<std::size_t>(l)];
    LinkGeometry& g = w.links[static_cast<std::size_t>(l)];
    std::vector<Vec3> centres;
    std::vector<double> radii;
    if (options.mode == CollisionMode::kProxy) {
      for (const Shape& in : link.collisions) {
        Shape base = in;
        if (in.type == ShapeType::kMesh) {
          if (!in.mesh || in.mesh->vertices.empty()) continue;
          const auto points = mesh_points_in_link(in);
          if (options.mesh_fit == MeshProxyFit::kPrimitive) {
            base = fit_primitive(points);
          } else {
            base = Shape{};
            base.type = ShapeType::kMesh;
            base.mesh = convex_hull(points, in.mesh->path + "#hull");
            if (static_cast<int>(base.mesh->vertices.size()) > kMaxHullVertices)
              base.mesh = simplify_hull_conservative(*base.mesh);
            if (base.mesh->triangles.empty()) base = fit_primitive(points);  // flat mesh: no hull volume
          }
        }
        g.shapes.push_back(inflate(base, scale));
      }
      g.prim_begin = static_cast<int>(w.prims.size());
      for (const Shape& shape : g.shapes) {
        BulletPrim prim;
        prim.shape = make_bullet_shape(shape, options.margin);
        prim.core = prim_core(prim.shape.get());
        prim.link = l;
        prim.X_LG = to_bt(bullet_frame(shape));
        Vec3 c;
        double r;
        bounding_sphere(shape, c, r);
        prim.p_LS = to_bt(c);
        prim.radius = static_cast<btScalar>(r + slack);
        bounding_capsule(shape, c, r, prim.cap_a_L, prim.cap_b_L, prim.cap_radius);
        prim.cap_radius += static_cast<btScalar>(slack);
        centres.push_back(c);
        radii.push_back(r + slack);
        w.prims.push_back(std::move(prim));
      }
      g.prim_end = static_cast<int>(w.prims.size());
    } else {
      std::vector<Vec3> vertices;
      std::vector<Eigen::Vector3i> triangles;
      for (const Shape& in : link.visuals) {
        if (in.type == ShapeType::kMesh && (!in.mesh || in.mesh->triangles.empty())) continue;
        g.shapes.push_back(in);
        tessellate(in, vertices, triangles);
      }
      if (!triangles.empty()) {
        g.tris = std::make_unique<LinkTriangles>();
        for (const auto& v : vertices) g.tris->vertices.push_back(to_bt(v));
        g.tris->triangles = triangles;
        g.bvh = std::make_unique<btGImpactQuantizedBvh>(g.tris.get());
        g.bvh->buildSet();
        auto hull = convex_hull(vertices, "");
        if (static_cast<int>(hull->vertices.size()) > kMaxHullVertices) hull = simplify_hull_conservative(*hull);
        if (!hull->triangles.empty()) {
          std::vector<btVector3> points;
          for (const auto& v : hull->vertices) points.push_back(to_bt(v.cast<double>()));
          g.hull = std::make_unique<btConvexHullShape>(points.front().m_floats, static_cast<int>(points.size()),
                                                       static_cast<int>(sizeof(btVector3)));
          g.hull->setMargin(0);
          g.hull_core = prim_core(g.hull.get());
          g.hull_core.margin = w.hull_tolerance / 2;
        }
        Shape all;
        all.type = ShapeType::kMesh;
        auto data = std::make_shared<MeshData>();
        for (const auto& v : vertices) data->vertices.push_back(v.cast<float>());
        all.mesh = data;
        Vec3 c;
        double r;
        bounding_sphere(all, c, r);
        centres.push_back(c);
        radii.push_back(r + 1e-5);
      }
    }
    g.has_geometry = !centres.empty();
    if (!g.has_geometry) continue;
    Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (std::size_t i = 0; i < centres.size(); ++i) {
      lo = lo.cwiseMin(centres[i] - Vec3::Constant(radii[i]));
      hi = hi.cwiseMax(centres[i] + Vec3::Constant(radii[i]));
    }
    const Vec3 c = (lo + hi) / 2;
    double r = 0;
    for (std::size_t i = 0; i < centres.size(); ++i) r = std::max(r, (centres[i] - c).norm() + radii[i]);
    g.p_LS = to_bt(c);
    g.radius = static_cast<btScalar>(r + 1e-5);
  }

  w.pair_checked.assign(static_cast<std::size_t>(n * n), 0);
  w.link_pairs.assign(static_cast<std::size_t>(n), {});
  for (int a = 0; a < n; ++a) {
    for (int b = a + 1; b < n; ++b) {
      if (w.acm.allowed(a, b) || !w.links[static_cast<std::size_t>(a)].has_geometry ||
          !w.links[static_cast<std::size_t>(b)].has_geometry)
        continue;
      w.link_pairs[static_cast<std::size_t>(a)].push_back(static_cast<int>(w.pairs.size()));
      w.link_pairs[static_cast<std::size_t>(b)].push_back(static_cast<int>(w.pairs.size()));
      w.pairs.emplace_back(a, b);
      w.pair_checked[static_cast<std::size_t>(a * n + b)] = 1;
      w.pair_checked[static_cast<std::size_t>(b * n + a)] = 1;
    }
  }
  rank_pairs_by_hits(w);
}

// First-hit queries end sooner when likely hits come first: the pairs are ranked by how
// often they collide over kRankSamples random poses (fixed seed, proxy mode only: mesh
// pairs cost too much to sample here), and each link's list follows that rank.
void rank_pairs_by_hits(CollisionWorld::Impl& w) {
  const int np = static_cast<int>(w.pairs.size());
  std::vector<int> hits(static_cast<std::size_t>(np), 0);
  if (w.options.mode == CollisionMode::kProxy && np > 0) {
    constexpr int kRankSamples = 256;
    CollisionScratch::Impl s(w);
    for (int i = 0; i < kRankSamples; ++i) {
      collision_prepare(w, sample_configuration(*w.model, 0x9a1f5eedULL, static_cast<std::uint64_t>(i)), s);
      for (int pi = 0; pi < np; ++pi) {
        double depth = 0;
        hits[static_cast<std::size_t>(pi)] += collision_pair(w, pi, false, s, depth) ? 1 : 0;
      }
    }
  }
  w.pairs_by_rank.resize(static_cast<std::size_t>(np));
  for (int pi = 0; pi < np; ++pi) w.pairs_by_rank[static_cast<std::size_t>(pi)] = pi;
  std::stable_sort(w.pairs_by_rank.begin(), w.pairs_by_rank.end(),
                   [&](int x, int y) { return hits[static_cast<std::size_t>(x)] > hits[static_cast<std::size_t>(y)]; });
  std::vector<int> rank(static_cast<std::size_t>(np));
  for (int r = 0; r < np; ++r) rank[static_cast<std::size_t>(w.pairs_by_rank[static_cast<std::size_t>(r)])] = r;
  for (auto& list : w.link_pairs)
    std::sort(list.begin(), list.end(),
              [&](int x, int y) { return rank[static_cast<std::size_t>(x)] < rank[static_cast<std::size_t>(y)]; });
}

CollisionWorld::~CollisionWorld() = default;

const Model& CollisionWorld::model() const { return *impl_->model; }
const CollisionOptions& CollisionWorld::options() const { return impl_->options; }
const AllowedCollisionMatrix& CollisionWorld::acm() const { return impl_->acm; }
const std::vector<std::pair<int, int>>& CollisionWorld::checked_pairs() const { return impl_->pairs; }
bool CollisionWorld::link_has_geometry(int link) const {
  TM_ASSERT(link >= 0 && link < impl_->num_links());
  return impl_->links[static_cast<std::size_t>(link)].has_geometry;
}
const std::vector<Shape>& CollisionWorld::link_shapes(int link) const {
  TM_ASSERT(link >= 0 && link < impl_->num_links());
  return impl_->links[static_cast<std::size_t>(link)].shapes;
}

// ---- scratch ------------------------------------------------------------------------------

CollisionScratch::Impl::Impl(const CollisionWorld::Impl& w)
    : world(&w),
      kinematics(*w.model),
      version(w.links.size(), 0),
      X_WL(w.links.size(), btTransform::getIdentity()),
      p_WS(w.links.size(), btVector3(0, 0, 0)),
      X_WG(w.prims.size(), btTransform::getIdentity()),
      X_WG_version(w.prims.size(), ~std::uint64_t{0}),
      p_WSp(w.prims.size(), btVector3(0, 0, 0)),
      p_WSp_version(w.prims.size(), ~std::uint64_t{0}),
      cap_a_W(w.prims.size(), btVector3(0, 0, 0)),
      cap_b_W(w.prims.size(), btVector3(0, 0, 0)),
      cap_version(w.prims.size(), ~std::uint64_t{0}),
      cache(w.pairs.size()),
      link_dirty(w.links.size(), 0),
      queued(w.pairs.size(), 0) {}

CollisionScratch::CollisionScratch(const CollisionWorld& world)
    : impl_(std::make_unique<Impl>(world.impl())) {}
CollisionScratch::~CollisionScratch() = default;
CollisionScratch::CollisionScratch(CollisionScratch&&) noexcept = default;
CollisionScratch& CollisionScratch::operator=(CollisionScratch&&) noexcept = default;
const KinematicsData& CollisionScratch::kinematics() const { return impl_->kinematics; }
std::uint64_t CollisionScratch::cached_pairs_total() const { return impl_->cached_total; }

// ---- queries ------------------------------------------------------------------------------

void collision_prepare(const CollisionWorld::Impl& w, const VecX& q, CollisionScratch::Impl& s) {
  TM_ASSERT(s.world == &w);
  const Model& model = *w.model;
  if (q.size() != model.nq())
    throw InputError("q", "expected " + std::to_string(model.nq()) + " joint values, got " + std::to_string(q.size()));
  for (int i = 0; i < q.size(); ++i) {
    if (!std::isfinite(q[i])) throw InputError("q[" + model.q_joint(i).name + "]", "must be finite");
  }
  update_kinematics(model, q, s.kinematics);
  for (int l = 0; l < w.num_links(); ++l) {
    const auto li = static_cast<std::size_t>(l);
    const LinkGeometry& g = w.links[li];
    if (!g.has_geometry || (s.posed && !s.kinematics.moved[li])) continue;
    ++s.version[li];
    if (!s.link_dirty[li]) {
      s.link_dirty[li] = 1;
      s.dirty_links.push_back(l);
    }
    s.X_WL[li] = to_bt(s.kinematics.X_WL[li]);
    s.p_WS[li] = s.X_WL[li](g.p_LS);
    s.p_WS[li].setW(g.radius);
  }
  s.posed = true;
}

bool collision_pair(const CollisionWorld::Impl& w, int pi, bool want_depth, CollisionScratch::Impl& s, double& depth) {
  const auto [a, b] = w.pairs[static_cast<std::size_t>(pi)];
  const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
  const LinkGeometry& ga = w.links[ia];
  const LinkGeometry& gb = w.links[ib];
  depth = 0;
  if (spheres_apart(s.p_WS[ia], s.p_WS[ib])) return false;
  if (w.options.mode == CollisionMode::kMesh) return mesh_pair_colliding(w, a, b, s, want_depth, &depth);
  bool hit = false;
  for (int i = ga.prim_begin; i < ga.prim_end; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    if (spheres_apart(prim_sphere(w, s, ii), s.p_WS[ib])) continue;
    for (int j = gb.prim_begin; j < gb.prim_end; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      if (spheres_apart(s.p_WSp[ii], prim_sphere(w, s, jj))) continue;
      if (capsules_apart(w, s, ii, jj)) continue;
      // The verdict comes from the yes/no test in both queries (so is_free and check
      // agree); EPA runs only on overlapping pairs, for the depth.
      const btTransform& X_WA = prim_pose(w, s, ii);
      const btTransform& X_WB = prim_pose(w, s, jj);
      if (!prims_overlap(w.prims[ii].core, X_WA, w.prims[jj].core, X_WB)) continue;
      hit = true;
      if (!want_depth) return true;
      double d = penetration_depth(w.prims[ii].core, X_WA, w.prims[jj].core, X_WB);
      if (d < 0) d = -convex_distance(w.prims[ii].shape.get(), X_WA, w.prims[jj].shape.get(), X_WB, true, s);
      depth = std::max(depth, d);
    }
  }
  return hit;
}

double collision_pair_distance(const CollisionWorld::Impl& w, int pi, double cutoff, CollisionScratch::Impl& s) {
  const auto [a, b] = w.pairs[static_cast<std::size_t>(pi)];
  const auto ia = static_cast<std::size_t>(a), ib = static_cast<std::size_t>(b);
  const LinkGeometry& ga = w.links[ia];
  const LinkGeometry& gb = w.links[ib];
  const auto cut = static_cast<btScalar>(cutoff);
  if (spheres_apart(s.p_WS[ia], s.p_WS[ib], cut)) return cutoff;
  if (w.options.mode == CollisionMode::kMesh) {
    double d = 0;
    if (ga.hull && gb.hull) d = convex_distance(ga.hull.get(), s.X_WL[ia], gb.hull.get(), s.X_WL[ib], false, s);
    if (d > w.hull_tolerance) return std::min(d, cutoff);
    return mesh_pair_colliding(w, a, b, s) ? -1e-6 : 0.0;
  }
  double best = cutoff;
  for (int i = ga.prim_begin; i < ga.prim_end; ++i) {
    const auto ii = static_cast<std::size_t>(i);
    for (int j = gb.prim_begin; j < gb.prim_end; ++j) {
      const auto jj = static_cast<std::size_t>(j);
      if (spheres_apart(prim_sphere(w, s, ii), prim_sphere(w, s, jj), cut)) continue;
      if (capsules_apart(w, s, ii, jj, cut)) continue;
      best = std::min(best, convex_distance(w.prims[ii].shape.get(), prim_pose(w, s, ii), w.prims[jj].shape.get(),
                                            prim_pose(w, s, jj), false, s));
    }
  }
  return best;
}


bool CollisionWorld::is_free(const VecX& q, CollisionScratch& scratch) const {
  const Impl& w = *impl_;
  CollisionScratch::Impl& s = scratch.impl();
  collision_prepare(w, q, s);
  return first_hit_walk(w, s, [&](int pi) {
    double depth = 0;
    return collision_pair(w, pi, false, s, depth);
  });
}

CollisionResult CollisionWorld::check(const VecX& q, CollisionScratch& scratch) const {
  const Impl& w = *impl_;
  CollisionScratch::Impl& s = scratch.impl();
  collision_prepare(w, q, s);
  auto& hits = s.colliding_cached;  // drop entries no longer valid hits
  hits.erase(std::remove_if(hits.begin(), hits.end(),
                            [&](int pi) { return !pair_cache_valid(w, s, pi) || !s.cache[static_cast<std::size_t>(pi)].colliding; }),
             hits.end());
  CollisionResult result;
  const int np = static_cast<int>(w.pairs.size());
  for (int pi = 0; pi < np; ++pi) {
    auto& c = s.cache[static_cast<std::size_t>(pi)];
    const bool valid = pair_cache_valid(w, s, pi);
    if (valid && (!c.colliding || c.has_depth)) {
      ++result.pairs_cached;
      ++s.cached_total;
    } else {
      double depth = 0;
      const bool hit = collision_pair(w, pi, true, s, depth);
      ++result.pairs_tested;
      pair_cache_store(w, s, pi, hit, true, depth);
      if (hit && !valid) s.colliding_cached.push_back(pi);
    }
    if (c.colliding) {
      const auto [a, b] = w.pairs[static_cast<std::size_t>(pi)];
      result.contacts.push_back({a, b, static_cast<double>(c.depth)});
    }
  }
  result.free = result.contacts.empty();
  return result;
}

CollisionResult CollisionWorld::check_reference(const VecX& q, CollisionScratch& scratch) const {
  const Impl& w = *impl_;
  CollisionScratch::Impl& s = scratch.impl();
  collision_prepare(w, q, s);
  std::lock_guard<std::mutex> lock(w.reference_mutex);
  if (!w.reference) w.reference = std::make_unique<ReferenceWorld>(w);
  ReferenceWorld& ref = *w.reference;
  for (std::size_t i = 0; i < ref.objects.size(); ++i) {
    const auto link = static_cast<std::size_t>(ref.objects[i]->getUserIndex());
    ref.objects[i]->setWorldTransform(s.X_WL[link] * ref.X_LO[i]);
  }
  // Stale contacts from the previous pose would read as collisions.
  for (int i = 0; i < ref.dispatcher.getNumManifolds(); ++i) ref.dispatcher.getManifoldByIndexInternal(i)->clearManifold();
  ref.world.performDiscreteCollisionDetection();
  const int n = w.num_links();
  std::vector<double> depth(static_cast<std::size_t>(n * n), -1.0);
  for (int i = 0; i < ref.dispatcher.getNumManifolds(); ++i) {
    const btPersistentManifold* m = ref.dispatcher.getManifoldByIndexInternal(i);
    int a = m->getBody0()->getUserIndex(), b = m->getBody1()->getUserIndex();
    if (a > b) std::swap(a, b);
    for (int k = 0; k < m->getNumContacts(); ++k) {
      const btScalar d = m->getContactPoint(k).getDistance();
      if (d < 0) {
        double& slot = depth[static_cast<std::size_t>(a * n + b)];
        slot = std::max(slot, static_cast<double>(-d));
      }
    }
  }
  CollisionResult result;
  for (const auto& [a, b] : w.pairs) {
    const double d = depth[static_cast<std::size_t>(a * n + b)];
    if (d >= 0) result.contacts.push_back({a, b, d});
  }
  result.pairs_tested = ref.dispatcher.getNumManifolds();
  result.free = result.contacts.empty();
  return result;
}

// ---- export -----------------------------------------------------------------------------------

std::string proxies_json(const CollisionWorld& world) {
  using nlohmann::json;
  const Model& model = world.model();
  json links = json::array();
  for (int l = 0; l < static_cast<int>(model.links.size()); ++l) {
    const auto& shapes = world.link_shapes(l);
    if (shapes.empty()) continue;
    json js = json::array();
    for (const Shape& shape : shapes) {
      const Eigen::Quaterniond quat(shape.X_LG.linear());
      const Vec3& p = shape.X_LG.translation();
      json e{{"type", to_string(shape.type)},
             {"xyz", {p.x(), p.y(), p.z()}},
             {"quat_wxyz", {quat.w(), quat.x(), quat.y(), quat.z()}}};
      switch (shape.type) {
        case ShapeType::kBox: e["half_extents"] = {shape.half_extents.x(), shape.half_extents.y(), shape.half_extents.z()}; break;
        case ShapeType::kCylinder:
          e["radius"] = shape.radius;
          e["length"] = shape.length;
          break;
        case ShapeType::kSphere: e["radius"] = shape.radius; break;
        case ShapeType::kMesh: {
          e["source"] = shape.mesh->path;
          if (world.options().mode == CollisionMode::kMesh) {
            e["triangle_count"] = shape.mesh->triangles.size();
            break;
          }
          json v = json::array(), t = json::array();
          for (const auto& x : shape.mesh->vertices) v.push_back({x.x(), x.y(), x.z()});
          for (const auto& x : shape.mesh->triangles) t.push_back({x.x(), x.y(), x.z()});
          e["vertices"] = std::move(v);
          e["triangles"] = std::move(t);
          break;
        }
      }
      js.push_back(std::move(e));
    }
    links.push_back({{"name", model.links[static_cast<std::size_t>(l)].name}, {"shapes", std::move(js)}});
  }
  json out{{"model", model.name},
           {"model_hash", hash_to_hex(model.hash())},
           {"mode", to_string(world.options().mode)},
           {"inflation", world.options().inflation},
           {"margin", world.options().margin},
           {"mesh_fit", world.options().mesh_fit == MeshProxyFit::kConvexHull ? "convex_hull" : "primitive"},
           {"frames", "link frames, metres; cylinders along their z axis; hull vertices in the link frame"},
           {"links", std::move(links)}};
  return out.dump(1);
}

void write_proxies_json(const CollisionWorld& world, const std::filesystem::path& path) {
  write_file_atomic(path, proxies_json(world) + '\n', "proxies");
}

}  // namespace throwmap

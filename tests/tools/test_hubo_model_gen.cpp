// throwmap-genmodel: the committed assets/hubo_khr4 and tests/data meshes are exactly what
// the generator writes, and the meshes are what the facts and the model need (bounding
// boxes, triangle counts, closed and outward, convex proxies containing their shells).
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>

namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const fs::path kAssets = fs::path(ASSETS_DIR) / "hubo_khr4";
const fs::path kTestData = fs::path(TEST_DATA_DIR);

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

json facts() { return json::parse(read_bytes(kAssets / "source" / "jaemi-hubo-khr4.json")); }

std::string stem(const std::string& f) { return f.substr(0, f.rfind('.')); }

using P3 = std::array<double, 3>;

P3 sub(const P3& a, const P3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
P3 cross(const P3& a, const P3& b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
double dot(const P3& a, const P3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double norm(const P3& a) { return std::sqrt(dot(a, a)); }
P3 vec(const json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

// A binary STL, welded by exact float position (how a loader would index it).
struct Stl {
  std::string header;
  std::vector<P3> vertices;
  std::vector<std::array<int, 3>> triangles;
  std::vector<P3> stored_normals;
  bool attributes_zero = true;
  P3 min{1e9, 1e9, 1e9};
  P3 max{-1e9, -1e9, -1e9};
};

Stl read_stl(const fs::path& p) {
  const std::string b = read_bytes(p);
  Stl s;
  if (b.size() < 84) {
    ADD_FAILURE() << p << " too short";
    return s;
  }
  s.header = b.substr(0, 80);
  auto u32 = [&b](std::size_t at) {
    std::uint32_t v = 0;
    for (int k = 3; k >= 0; --k) v = (v << 8) | static_cast<unsigned char>(b[at + static_cast<std::size_t>(k)]);
    return v;
  };
  auto f32 = [&u32](std::size_t at) {
    const std::uint32_t u = u32(at);
    float f = 0.0f;
    std::memcpy(&f, &u, sizeof f);
    return static_cast<double>(f);
  };
  const std::size_t n = u32(80);
  EXPECT_EQ(b.size(), 84 + 50 * n) << p;
  if (b.size() != 84 + 50 * n) return s;
  std::map<P3, int> index;
  for (std::size_t t = 0; t < n; ++t) {
    const std::size_t at = 84 + 50 * t;
    s.stored_normals.push_back({f32(at), f32(at + 4), f32(at + 8)});
    std::array<int, 3> tri{};
    for (std::size_t k = 0; k < 3; ++k) {
      const P3 v{f32(at + 12 + 12 * k), f32(at + 16 + 12 * k), f32(at + 20 + 12 * k)};
      const auto [it, fresh] = index.emplace(v, static_cast<int>(s.vertices.size()));
      if (fresh) s.vertices.push_back(v);
      tri[k] = it->second;
      for (std::size_t c = 0; c < 3; ++c) {
        s.min[c] = std::min(s.min[c], v[c]);
        s.max[c] = std::max(s.max[c], v[c]);
      }
    }
    s.triangles.push_back(tri);
    if (b[at + 48] != 0 || b[at + 49] != 0) s.attributes_zero = false;
  }
  return s;
}

const P3& vtx(const Stl& s, int i) { return s.vertices[static_cast<std::size_t>(i)]; }

// Closed, consistently oriented, non-degenerate, outward; stored normals match the winding.
void expect_closed_outward(const Stl& s, const std::string& name) {
  std::map<std::pair<int, int>, int> edges;
  int degenerate = 0;
  int bad_normals = 0;
  double volume = 0.0;
  for (std::size_t t = 0; t < s.triangles.size(); ++t) {
    const auto& tri = s.triangles[t];
    const P3 n = cross(sub(vtx(s, tri[1]), vtx(s, tri[0])), sub(vtx(s, tri[2]), vtx(s, tri[0])));
    if (!(norm(n) > 0.0)) ++degenerate;
    else if (dot(n, s.stored_normals[t]) / norm(n) < 0.999) ++bad_normals;
    volume += dot(vtx(s, tri[0]), cross(vtx(s, tri[1]), vtx(s, tri[2]))) / 6.0;
    for (int k = 0; k < 3; ++k) ++edges[{tri[static_cast<std::size_t>(k)], tri[static_cast<std::size_t>((k + 1) % 3)]}];
  }
  int open = 0;
  for (const auto& [e, count] : edges) {
    const auto rev = edges.find({e.second, e.first});
    if (count != 1 || rev == edges.end() || rev->second != 1) ++open;
  }
  EXPECT_EQ(degenerate, 0) << name;
  EXPECT_EQ(bad_normals, 0) << name;
  EXPECT_EQ(open, 0) << name << ": edges not shared by exactly two oppositely oriented triangles";
  EXPECT_GT(volume, 0.0) << name << ": signed volume";
  EXPECT_TRUE(s.attributes_zero) << name;
  EXPECT_EQ(s.header.rfind("throwmap-genmodel v1 ", 0), 0u) << name;
}

// Largest distance of any of `points` outside any face plane of `hull`.
double outside_distance(const Stl& hull, const std::vector<P3>& points) {
  double worst = -1.0;
  for (const auto& tri : hull.triangles) {
    const P3& a = vtx(hull, tri[0]);
    P3 n = cross(sub(vtx(hull, tri[1]), a), sub(vtx(hull, tri[2]), a));
    const double len = norm(n);
    n = {n[0] / len, n[1] / len, n[2] / len};
    for (const auto& p : points) worst = std::max(worst, dot(n, sub(p, a)));
  }
  return worst;
}

std::vector<fs::path> files_under(const fs::path& root, const std::set<std::string>& skip_dirs = {}) {
  std::vector<fs::path> out;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), root);
    if (skip_dirs.count(rel.begin()->string())) continue;
    out.push_back(rel);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string quoted(const fs::path& p) {
  std::string s(1, '"');
  s += p.string();
  s += '"';
  return s;
}

// A fresh directory under the system temp dir, removed at scope exit.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& tag)
      : path(fs::temp_directory_path() / ("throwmap_" + tag + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

void expect_same_tree(const fs::path& generated, const fs::path& committed, const std::set<std::string>& skip = {}) {
  const auto gen = files_under(generated);
  const auto com = files_under(committed, skip);
  EXPECT_EQ(gen, com) << "generated and committed file lists differ under " << committed;
  for (const auto& rel : gen) {
    if (!fs::exists(committed / rel)) continue;
    EXPECT_TRUE(read_bytes(generated / rel) == read_bytes(committed / rel))
        << rel << " differs from the committed file: regenerate (see assets/hubo_khr4/README.md)";
  }
}

// One run writes everything; the committed files were written by an earlier run (possibly
// another build type), so equality here is also the reproducibility check.
TEST(GenModel, ReproducesTheCommittedFilesByteForByte) {
  const TempDir out("genmodel_test");
  const std::string cmd = quoted(GENMODEL_EXE) + " --facts " + quoted(kAssets / "source" / "jaemi-hubo-khr4.json") +
                          " --out " + quoted(out.path / "hubo_khr4") + " --test-robots " + quoted(out.path / "data") +
                          " > " + quoted(out.path / "log.txt") + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << read_bytes(out.path / "log.txt");
  // acm*.json are sampled by `throwmap model acm` from the generated model, not written by the generator.
  expect_same_tree(out.path / "hubo_khr4", kAssets, {"source", "acm.json", "acm_mesh.json"});
  expect_same_tree(out.path / "data" / "mesh_only_arm" / "meshes", kTestData / "mesh_only_arm" / "meshes");
}

TEST(GenModel, RejectsBadArguments) {
  const TempDir out("genmodel_bad_args");
  EXPECT_NE(std::system((quoted(GENMODEL_EXE) + " --bogus > /dev/null 2>&1").c_str()), 0);
  EXPECT_NE(std::system((quoted(GENMODEL_EXE) + " --facts /nonexistent.json --out " + quoted(out.path / "never") +
                         " > /dev/null 2>&1")
                            .c_str()),
            0);
  EXPECT_NE(std::system((quoted(GENMODEL_EXE) + " --facts x.json > /dev/null 2>&1").c_str()), 0);
}

TEST(HuboMeshes, ShellsMatchThePublishedBoxesAndTriangleCounts) {
  const auto f = facts();
  int total = 0;
  int target_total = 0;
  std::set<std::string> counted;
  for (const auto& l : f["links"]) {
    if (!l.contains("shell")) continue;
    for (const auto& sh : l["shell"]) {
      const std::string file = stem(sh["cad_mesh"].get<std::string>()) + ".stl";
      const Stl s = read_stl(kAssets / "meshes" / file);
      const P3 lo = vec(sh["bbox_min_local"]);
      const P3 hi = vec(sh["bbox_max_local"]);
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_NEAR(s.min[k], lo[k], 1e-6) << file << " axis " << k;
        EXPECT_NEAR(s.max[k], hi[k], 1e-6) << file << " axis " << k;
      }
      const double target = sh["triangles"].get<double>();
      EXPECT_LE(std::abs(static_cast<double>(s.triangles.size()) - target), 0.02 * target) << file;
      total += static_cast<int>(s.triangles.size());
      target_total += sh["triangles"].get<int>();
      counted.insert(file);
    }
  }
  EXPECT_EQ(target_total, 209709);
  EXPECT_NEAR(total, target_total, 0.02 * target_total);  // Body_UJoint counted once per user
  EXPECT_EQ(counted.size(), 26u);                        // 28 shells, Body_UJoint used three times
}

TEST(HuboMeshes, HandsMatchTheWholeHandBox) {
  const auto hands = facts()["hands"]["whole_hand_with_fingers_bbox"];
  const P3 lo = vec(hands["min"]);
  const P3 hi = vec(hands["max"]);
  const double target = hands["cad_triangles"].get<double>();
  for (const bool left : {false, true}) {
    const Stl s = read_stl(kAssets / "meshes" / (left ? "Body_LHand.stl" : "Body_RHand.stl"));
    const P3 want_lo = left ? P3{lo[0], -hi[1], lo[2]} : lo;
    const P3 want_hi = left ? P3{hi[0], -lo[1], hi[2]} : hi;
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(s.min[k], want_lo[k], 1e-6) << left << " axis " << k;
      EXPECT_NEAR(s.max[k], want_hi[k], 1e-6) << left << " axis " << k;
    }
    EXPECT_LE(std::abs(static_cast<double>(s.triangles.size()) - target), 0.02 * target);
  }
}

TEST(HuboMeshes, EveryMeshIsClosedAndOutward) {
  int n = 0;
  for (const auto& rel : files_under(kAssets / "meshes")) {
    expect_closed_outward(read_stl(kAssets / "meshes" / rel), rel.string());
    ++n;
  }
  EXPECT_EQ(n, 26 + 2 + 3);  // shells, hands, convex proxies
}

TEST(HuboMeshes, ConvexProxiesAreConvexAndContainTheirShells) {
  const auto f = facts();
  int hulls = 0;
  for (const auto& l : f["links"]) {
    if (!l.contains("collision_primitives")) continue;
    for (const auto& p : l["collision_primitives"]) {
      if (p["type"] != "convex_hull_of_cad_mesh") continue;
      ++hulls;
      const std::string file = stem(p["file"].get<std::string>()) + ".stl";
      const Stl hull = read_stl(kAssets / "meshes" / file);
      const Stl shell = read_stl(kAssets / "meshes" / (stem(l["shell"][0]["cad_mesh"].get<std::string>()) + ".stl"));
      // Convex: every hull vertex on the inner side of every face plane. The generator builds
      // the hull from float-representable points, so this holds for the stored data itself.
      EXPECT_LE(outside_distance(hull, hull.vertices), 1e-9) << file << " is not convex";
      EXPECT_LE(outside_distance(hull, shell.vertices), 1e-9) << file << " does not contain its shell";
      const double target = p["triangles"].get<double>();
      EXPECT_LE(std::abs(static_cast<double>(hull.triangles.size()) - target), 0.05 * target) << file;
      for (std::size_t k = 0; k < 3; ++k) {
        EXPECT_LE(hull.min[k], shell.min[k]);
        EXPECT_GE(hull.max[k], shell.max[k]);
        // Grown only a little beyond the published box.
        EXPECT_LT(shell.min[k] - hull.min[k], 0.05 * (shell.max[k] - shell.min[k])) << file;
      }
    }
  }
  EXPECT_EQ(hulls, 3);
}

TEST(HuboUrdf, ParsesAndHasEveryLinkAndJointOfTheFacts) {
  const std::string text = read_bytes(kAssets / "hubo_khr4.urdf");
  EXPECT_EQ(text.find("<capsule"), std::string::npos);
  const auto robot = urdf::parseURDF(text);
  ASSERT_TRUE(robot);
  EXPECT_EQ(robot->getName(), "hubo_khr4");
  const auto f = facts();
  EXPECT_EQ(robot->links_.size(), f["links"].size() + 2);  // + the two grasp frames
  EXPECT_EQ(robot->joints_.size(), f["joints"].size() + 2);
  EXPECT_EQ(robot->getRoot()->name, "Torso");
  for (const auto& j : f["joints"]) {
    const auto joint = robot->getJoint(j["name"].get<std::string>());
    ASSERT_TRUE(joint) << j["name"];
    EXPECT_EQ(joint->parent_link_name, j["parent"].get<std::string>());
    EXPECT_EQ(joint->child_link_name, j["child"].get<std::string>());
    const bool fixed = j.value("fixed", false);
    EXPECT_EQ(joint->type, fixed ? urdf::Joint::FIXED : urdf::Joint::REVOLUTE) << j["name"];
    if (fixed) continue;
    ASSERT_TRUE(joint->limits);
    EXPECT_NEAR(joint->limits->lower, j["limits_deg"][0].get<double>() * M_PI / 180.0, 1e-15);
    EXPECT_NEAR(joint->limits->upper, j["limits_deg"][1].get<double>() * M_PI / 180.0, 1e-15);
    EXPECT_GT(joint->limits->velocity, 0.0);
    EXPECT_GT(joint->limits->effort, 0.0);
  }
  for (const char* grasp : {"rightHandGrasp", "leftHandGrasp"}) {
    const auto link = robot->getLink(grasp);
    ASSERT_TRUE(link) << grasp;
    ASSERT_TRUE(link->parent_joint);
    EXPECT_EQ(link->parent_joint->type, urdf::Joint::FIXED);
    EXPECT_DOUBLE_EQ(link->parent_joint->parent_to_joint_origin_transform.position.z, -0.075);
  }
  // Every mesh the URDF names exists.
  for (const auto& [name, link] : robot->links_) {
    std::vector<urdf::GeometrySharedPtr> geoms;
    for (const auto& v : link->visual_array) geoms.push_back(v->geometry);
    for (const auto& c : link->collision_array) geoms.push_back(c->geometry);
    for (const auto& g : geoms) {
      if (g->type != urdf::Geometry::MESH) continue;
      const auto mesh = std::dynamic_pointer_cast<urdf::Mesh>(g);
      EXPECT_TRUE(fs::exists(kAssets / mesh->filename)) << name << ": " << mesh->filename;
    }
  }
}

TEST(HuboUrdf, ActuatorSidecarCoversEveryMovableJointAndMatchesTheUrdf) {
  const auto act = json::parse(read_bytes(kAssets / "actuators.json"));
  const auto robot = urdf::parseURDF(read_bytes(kAssets / "hubo_khr4.urdf"));
  ASSERT_TRUE(robot);
  EXPECT_DOUBLE_EQ(act["control"]["command_period_s"].get<double>(), 0.01);
  int movable = 0;
  for (const auto& [name, joint] : robot->joints_) {
    if (joint->type == urdf::Joint::FIXED) continue;
    ++movable;
    ASSERT_TRUE(act["joints"].contains(name)) << name;
    const auto& a = act["joints"][name];
    EXPECT_DOUBLE_EQ(a["max_velocity_rad_s"].get<double>(), joint->limits->velocity) << name;
    EXPECT_DOUBLE_EQ(a["max_torque_Nm"].get<double>(), joint->limits->effort) << name;
    EXPECT_GT(a["max_acceleration_rad_s2"].get<double>(), 0.0) << name;
    EXPECT_FALSE(a["source"].get<std::string>().empty()) << name;
  }
  EXPECT_EQ(movable, 30);
  EXPECT_EQ(act["joints"].size(), 30u);
  EXPECT_EQ(act["joints"]["LSP"]["source"], "mirror of RSP");
  EXPECT_EQ(act["joints"]["RSP"]["source"], "published");
  EXPECT_EQ(act["joints"]["LHP"]["source"], "leg type hip_pitch");
}

TEST(TestRobots, ThreeLinkArmParses) {
  const auto robot = urdf::parseURDF(read_bytes(kTestData / "three_link_arm.urdf"));
  ASSERT_TRUE(robot);
  EXPECT_EQ(robot->getRoot()->name, "base");
  EXPECT_TRUE(robot->getLink("tool"));
  for (const char* j : {"j1", "j2", "j3"}) EXPECT_EQ(robot->getJoint(j)->type, urdf::Joint::REVOLUTE) << j;
}

TEST(TestRobots, MeshOnlyArmParsesAndItsMeshesAreClosed) {
  const auto robot = urdf::parseURDF(read_bytes(kTestData / "mesh_only_arm" / "mesh_only_arm.urdf"));
  ASSERT_TRUE(robot);
  for (const auto& rel : files_under(kTestData / "mesh_only_arm" / "meshes")) {
    const Stl s = read_stl(kTestData / "mesh_only_arm" / "meshes" / rel);
    expect_closed_outward(s, rel.string());
    EXPECT_GT(s.triangles.size(), 100u) << rel;
    EXPECT_LT(s.triangles.size(), 1000u) << rel;
  }
  // The L link is concave: some of its own vertices lie outside some face planes.
  EXPECT_GT(outside_distance(read_stl(kTestData / "mesh_only_arm" / "meshes" / "link2_L.stl"),
                             read_stl(kTestData / "mesh_only_arm" / "meshes" / "link2_L.stl").vertices),
            0.01);
}

TEST(TestRobots, BrokenUrdfsAreBroken) {
  EXPECT_FALSE(urdf::parseURDF(read_bytes(kTestData / "bad" / "not_xml.urdf")));
  EXPECT_FALSE(urdf::parseURDF(read_bytes(kTestData / "bad" / "unknown_joint_type.urdf")));
  EXPECT_NE(read_bytes(kTestData / "bad" / "nan_origin.urdf").find("xyz=\"0 nan 0\""), std::string::npos);
  EXPECT_NE(read_bytes(kTestData / "bad" / "missing_mesh.urdf").find(".stl"), std::string::npos);
}

}  // namespace

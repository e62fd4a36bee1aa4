// Scenes from core objects: the Hubo's silhouette where the camera puts it, request
// parameters, Fig. 2 from a real map, Fig. 6 through gnuplot, the animation export.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>

#include "render_test_support.hpp"
#include "test_support.hpp"
#include "throwmap/allowed_collision_matrix.hpp"
#include "throwmap/collision_world.hpp"
#include "throwmap/error.hpp"
#include "throwmap/kinematics.hpp"
#include "throwmap/render/figure.hpp"
#include "throwmap/render/render_request.hpp"

namespace throwmap::render {
namespace {

using test::field_of;

using ParamMap = std::map<std::string, std::string, std::less<>>;

const RobotGeometry& hubo_geometry() {
  static const RobotGeometry g(throwmap::test::hubo());
  return g;
}

SceneSources hubo_sources() {
  SceneSources s;
  s.model = &throwmap::test::hubo();
  s.geometry = &hubo_geometry();
  return s;
}

TEST(RobotGeometry, HuboShellsAndProxies) {
  const RobotGeometry& g = hubo_geometry();
  EXPECT_GT(g.triangle_count(RobotView::kShells), 200000u);
  EXPECT_FALSE(g.parts(RobotView::kProxies).empty());
}

TEST(RenderRequest, ParametersAreCheckedByName) {
  const Model& m = throwmap::test::hubo();
  const RenderRequest r = render_request_from_params(
      {{"width", "640"}, {"height", "480"}, {"camera", "side"}, {"show", "proxies,ground"}, {"q", "RSP:-0.5,REP:-1"}}, m);
  EXPECT_EQ(r.width, 640);
  EXPECT_EQ(r.preset, CameraPreset::kSide);
  ASSERT_TRUE(r.show);
  EXPECT_TRUE(r.show->proxies && r.show->ground && !r.show->shells);
  EXPECT_DOUBLE_EQ(r.q[*m.find_q("RSP")], -0.5);
  EXPECT_DOUBLE_EQ(r.q[*m.find_q("REP")], -1.0);
  EXPECT_DOUBLE_EQ(render_request_from_params({{"q", R"({"RSP": 0.25})"}}, m).q[*m.find_q("RSP")], 0.25);
  EXPECT_EQ(field_of([&] { render_request_from_params({{"width", "abc"}}, m); }), "width");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"width", "5000"}}, m); }), "width");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"width", "4096"}, {"height", "4096"}}, m); }), "height");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"camera", "fisheye"}}, m); }), "camera");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"show", "shells,clouds"}}, m); }), "show");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"q", "NOPE:1"}}, m); }), "q");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"q", "RSP:99"}}, m); }), "q");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"eye", "1,2"}}, m); }), "eye");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"fov_deg", "0"}}, m); }), "fov_deg");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"figure", "fig9"}}, m); }), "figure");
  EXPECT_EQ(field_of([&] { render_request_from_params({{"colour", "red"}}, m); }), "colour");
}

// Silhouette of the Hubo: the torso where the front camera projects the root origin,
// background beside the robot and above its head.
TEST(Scene, HuboSilhouetteWhereTheCameraSaysIt) {
  TM_REQUIRE_RENDERER(r);
  RenderRequest req;
  req.width = 400;
  req.height = 400;
  req.preset = CameraPreset::kFront;
  ShowSet show;
  show.shells = true;
  req.show = show;
  const Scene scene = build_scene(req, hubo_sources());
  const Image img = r->render(scene);
  const Rgba bg = scene.background;
  auto px = [&](const Vec3& p_W) {
    Eigen::Vector2d p;
    EXPECT_TRUE(project_to_pixel(scene.camera, img.width, img.height, p_W, p));
    return img.pixel(static_cast<int>(p.x()), static_cast<int>(p.y()));
  };
  EXPECT_NE(px(Vec3::Zero()), bg) << "the torso origin should be covered";
  EXPECT_EQ(px(Vec3(0, 0.8, 0)), bg) << "0.8 m to the robot's left is empty";
  EXPECT_EQ(px(Vec3(0, -0.8, 0)), bg);
  EXPECT_EQ(px(Vec3(0, 0, scene.subject.max.z() + 0.1)), bg) << "above the head";
  EXPECT_EQ(img.pixel(0, 0), bg);
  // Shells are grey: covered pixels have r = g within the shell colour's tint.
  const Rgba c = px(Vec3::Zero());
  EXPECT_LE(std::abs(int(c.r) - int(c.g)), 10);
}

TEST(Scene, ProxiesAndShellsCoverTheSameSpot) {
  TM_REQUIRE_RENDERER(r);
  RenderRequest req;
  req.width = 200;
  req.height = 200;
  req.preset = CameraPreset::kFront;
  req.show = parse_show("proxies");
  const Scene scene = build_scene(req, hubo_sources());
  const Image img = r->render(scene);
  Eigen::Vector2d p;
  ASSERT_TRUE(project_to_pixel(scene.camera, 200, 200, Vec3::Zero(), p));
  const Rgba c = img.pixel(static_cast<int>(p.x()), static_cast<int>(p.y()));
  EXPECT_GT(c.b, c.r) << "proxies are blue";
}

SparseReachableMap small_right_arm_map() {
  const Model& m = throwmap::test::hubo();
  std::string why;
  const auto acm = try_load_default_acm(m, why);
  EXPECT_TRUE(acm) << why;
  CollisionWorld world(m, CollisionOptions{}, acm ? *acm : adjacent_acm(m));
  SrmRequest req;
  req.chain_base = "Torso";
  req.chain_tip = "rightHandGrasp";
  req.samples = 20000;
  req.seed = 3;
  return build_srm(world, req);
}

TEST(Figure, Fig2ShowsTheSlabInTheMapColour) {
  TM_REQUIRE_RENDERER(r);
  static const SparseReachableMap map = small_right_arm_map();
  SceneSources src = hubo_sources();
  src.srm = &map;
  Fig2Options o;
  o.half_width = 0.02;
  const Scene scene = fig2_scene(src, 600, 450, o);
  ASSERT_EQ(scene.points.size(), 1u);
  for (const auto& p : scene.points[0].p_W) ASSERT_NEAR(p.y(), o.slab_y, o.half_width + 1e-4);
  EXPECT_EQ(scene.camera.projection, Projection::kOrthographic);
  const Image img = r->render(scene);
  const Rgba srm = Palette{}.srm;
  int hits = 0;
  for (const auto& p : scene.points[0].p_W) {
    Eigen::Vector2d px;
    ASSERT_TRUE(project_to_pixel(scene.camera, img.width, img.height, p.cast<double>(), px));
    hits += img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y())) == srm;
  }
  EXPECT_EQ(hits, static_cast<int>(scene.points[0].p_W.size()));
  EXPECT_EQ(field_of([&] { fig2_scene(hubo_sources(), 600, 450); }), "srm");
}

SimulationTrack synthetic_simulation() {
  SimulationTrack s;
  SimulationTrack::Joint j;
  j.name = "RSP";
  for (int i = 0; i <= 100; ++i) {
    const double t = i * 0.01;
    s.t.push_back(t);
    j.q_cmd.push_back(-std::sin(3 * t));
    j.q.push_back(-std::sin(3 * t - 0.1));
    j.qd_cmd.push_back(-3 * std::cos(3 * t));
    j.qd.push_back(-3 * std::cos(3 * t - 0.1));
    j.qdd_cmd.push_back(9 * std::sin(3 * t));
    j.qdd.push_back(9 * std::sin(3 * t - 0.1));
  }
  s.joints.push_back(j);
  s.released = true;
  s.t_release = 0.5;
  for (int i = 0; i <= 10; ++i) {
    s.ball_t.push_back(0.5 + 0.05 * i);
    s.ball_p_W.push_back(Vec3(0.3 + 0.2 * i, -0.2, -0.2 - 0.08 * i));
  }
  s.landed = true;
  s.target_W = Vec3(3, 0, -1.074453);
  return s;
}

TEST(Figure, Fig6IsAPngOfTheAskedSize) {
  const std::string png = fig6_png(synthetic_simulation(), "RSP", 800, 700);
  const Image img = decode_png(png);
  EXPECT_EQ(img.width, 800);
  EXPECT_EQ(img.height, 700);
  EXPECT_EQ(field_of([] { fig6_png(synthetic_simulation(), "LKP", 800, 700); }), "joint");
}

TEST(Figure, AnimationWritesFramesAndAGif) {
  TM_REQUIRE_RENDERER(r);
  const SimulationTrack sim = synthetic_simulation();
  SceneSources src = hubo_sources();
  src.simulation = &sim;
  const auto dir = std::filesystem::temp_directory_path() / ("throwmap-anim-" + std::to_string(::getpid()));
  AnimationOptions o;
  o.frames_dir = dir / "frames";
  o.video = dir / "throw.gif";
  o.fps = 10;
  o.width = 160;
  o.height = 120;
  const AnimationResult res = export_animation(*r, src, o);
  EXPECT_EQ(res.frames, 11);  // 0 .. 1.0 s at 10 fps (the series ends at 1 s)
  ASSERT_EQ(res.files.size(), 12u);
  std::ifstream first(res.files[0], std::ios::binary);
  const std::string png((std::istreambuf_iterator<char>(first)), std::istreambuf_iterator<char>());
  EXPECT_EQ(decode_png(png).width, 160);
  EXPECT_GT(std::filesystem::file_size(o.video), 100u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace throwmap::render

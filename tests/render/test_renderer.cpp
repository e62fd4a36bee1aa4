// The renderer on known scenes: a box's silhouette where the camera projects it and the
// background elsewhere, points and lines in the asked colours, the limits, and the
// unavailable path (THROWMAP_RENDER=off).
#include <gtest/gtest.h>

#include "render_test_support.hpp"
#include "throwmap/error.hpp"
#include "throwmap/render/renderer.hpp"
#include "throwmap/render/scene_builder.hpp"

namespace throwmap::render {
namespace {

constexpr Rgba kBlack{0, 0, 0, 255};
constexpr Rgba kRed{255, 0, 0, 255};

Scene box_scene(Projection projection) {
  Scene s;
  s.width = 320;
  s.height = 240;
  s.background = kBlack;
  MeshInstance box;
  box.mesh = unit_box();
  box.X_WM = Eigen::Translation3d(0.0, 0.1, 0.05) * Eigen::Scaling(0.2);
  box.color = kRed;
  box.shading = Shading::kFlat;
  s.meshes.push_back(box);
  s.camera.eye = Vec3(2.0, 0.0, 0.0);
  s.camera.look_at = Vec3::Zero();
  s.camera.up = Vec3::UnitZ();
  s.camera.fov_deg = 40.0;
  s.camera.projection = projection;
  s.camera.ortho_height = 1.0;
  s.camera.near_m = 0.1;
  s.camera.far_m = 10.0;
  return s;
}

// Pixel bounding box of the box's corners.
void projected_box(const Scene& s, Eigen::Vector2d& lo, Eigen::Vector2d& hi) {
  lo = Eigen::Vector2d::Constant(1e9);
  hi = Eigen::Vector2d::Constant(-1e9);
  for (int i = 0; i < 8; ++i) {
    const Vec3 c((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
    Eigen::Vector2d px;
    ASSERT_TRUE(project_to_pixel(s.camera, s.width, s.height, s.meshes[0].X_WM * c, px));
    lo = lo.cwiseMin(px);
    hi = hi.cwiseMax(px);
  }
}

void expect_silhouette(Projection projection) {
  TM_REQUIRE_RENDERER(r);
  const Scene s = box_scene(projection);
  const Image img = r->render(s);
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  Eigen::Vector2d lo, hi;
  projected_box(s, lo, hi);
  ASSERT_GT(hi.x() - lo.x(), 20) << "the box should cover a good part of the image";
  // Seen face-on, the silhouette is the rectangle of the projected corners: red inside
  // (1.5 px from the edge), background outside (1.5 px beyond).
  int inside = 0, outside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      const bool in = cx > lo.x() + 1.5 && cx < hi.x() - 1.5 && cy > lo.y() + 1.5 && cy < hi.y() - 1.5;
      const bool out = cx < lo.x() - 1.5 || cx > hi.x() + 1.5 || cy < lo.y() - 1.5 || cy > hi.y() + 1.5;
      if (in) {
        ++inside;
        ASSERT_EQ(img.pixel(x, y), kRed) << "at " << x << "," << y;
      } else if (out) {
        ++outside;
        ASSERT_EQ(img.pixel(x, y), kBlack) << "at " << x << "," << y;
      }
    }
  EXPECT_GT(inside, 500);
  EXPECT_GT(outside, 30000);
  // The box sits at +y (right in the image: the camera at +x faces the robot) and above the centre.
  EXPECT_GT(0.5 * (lo.x() + hi.x()), 160.0);
  EXPECT_LT(0.5 * (lo.y() + hi.y()), 120.0);
}

TEST(Renderer, BoxSilhouetteWherePerspectiveCameraProjectsIt) { expect_silhouette(Projection::kPerspective); }
TEST(Renderer, BoxSilhouetteWhereOrthographicCameraProjectsIt) { expect_silhouette(Projection::kOrthographic); }

TEST(Renderer, LitBoxIsShadedNotBackground) {
  TM_REQUIRE_RENDERER(r);
  Scene s = box_scene(Projection::kPerspective);
  s.meshes[0].shading = Shading::kLit;
  s.meshes[0].color = {200, 200, 200, 255};
  Eigen::Vector2d lo, hi;
  projected_box(s, lo, hi);
  const Image img = r->render(s);
  const Rgba c = img.pixel(static_cast<int>(0.5 * (lo.x() + hi.x())), static_cast<int>(0.5 * (lo.y() + hi.y())));
  EXPECT_GT(c.r, 60);
  EXPECT_LE(c.r, 200);
  EXPECT_EQ(c.r, c.g);
  EXPECT_EQ(c.g, c.b);
}

TEST(Renderer, PointsComeOutInTheAskedColours) {
  TM_REQUIRE_RENDERER(r);
  Scene s = box_scene(Projection::kPerspective);
  s.meshes.clear();
  s.background = {255, 255, 255, 255};
  PointSet uniform;
  uniform.p_W = {Eigen::Vector3f(0, 0.3f, 0), Eigen::Vector3f(0, 0.3f, -0.3f)};
  uniform.colors = {{0, 200, 0, 255}};
  uniform.size_px = 7;
  PointSet each;
  each.p_W = {Eigen::Vector3f(0, -0.3f, 0), Eigen::Vector3f(0, -0.3f, 0.3f)};
  each.colors = {{0, 0, 255, 255}, {250, 200, 10, 255}};
  each.size_px = 7;
  each.round = true;
  s.points = {uniform, each};
  const Image img = r->render(s);
  auto at = [&](const Eigen::Vector3f& p) {
    Eigen::Vector2d px;
    EXPECT_TRUE(project_to_pixel(s.camera, s.width, s.height, p.cast<double>(), px));
    return img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y()));
  };
  EXPECT_EQ(at(uniform.p_W[0]), (Rgba{0, 200, 0, 255}));
  EXPECT_EQ(at(uniform.p_W[1]), (Rgba{0, 200, 0, 255}));
  EXPECT_EQ(at(each.p_W[0]), (Rgba{0, 0, 255, 255}));
  EXPECT_EQ(at(each.p_W[1]), (Rgba{250, 200, 10, 255}));
  EXPECT_EQ(img.pixel(160, 120), (Rgba{255, 255, 255, 255}));  // between them: background
  EXPECT_EQ(img.pixel(2, 2), (Rgba{255, 255, 255, 255}));
}

TEST(Renderer, WideLinesOverTheScene) {
  TM_REQUIRE_RENDERER(r);
  Scene s = box_scene(Projection::kPerspective);
  // Through the box, drawn on top: its colour wins over the box.
  s.lines.push_back({{Vec3(0.5, 0.6, 0.05), Vec3(0.5, -0.6, 0.05)}, {0, 0, 255, 255}, 6.0f, true});
  const Image img = r->render(s);
  Eigen::Vector2d px;
  ASSERT_TRUE(project_to_pixel(s.camera, s.width, s.height, Vec3(0.5, 0.1, 0.05), px));
  EXPECT_EQ(img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y())), (Rgba{0, 0, 255, 255}));
  EXPECT_EQ(img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y()) + 2), (Rgba{0, 0, 255, 255}));
  EXPECT_EQ(img.pixel(static_cast<int>(px.x()), static_cast<int>(px.y()) + 8), kRed);
}

TEST(Renderer, SizesChangeBetweenFramesAndLimitsAreInputErrors) {
  TM_REQUIRE_RENDERER(r);
  Scene s = box_scene(Projection::kPerspective);
  s.width = 64;
  s.height = 32;
  EXPECT_EQ(r->render(s).width, 64);
  s.width = 33;
  s.height = 17;
  const Image odd = r->render(s);
  EXPECT_EQ(odd.width, 33);
  EXPECT_EQ(odd.height, 17);
  s.width = kMaxImageSide + 1;
  try {
    r->submit(s);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "width");
  }
  s.width = 64;
  s.camera.look_at = s.camera.eye;
  EXPECT_THROW(r->submit(s), InputError);
}

TEST(Renderer, ReportsWhichPlatformAndRenderer) {
  TM_REQUIRE_RENDERER(r);
  const RenderStatus& st = r->status();
  EXPECT_TRUE(st.platform == "device" || st.platform == "surfaceless" || st.platform == "software-device") << st.platform;
  EXPECT_FALSE(st.renderer.empty());
  EXPECT_FALSE(st.gl_version.empty());
  EXPECT_TRUE(st.reason.empty());
}

TEST(Renderer, OffByEnvironmentIsATypedUnavailableError) {
  const test::ScopedEnv off("THROWMAP_RENDER", "off");
  Renderer r;
  EXPECT_FALSE(r.status().available);
  EXPECT_NE(r.status().reason.find("THROWMAP_RENDER=off"), std::string::npos) << r.status().reason;
  EXPECT_EQ(render_disabled_reason(), r.status().reason);
  try {
    r.submit(box_scene(Projection::kPerspective));
    FAIL() << "no RenderError";
  } catch (const RenderError& e) {
    EXPECT_EQ(e.kind(), RenderError::Kind::kUnavailable);
    EXPECT_EQ(std::string(e.what()).rfind("EGL unavailable:", 0), 0u) << e.what();
  }
}

TEST(Renderer, UnknownModeIsUnavailableWithTheReason) {
  const test::ScopedEnv bogus("THROWMAP_RENDER", "bogus");
  Renderer r;
  EXPECT_FALSE(r.status().available);
  EXPECT_NE(r.status().reason.find("bogus"), std::string::npos) << r.status().reason;
}

TEST(Renderer, QueuedFramesAllComeBack) {
  TM_REQUIRE_RENDERER(r);
  std::vector<std::future<Image>> futures;
  for (int i = 0; i < 6; ++i) {
    Scene s = box_scene(Projection::kPerspective);
    s.width = 40 + i;
    s.height = 30;
    try {
      futures.push_back(r->submit(std::move(s)));
    } catch (const RenderError& e) {
      EXPECT_EQ(e.kind(), RenderError::Kind::kBusy);  // the only allowed failure
    }
  }
  for (std::size_t i = 0; i < futures.size(); ++i) EXPECT_EQ(futures[i].get().width, 40 + static_cast<int>(i));
}

TEST(Renderer, FullQueueIsBusy) {
  if (test::rendering_switched_off()) GTEST_SKIP() << "THROWMAP_RENDER=off: GL rendering switched off in the environment";
  RendererOptions o;
  o.queue_capacity = 1;
  Renderer r(o);
  ASSERT_TRUE(r.status().available) << r.status().reason;
  Scene big = box_scene(Projection::kPerspective);
  big.width = 2048;
  big.height = 2048;
  bool busy = false;
  std::vector<std::future<Image>> futures;
  for (int i = 0; i < 20 && !busy; ++i) {
    try {
      futures.push_back(r.submit(big));
    } catch (const RenderError& e) {
      EXPECT_EQ(e.kind(), RenderError::Kind::kBusy);
      busy = true;
    }
  }
  EXPECT_TRUE(busy) << "20 large frames never filled a queue of 1";
  for (auto& f : futures) EXPECT_EQ(f.get().width, 2048);
}

}  // namespace
}  // namespace throwmap::render

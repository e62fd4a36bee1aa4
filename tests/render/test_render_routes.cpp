// GET /api/render.png and /api/render/status through the in-process router: 503 with
// the reason when rendering is off, 200 image/png when EGL is there; limits are 422.
#include <gtest/gtest.h>

#include "render_test_support.hpp"
#include "server/server_test_support.hpp"
#include "throwmap/render/image.hpp"

namespace throwmap::server {
namespace {

using test::expect_error;
using test::make_request;

Response get(App& app, const std::string& target) {
  Request r = make_request(Method::kGet, target);
  return app.router().dispatch(r, app.config().token);
}

TEST(RenderRoute, OffAnswers503WithTheReason) {
  const render::test::ScopedEnv off("THROWMAP_RENDER", "off");
  test::TempDir dir;
  App app(test::arm_config(dir.path()));
  const auto j = expect_error(get(app, "/api/render.png?width=64&height=48"), 503);
  EXPECT_EQ(j["error"], "render_unavailable");
  EXPECT_NE(j["detail"].get<std::string>().find("THROWMAP_RENDER=off"), std::string::npos) << j.dump();
  const Response st = get(app, "/api/render/status");
  ASSERT_EQ(st.status, 200);
  const auto s = test::body_json(st);
  EXPECT_FALSE(s["available"].get<bool>());
  EXPECT_NE(s["reason"].get<std::string>().find("THROWMAP_RENDER=off"), std::string::npos);
  // The rest of the server is unaffected.
  EXPECT_EQ(get(app, "/api/robot").status, 200);
}

TEST(RenderRoute, AvailableAnswersAPng) {
  if (render::test::rendering_switched_off()) GTEST_SKIP() << "THROWMAP_RENDER=off: GL rendering switched off in the environment";
  test::TempDir dir;
  App app(test::arm_config(dir.path()));
  const Response res = get(app, "/api/render.png?width=96&height=64&camera=front&show=shells,proxies,ground");
  ASSERT_EQ(res.status, 200) << res.body;
  EXPECT_EQ(res.content_type, "image/png");
  ASSERT_GE(res.body.size(), 8u);
  EXPECT_EQ(res.body.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  const render::Image img = render::decode_png(res.body);
  EXPECT_EQ(img.width, 96);
  EXPECT_EQ(img.height, 64);
  bool renderer_header = false;
  for (const auto& [k, v] : res.headers) renderer_header = renderer_header || (k == "X-Renderer" && !v.empty());
  EXPECT_TRUE(renderer_header);
  EXPECT_TRUE(test::body_json(get(app, "/api/render/status"))["available"].get<bool>());
  const Response eye = get(app, "/api/render.png?width=32&height=32&eye=1.5,-1.5,0.5&look_at=0,0,0&fov_deg=50");
  EXPECT_EQ(eye.status, 200) << eye.body;
}

TEST(RenderRoute, BadParametersAre422NamingTheField) {
  test::TempDir dir;
  App app(test::arm_config(dir.path()));
  EXPECT_EQ(expect_error(get(app, "/api/render.png?width=5000"), 422)["field"], "width");
  EXPECT_EQ(expect_error(get(app, "/api/render.png?width=4096&height=4096"), 422)["field"], "height");
  EXPECT_EQ(expect_error(get(app, "/api/render.png?camera=fisheye"), 422)["field"], "camera");
  EXPECT_EQ(expect_error(get(app, "/api/render.png?zoom=2"), 422)["field"], "zoom");
}

TEST(RenderRoute, UnknownSourcesAre404) {
  if (render::test::rendering_switched_off()) GTEST_SKIP() << "THROWMAP_RENDER=off: GL rendering switched off in the environment";
  test::TempDir dir;
  App app(test::arm_config(dir.path()));
  EXPECT_EQ(expect_error(get(app, "/api/render.png?srm=0123456789abcdef"), 404)["field"], "srm");
  EXPECT_EQ(expect_error(get(app, "/api/render.png?plan=0123456789abcdef"), 404)["field"], "plan");
  EXPECT_EQ(expect_error(get(app, "/api/render.png?simulation=0123456789abcdef"), 404)["field"], "simulation");
}

}  // namespace
}  // namespace throwmap::server

// Draws a Scene into an offscreen framebuffer and reads it back (private to render/;
// lives on the render thread with the current context).
#pragma once

#include <memory>

#include "throwmap/render/image.hpp"
#include "throwmap/render/scene.hpp"

namespace throwmap::render::detail {

class GlSceneRenderer {
 public:
  GlSceneRenderer();  // compiles the programs (TM_ASSERT: they are ours and must compile)
  ~GlSceneRenderer();
  GlSceneRenderer(const GlSceneRenderer&) = delete;
  GlSceneRenderer& operator=(const GlSceneRenderer&) = delete;

  Image draw(const Scene& scene);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace throwmap::render::detail

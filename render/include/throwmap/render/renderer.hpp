// The renderer: one thread owns the one EGL/GL context; callers queue scenes to it and
// wait for the image. EGL platform: the device platform when a non-software device
// (a GPU) exists, else Mesa's surfaceless platform (llvmpipe), else a software device.
//
// THROWMAP_RENDER (environment, read when a Renderer starts):
//   unset / auto   the order above
//   off            no context: every request fails with kUnavailable (tests, no-GL hosts)
//   surfaceless    Mesa's surfaceless platform only
//   device         the EGL device platform only
// When no display can be opened the Renderer still constructs; status() says why.
#pragma once

#include <cstddef>
#include <future>
#include <memory>
#include <stdexcept>
#include <string>

#include "throwmap/render/image.hpp"
#include "throwmap/render/scene.hpp"

namespace throwmap::render {

// Expected failures of a render request (a status, not a bug): no GL, a full queue,
// a missing external tool (gnuplot, ffmpeg).
class RenderError : public std::runtime_error {
 public:
  enum class Kind { kUnavailable, kBusy, kToolMissing, kToolFailed };
  RenderError(Kind kind, const std::string& reason) : std::runtime_error(reason), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

struct RenderStatus {
  bool available = false;
  std::string reason;    // why not, e.g. "EGL unavailable: eglInitialize failed (EGL_NOT_INITIALIZED)"
  std::string platform;  // "device" | "surfaceless" | "software-device"
  std::string vendor, renderer, gl_version;  // GL_VENDOR / GL_RENDERER / GL_VERSION
};

struct RendererOptions {
  std::size_t queue_capacity = 8;  // waiting requests beyond this fail with kBusy
};

class Renderer {
 public:
  explicit Renderer(RendererOptions options = {});  // returns once the context is up (or failed)
  ~Renderer();  // finishes the queued requests, then releases the context
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  const RenderStatus& status() const;

  // Validates the scene (InputError: image size, camera), then queues it. Throws
  // RenderError kUnavailable / kBusy; the future carries the image or the GL error.
  std::future<Image> submit(Scene scene);
  Image render(Scene scene) { return submit(std::move(scene)).get(); }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The reason rendering is switched off by THROWMAP_RENDER, or empty.
std::string render_disabled_reason();

}  // namespace throwmap::render

// The EGL display and GL 3.3 core context of the render thread (private to render/).
#pragma once

#include <string>

#include "throwmap/render/renderer.hpp"

namespace throwmap::render::detail {

class EglContext {
 public:
  // Opens a display by `mode` ("auto" | "surfaceless" | "device"), creates and binds a
  // context on the calling thread. On failure status.available is false with the reason.
  explicit EglContext(const std::string& mode);
  ~EglContext();
  EglContext(const EglContext&) = delete;
  EglContext& operator=(const EglContext&) = delete;

  const RenderStatus& status() const { return status_; }

 private:
  bool open(const std::string& mode);
  void* display_ = nullptr;  // EGLDisplay / EGLContext: EGL types stay out of this header
  void* context_ = nullptr;
  RenderStatus status_;
};

}  // namespace throwmap::render::detail

#include "throwmap/render/renderer.hpp"

#include <condition_variable>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <thread>

#include "egl_context.hpp"
#include "gl_scene_renderer.hpp"

namespace throwmap::render {

std::string render_disabled_reason() {
  const char* v = std::getenv("THROWMAP_RENDER");
  if (v != nullptr && std::string(v) == "off") return "EGL unavailable: rendering disabled by THROWMAP_RENDER=off";
  return {};
}

namespace {

std::string render_mode() {
  const char* v = std::getenv("THROWMAP_RENDER");
  return v == nullptr || *v == '\0' ? "auto" : v;
}

}  // namespace

struct Renderer::Impl {
  struct Job {
    Scene scene;
    std::promise<Image> result;
  };

  RendererOptions options;
  RenderStatus status;
  std::mutex mutex;
  std::condition_variable wake;
  std::deque<Job> queue;
  bool stopping = false;
  std::thread thread;

  void run(std::promise<void>& started) {
    const std::string mode = render_mode();
    if (mode != "auto" && mode != "surfaceless" && mode != "device") {
      status.reason = "EGL unavailable: THROWMAP_RENDER='" + mode + "' is not off, auto, surfaceless or device";
      started.set_value();
      return;
    }
    detail::EglContext context(mode);
    status = context.status();
    if (!status.available) {
      started.set_value();
      return;
    }
    detail::GlSceneRenderer gl;
    started.set_value();
    for (;;) {
      Job job;
      {
        std::unique_lock lock(mutex);
        wake.wait(lock, [this] { return stopping || !queue.empty(); });
        if (queue.empty()) return;
        job = std::move(queue.front());
        queue.pop_front();
      }
      try {
        job.result.set_value(gl.draw(job.scene));
      } catch (...) {
        job.result.set_exception(std::current_exception());
      }
    }
  }
};

Renderer::Renderer(RendererOptions options) : impl_(std::make_unique<Impl>()) {
  impl_->options = options;
  const std::string disabled = render_disabled_reason();
  if (!disabled.empty()) {
    impl_->status.reason = disabled;
    return;
  }
  std::promise<void> started;
  auto ready = started.get_future();
  // The promise moves into the thread: it outlives this constructor's wait.
  impl_->thread = std::thread([this, p = std::move(started)]() mutable { impl_->run(p); });
  ready.wait();
}

Renderer::~Renderer() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  if (impl_->thread.joinable()) impl_->thread.join();
}

const RenderStatus& Renderer::status() const { return impl_->status; }

std::future<Image> Renderer::submit(Scene scene) {
  validate_image_size(scene.width, scene.height);
  validate_camera(scene.camera);
  if (!impl_->status.available) throw RenderError(RenderError::Kind::kUnavailable, impl_->status.reason);
  std::future<Image> f;
  {
    std::lock_guard lock(impl_->mutex);
    if (impl_->queue.size() >= impl_->options.queue_capacity)
      throw RenderError(RenderError::Kind::kBusy, "the render queue is full (" +
                                                      std::to_string(impl_->options.queue_capacity) + " waiting)");
    impl_->queue.push_back({std::move(scene), {}});
    f = impl_->queue.back().result.get_future();
  }
  impl_->wake.notify_one();
  return f;
}

}  // namespace throwmap::render

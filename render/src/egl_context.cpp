#include "egl_context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstring>
#include <vector>

namespace throwmap::render::detail {

namespace {

const char* egl_error_name(EGLint e) {
  switch (e) {
    case EGL_SUCCESS: return "EGL_SUCCESS";
    case EGL_NOT_INITIALIZED: return "EGL_NOT_INITIALIZED";
    case EGL_BAD_ACCESS: return "EGL_BAD_ACCESS";
    case EGL_BAD_ALLOC: return "EGL_BAD_ALLOC";
    case EGL_BAD_ATTRIBUTE: return "EGL_BAD_ATTRIBUTE";
    case EGL_BAD_CONFIG: return "EGL_BAD_CONFIG";
    case EGL_BAD_CONTEXT: return "EGL_BAD_CONTEXT";
    case EGL_BAD_DISPLAY: return "EGL_BAD_DISPLAY";
    case EGL_BAD_MATCH: return "EGL_BAD_MATCH";
    case EGL_BAD_PARAMETER: return "EGL_BAD_PARAMETER";
    default: return "EGL error";
  }
}

bool has_extension(const char* list, const char* name) {
  if (list == nullptr) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)) != nullptr; p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

template <class F>
F egl_proc(const char* name) {
  return reinterpret_cast<F>(eglGetProcAddress(name));
}

std::string gl_string(GLenum name) {
  const auto* s = glGetString(name);
  return s ? reinterpret_cast<const char*>(s) : "";
}

}  // namespace

EglContext::EglContext(const std::string& mode) {
  if (!open(mode)) {
    status_.available = false;
    if (display_ != nullptr) eglTerminate(static_cast<EGLDisplay>(display_));
    display_ = nullptr;
  }
}

EglContext::~EglContext() {
  if (display_ == nullptr) return;
  auto dpy = static_cast<EGLDisplay>(display_);
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (context_ != nullptr) eglDestroyContext(dpy, static_cast<EGLContext>(context_));
  eglTerminate(dpy);
  eglReleaseThread();
}

bool EglContext::open(const std::string& mode) {
  auto fail = [this](const std::string& what) {
    status_.reason = "EGL unavailable: " + what;
    return false;
  };
  const char* client = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  const auto get_platform_display = egl_proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (client == nullptr || get_platform_display == nullptr) return fail("no EGL client extensions (libEGL too old?)");

  // Candidates in order of preference; each is tried until one initialises.
  struct Candidate {
    std::string platform;
    EGLenum kind;
    void* native;
  };
  std::vector<Candidate> hardware, software;
  if (mode != "surfaceless" && has_extension(client, "EGL_EXT_platform_device")) {
    const auto query_devices = egl_proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
    const auto query_device_string = egl_proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
    EGLint n = 0;
    if (query_devices != nullptr && query_devices(0, nullptr, &n) && n > 0) {
      std::vector<EGLDeviceEXT> devices(static_cast<std::size_t>(n));
      query_devices(n, devices.data(), &n);
      for (EGLint i = 0; i < n; ++i) {
        const char* ext = query_device_string ? query_device_string(devices[static_cast<std::size_t>(i)], EGL_EXTENSIONS)
                                              : nullptr;
        const bool is_software = has_extension(ext, "EGL_MESA_device_software");
        (is_software ? software : hardware)
            .push_back({is_software ? "software-device" : "device", EGL_PLATFORM_DEVICE_EXT,
                        devices[static_cast<std::size_t>(i)]});
      }
    }
  }
  std::vector<Candidate> order = hardware;
  if (mode != "device" && has_extension(client, "EGL_MESA_platform_surfaceless"))
    order.push_back({"surfaceless", EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY});
  order.insert(order.end(), software.begin(), software.end());
  if (order.empty())
    return fail(mode == "auto" ? "neither the EGL device nor Mesa's surfaceless platform is available"
                               : "no display for THROWMAP_RENDER=" + mode);

  std::string tried;
  EGLDisplay dpy = EGL_NO_DISPLAY;
  for (const Candidate& c : order) {
    dpy = get_platform_display(c.kind, c.native, nullptr);
    EGLint major = 0, minor = 0;
    if (dpy != EGL_NO_DISPLAY && eglInitialize(dpy, &major, &minor)) {
      status_.platform = c.platform;
      break;
    }
    tried += (tried.empty() ? "" : "; ") + c.platform + ": " + egl_error_name(eglGetError());
    dpy = EGL_NO_DISPLAY;
  }
  if (dpy == EGL_NO_DISPLAY) return fail("eglInitialize failed (" + tried + ")");
  display_ = dpy;

  if (!eglBindAPI(EGL_OPENGL_API)) return fail(std::string("eglBindAPI(OpenGL) failed (") + egl_error_name(eglGetError()) + ")");
  const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8,
                                   EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8, EGL_DEPTH_SIZE, 24, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint configs = 0;
  if (!eglChooseConfig(dpy, config_attribs, &config, 1, &configs) || configs < 1) config = nullptr;
  if (config == nullptr && !has_extension(eglQueryString(dpy, EGL_EXTENSIONS), "EGL_KHR_no_config_context"))
    return fail("no OpenGL-capable EGL config");
  const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 3, EGL_CONTEXT_MINOR_VERSION, 3,
                                    EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, config, EGL_NO_CONTEXT, context_attribs);
  if (ctx == EGL_NO_CONTEXT)
    return fail(std::string("eglCreateContext(GL 3.3 core) failed (") + egl_error_name(eglGetError()) + ")");
  context_ = ctx;
  // Our own framebuffer object is the target: no surface (EGL_KHR_surfaceless_context).
  if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx))
    return fail(std::string("eglMakeCurrent without a surface failed (") + egl_error_name(eglGetError()) + ")");
  status_.vendor = gl_string(GL_VENDOR);
  status_.renderer = gl_string(GL_RENDERER);
  status_.gl_version = gl_string(GL_VERSION);
  status_.available = true;
  return true;
}

}  // namespace throwmap::render::detail

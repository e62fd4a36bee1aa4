// Shared helpers for the render tests: one Renderer per test binary, env overrides.
#pragma once

#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "throwmap/error.hpp"
#include "throwmap/render/renderer.hpp"

namespace throwmap::render::test {

// Sets (or, with nullopt, unsets) an environment variable for the scope.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, std::optional<std::string> value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    if (value) ::setenv(name, value->c_str(), 1);
    else ::unsetenv(name);
  }
  ~ScopedEnv() {
    if (old_) ::setenv(name_.c_str(), old_->c_str(), 1);
    else ::unsetenv(name_.c_str());
  }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

inline bool rendering_switched_off() {
  const char* v = std::getenv("THROWMAP_RENDER");
  return v != nullptr && std::string(v) == "off";
}

// The shared renderer; nullptr only when THROWMAP_RENDER=off (the caller skips).
// Anything else that leaves it unavailable is a failure, with EGL's reason.
inline Renderer* shared_renderer() {
  static std::unique_ptr<Renderer> r = std::make_unique<Renderer>();
  if (rendering_switched_off()) return nullptr;
  EXPECT_TRUE(r->status().available) << r->status().reason;
  return r->status().available ? r.get() : nullptr;
}

// The field of the InputError `f` throws, or "(no InputError)".
inline std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.field();
  }
  return "(no InputError)";
}

}  // namespace throwmap::render::test

// Skips with the reason when rendering is switched off on purpose; fails when EGL is missing.
#define TM_REQUIRE_RENDERER(var)                                                          \
  ::throwmap::render::Renderer* var = ::throwmap::render::test::shared_renderer();      \
  if (::throwmap::render::test::rendering_switched_off())                                \
    GTEST_SKIP() << "THROWMAP_RENDER=off: GL rendering switched off in the environment"; \
  ASSERT_NE(var, nullptr) << "no EGL display: set THROWMAP_RENDER=off to skip on purpose"

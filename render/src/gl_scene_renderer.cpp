#include "gl_scene_renderer.hpp"

#include <GL/gl.h>
#include <GL/glext.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <string>
#include <unordered_map>
#include <vector>

#include "throwmap/error.hpp"

namespace throwmap::render::detail {

namespace {

constexpr const char* kMeshVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_model;
uniform mat4 u_view_proj;
out vec3 v_world;
void main() {
  vec4 w = u_model * vec4(a_pos, 1.0);
  v_world = w.xyz;
  gl_Position = u_view_proj * w;
}
)";

// Normals from screen-space derivatives: flat facets, no normal buffers, and any scale
// of the unit primitives shades correctly.
constexpr const char* kMeshFs = R"(#version 330 core
in vec3 v_world;
uniform vec4 u_color;
uniform int u_mode;
uniform vec3 u_eye;
uniform vec3 u_light;
uniform vec3 u_grid_u;
uniform vec3 u_grid_v;
uniform float u_grid;
out vec4 o_color;
void main() {
  if (u_mode == 1) { o_color = u_color; return; }
  if (u_mode == 2) {
    vec2 c = vec2(dot(v_world, u_grid_u), dot(v_world, u_grid_v)) / u_grid;
    vec2 g = abs(fract(c - 0.5) - 0.5) / max(fwidth(c), vec2(1e-6));
    float line = 1.0 - min(min(g.x, g.y), 1.0);
    o_color = vec4(mix(u_color.rgb, u_color.rgb * 0.72, line), u_color.a);
    return;
  }
  vec3 n = normalize(cross(dFdx(v_world), dFdy(v_world)));
  if (dot(n, u_eye - v_world) < 0.0) n = -n;
  float diffuse = max(dot(n, u_light), 0.0);
  o_color = vec4(u_color.rgb * (0.32 + 0.68 * diffuse), u_color.a);
}
)";

constexpr const char* kPointVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec4 a_color;
uniform mat4 u_view_proj;
uniform float u_size;
out vec4 v_color;
void main() {
  gl_Position = u_view_proj * vec4(a_pos, 1.0);
  gl_PointSize = u_size;
  v_color = a_color;
}
)";

constexpr const char* kPointFs = R"(#version 330 core
in vec4 v_color;
uniform int u_round;
out vec4 o_color;
void main() {
  if (u_round == 1) {
    vec2 d = gl_PointCoord - vec2(0.5);
    if (dot(d, d) > 0.25) discard;
  }
  o_color = v_color;
}
)";

constexpr const char* kLineVs = R"(#version 330 core
layout(location = 0) in vec3 a_pos;
uniform mat4 u_view_proj;
void main() { gl_Position = u_view_proj * vec4(a_pos, 1.0); }
)";

// Core profiles have no wide lines: each segment becomes a screen-space quad of the
// asked width, extended by half the width at both ends so joints have no gaps.
constexpr const char* kLineGs = R"(#version 330 core
layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;
uniform vec2 u_viewport;
uniform float u_width;
void main() {
  vec4 p0 = gl_in[0].gl_Position;
  vec4 p1 = gl_in[1].gl_Position;
  if (p0.w <= 0.0 || p1.w <= 0.0) return;
  vec2 half_vp = 0.5 * u_viewport;
  vec2 s0 = p0.xy / p0.w * half_vp;
  vec2 s1 = p1.xy / p1.w * half_vp;
  vec2 d = s1 - s0;
  float len = length(d);
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 n = vec2(-dir.y, dir.x) * (0.5 * u_width) / half_vp;
  vec2 e = dir * (0.5 * u_width) / half_vp;
  gl_Position = vec4((p0.xy / p0.w - e + n) * p0.w, p0.z, p0.w); EmitVertex();
  gl_Position = vec4((p0.xy / p0.w - e - n) * p0.w, p0.z, p0.w); EmitVertex();
  gl_Position = vec4((p1.xy / p1.w + e + n) * p1.w, p1.z, p1.w); EmitVertex();
  gl_Position = vec4((p1.xy / p1.w + e - n) * p1.w, p1.z, p1.w); EmitVertex();
  EndPrimitive();
}
)";

constexpr const char* kLineFs = R"(#version 330 core
uniform vec4 u_color;
out vec4 o_color;
void main() { o_color = u_color; }
)";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    std::fprintf(stderr, "throwmap render: shader compile failed:\n%s\n", log);
  }
  TM_ASSERT(ok);
  return s;
}

GLuint link(std::initializer_list<std::pair<GLenum, const char*>> stages) {
  const GLuint p = glCreateProgram();
  std::vector<GLuint> shaders;
  for (const auto& [type, src] : stages) {
    shaders.push_back(compile(type, src));
    glAttachShader(p, shaders.back());
  }
  glLinkProgram(p);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetProgramInfoLog(p, sizeof log, nullptr, log);
    std::fprintf(stderr, "throwmap render: program link failed:\n%s\n", log);
  }
  TM_ASSERT(ok);
  for (GLuint s : shaders) glDeleteShader(s);
  return p;
}

struct GpuMesh {
  std::weak_ptr<const TriangleMesh> owner;  // expired: the mesh is gone, drop the buffers
  GLuint vao = 0, vbo = 0, ibo = 0;
  GLsizei count = 0;
};

void set_mat4(GLuint program, const char* name, const Eigen::Matrix4f& m) {
  glUniformMatrix4fv(glGetUniformLocation(program, name), 1, GL_FALSE, m.data());
}
void set_vec4(GLuint program, const char* name, Rgba c) {
  glUniform4f(glGetUniformLocation(program, name), c.r / 255.f, c.g / 255.f, c.b / 255.f, c.a / 255.f);
}
void set_vec3(GLuint program, const char* name, const Vec3& v) {
  glUniform3f(glGetUniformLocation(program, name), static_cast<float>(v.x()), static_cast<float>(v.y()),
              static_cast<float>(v.z()));
}

}  // namespace

struct GlSceneRenderer::Impl {
  GLuint mesh_program = 0, point_program = 0, line_program = 0;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  int fb_width = 0, fb_height = 0;
  GLuint stream_vao = 0, stream_pos = 0, stream_color = 0;
  std::unordered_map<const TriangleMesh*, GpuMesh> meshes;

  Impl() {
    mesh_program = link({{GL_VERTEX_SHADER, kMeshVs}, {GL_FRAGMENT_SHADER, kMeshFs}});
    point_program = link({{GL_VERTEX_SHADER, kPointVs}, {GL_FRAGMENT_SHADER, kPointFs}});
    line_program = link({{GL_VERTEX_SHADER, kLineVs}, {GL_GEOMETRY_SHADER, kLineGs}, {GL_FRAGMENT_SHADER, kLineFs}});
    glGenVertexArrays(1, &stream_vao);
    glGenBuffers(1, &stream_pos);
    glGenBuffers(1, &stream_color);
  }

  ~Impl() {
    for (auto& [key, m] : meshes) release(m);
    glDeleteBuffers(1, &stream_pos);
    glDeleteBuffers(1, &stream_color);
    glDeleteVertexArrays(1, &stream_vao);
    glDeleteRenderbuffers(1, &color_rb);
    glDeleteRenderbuffers(1, &depth_rb);
    glDeleteFramebuffers(1, &fbo);
    glDeleteProgram(mesh_program);
    glDeleteProgram(point_program);
    glDeleteProgram(line_program);
  }

  static void release(GpuMesh& m) {
    glDeleteBuffers(1, &m.vbo);
    glDeleteBuffers(1, &m.ibo);
    glDeleteVertexArrays(1, &m.vao);
  }

  void ensure_framebuffer(int w, int h) {
    if (fbo != 0 && w == fb_width && h == fb_height) return;
    if (fbo == 0) {
      glGenFramebuffers(1, &fbo);
      glGenRenderbuffers(1, &color_rb);
      glGenRenderbuffers(1, &depth_rb);
    }
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    TM_ASSERT(glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE);
    fb_width = w;
    fb_height = h;
  }

  const GpuMesh& upload(const std::shared_ptr<const TriangleMesh>& mesh) {
    auto it = meshes.find(mesh.get());
    if (it != meshes.end() && it->second.owner.lock() == mesh) return it->second;
    if (it != meshes.end()) {
      release(it->second);
      meshes.erase(it);
    }
    GpuMesh g;
    g.owner = mesh;
    glGenVertexArrays(1, &g.vao);
    glBindVertexArray(g.vao);
    glGenBuffers(1, &g.vbo);
    glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh->vertices.size() * sizeof(Eigen::Vector3f)),
                 mesh->vertices.data(), GL_STATIC_DRAW);
    glEnableVertexAttribArray(0);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
    glGenBuffers(1, &g.ibo);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ibo);
    glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(mesh->indices.size() * sizeof(std::uint32_t)),
                 mesh->indices.data(), GL_STATIC_DRAW);
    glBindVertexArray(0);
    g.count = static_cast<GLsizei>(mesh->indices.size());
    return meshes[mesh.get()] = g;
  }

  void prune() {
    for (auto it = meshes.begin(); it != meshes.end();)
      if (it->second.owner.expired()) {
        release(it->second);
        it = meshes.erase(it);
      } else {
        ++it;
      }
  }

  void draw_meshes(const Scene& scene, const Eigen::Matrix4f& view_proj, bool transparent) {
    glUseProgram(mesh_program);
    set_mat4(mesh_program, "u_view_proj", view_proj);
    set_vec3(mesh_program, "u_eye", scene.camera.eye);
    // Key light from behind the camera, raised a little.
    const Vec3 back = (scene.camera.eye - scene.camera.look_at).normalized();
    set_vec3(mesh_program, "u_light", (back + 0.45 * scene.camera.up.normalized()).normalized());
    for (const MeshInstance& m : scene.meshes) {
      if (!m.mesh || m.mesh->indices.empty() || (m.color.a < 255) != transparent) continue;
      const GpuMesh& g = upload(m.mesh);
      set_mat4(mesh_program, "u_model", m.X_WM.matrix().cast<float>());
      set_vec4(mesh_program, "u_color", m.color);
      glUniform1i(glGetUniformLocation(mesh_program, "u_mode"),
                  m.shading == Shading::kLit ? 0 : (m.shading == Shading::kFlat ? 1 : 2));
      if (m.shading == Shading::kGrid) {
        set_vec3(mesh_program, "u_grid_u", m.grid_u);
        set_vec3(mesh_program, "u_grid_v", m.grid_v);
        glUniform1f(glGetUniformLocation(mesh_program, "u_grid"), static_cast<float>(m.grid_spacing));
      }
      glBindVertexArray(g.vao);
      glDrawElements(GL_TRIANGLES, g.count, GL_UNSIGNED_INT, nullptr);
    }
    glBindVertexArray(0);
  }

  void draw_points(const Scene& scene, const Eigen::Matrix4f& view_proj) {
    glUseProgram(point_program);
    set_mat4(point_program, "u_view_proj", view_proj);
    glBindVertexArray(stream_vao);
    for (const PointSet& ps : scene.points) {
      if (ps.p_W.empty()) continue;
      TM_ASSERT(ps.colors.size() == 1 || ps.colors.size() == ps.p_W.size());
      glBindBuffer(GL_ARRAY_BUFFER, stream_pos);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ps.p_W.size() * sizeof(Eigen::Vector3f)), ps.p_W.data(),
                   GL_STREAM_DRAW);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
      if (ps.colors.size() == ps.p_W.size() && ps.colors.size() > 1) {
        glBindBuffer(GL_ARRAY_BUFFER, stream_color);
        glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(ps.colors.size() * sizeof(Rgba)), ps.colors.data(),
                     GL_STREAM_DRAW);
        glEnableVertexAttribArray(1);
        glVertexAttribPointer(1, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(Rgba), nullptr);
      } else {
        glDisableVertexAttribArray(1);
        const Rgba c = ps.colors.empty() ? Rgba{} : ps.colors.front();
        glVertexAttrib4f(1, c.r / 255.f, c.g / 255.f, c.b / 255.f, c.a / 255.f);
      }
      glUniform1f(glGetUniformLocation(point_program, "u_size"), std::max(1.0f, ps.size_px));
      glUniform1i(glGetUniformLocation(point_program, "u_round"), ps.round ? 1 : 0);
      glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(ps.p_W.size()));
    }
    glDisableVertexAttribArray(1);
    glBindVertexArray(0);
  }

  void draw_lines(const Scene& scene, const Eigen::Matrix4f& view_proj, bool on_top) {
    glUseProgram(line_program);
    set_mat4(line_program, "u_view_proj", view_proj);
    glUniform2f(glGetUniformLocation(line_program, "u_viewport"), static_cast<float>(scene.width),
                static_cast<float>(scene.height));
    glBindVertexArray(stream_vao);
    glDisableVertexAttribArray(1);
    std::vector<Eigen::Vector3f> buf;
    for (const Polyline& l : scene.lines) {
      if (l.on_top != on_top || l.p_W.size() < 2) continue;
      buf.clear();
      for (const Vec3& p : l.p_W) buf.push_back(p.cast<float>());
      glBindBuffer(GL_ARRAY_BUFFER, stream_pos);
      glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(buf.size() * sizeof(Eigen::Vector3f)), buf.data(),
                   GL_STREAM_DRAW);
      glEnableVertexAttribArray(0);
      glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(Eigen::Vector3f), nullptr);
      set_vec4(line_program, "u_color", l.color);
      glUniform1f(glGetUniformLocation(line_program, "u_width"), std::max(1.0f, l.width_px));
      glDrawArrays(GL_LINE_STRIP, 0, static_cast<GLsizei>(buf.size()));
    }
    glBindVertexArray(0);
  }

  Image draw(const Scene& scene) {
    prune();
    ensure_framebuffer(scene.width, scene.height);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glViewport(0, 0, scene.width, scene.height);
    const auto& bg = scene.background;
    glClearColor(bg.r / 255.f, bg.g / 255.f, bg.b / 255.f, bg.a / 255.f);
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LEQUAL);
    glDepthMask(GL_TRUE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_BLEND);
    glEnable(GL_PROGRAM_POINT_SIZE);
    const double aspect = static_cast<double>(scene.width) / scene.height;
    const Eigen::Matrix4f view_proj =
        (projection_matrix(scene.camera, aspect) * view_matrix(scene.camera)).cast<float>();

    draw_meshes(scene, view_proj, false);
    draw_points(scene, view_proj);
    draw_lines(scene, view_proj, false);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    draw_meshes(scene, view_proj, true);
    glDisable(GL_DEPTH_TEST);
    draw_lines(scene, view_proj, true);
    glDepthMask(GL_TRUE);
    glFinish();

    Image img;
    img.width = scene.width;
    img.height = scene.height;
    img.rgba.resize(static_cast<std::size_t>(img.width) * img.height * 4);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, img.width, img.height, GL_RGBA, GL_UNSIGNED_BYTE, img.rgba.data());
    // GL's row 0 is the bottom; images are stored top first.
    const std::size_t row = static_cast<std::size_t>(img.width) * 4;
    std::vector<std::uint8_t> tmp(row);
    for (int y = 0; y < img.height / 2; ++y) {
      std::uint8_t* a = img.rgba.data() + static_cast<std::size_t>(y) * row;
      std::uint8_t* b = img.rgba.data() + static_cast<std::size_t>(img.height - 1 - y) * row;
      std::memcpy(tmp.data(), a, row);
      std::memcpy(a, b, row);
      std::memcpy(b, tmp.data(), row);
    }
    const GLenum err = glGetError();
    if (err != GL_NO_ERROR) {
      char msg[64];
      std::snprintf(msg, sizeof msg, "OpenGL error 0x%04x while rendering", err);
      throw std::runtime_error(msg);
    }
    return img;
  }
};

GlSceneRenderer::GlSceneRenderer() : impl_(std::make_unique<Impl>()) {}
GlSceneRenderer::~GlSceneRenderer() = default;
Image GlSceneRenderer::draw(const Scene& scene) { return impl_->draw(scene); }

}  // namespace throwmap::render::detail

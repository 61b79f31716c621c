#include "renderer/gl_renderer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <glm/gtc/type_ptr.hpp>

#include "renderer/body.h"
#include "renderer/clip_view.h"
#include "renderer/gl.h"
#include "renderer/surface.h"

#include <imgui.h>
#include <imgui_impl_opengl3.h>

namespace ainb::renderer {

const std::map<std::string, std::string>& EmbeddedShaders();

namespace {

GLuint Compile(GLenum type, const std::string& name) {
  const auto& shaders = EmbeddedShaders();
  auto it = shaders.find(name);
  if (it == shaders.end()) throw std::runtime_error("renderer: shader " + name + " is not embedded");
  const GLuint s = glCreateShader(type);
  const char* src = it->second.c_str();
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[2048];
    glGetShaderInfoLog(s, sizeof log, nullptr, log);
    throw std::runtime_error("renderer: " + name + " does not compile: " + log);
  }
  return s;
}

GLuint Program(const std::string& base) {
  const GLuint vs = Compile(GL_VERTEX_SHADER, base + ".vert"), fs = Compile(GL_FRAGMENT_SHADER, base + ".frag");
  const GLuint p = glCreateProgram();
  glAttachShader(p, vs);
  glAttachShader(p, fs);
  glLinkProgram(p);
  glDeleteShader(vs);
  glDeleteShader(fs);
  GLint ok = 0;
  glGetProgramiv(p, GL_LINK_STATUS, &ok);
  if (!ok) throw std::runtime_error("renderer: program " + base + " does not link");
  return p;
}

}  // namespace

struct GlRenderer::Impl {
  RenderSettings settings;
  GLuint mesh_prog = 0, ground_prog = 0, flat_prog = 0, shadow_prog = 0;
  std::vector<ColoredVertex> shadow_quads;  // reused: per blob, two triangles (blob in .color)
  GLuint mesh_vao = 0, mesh_vbo = 0, mesh_normal_vbo = 0;
  GLuint flat_vao = 0, flat_vbo = 0;
  GLuint ground_vao = 0, ground_vbo = 0;
  GLuint fbo = 0, color_rb = 0, depth_rb = 0;
  int fbo_w = 0, fbo_h = 0;

  void EnsureFbo(int w, int h) {
    if (settings.msaa_samples <= 1 || (fbo && w == fbo_w && h == fbo_h)) return;
    if (fbo) {
      glDeleteFramebuffers(1, &fbo);
      glDeleteRenderbuffers(1, &color_rb);
      glDeleteRenderbuffers(1, &depth_rb);
    }
    glGenFramebuffers(1, &fbo);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glGenRenderbuffers(1, &color_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, color_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, settings.msaa_samples, GL_RGBA8, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, color_rb);
    glGenRenderbuffers(1, &depth_rb);
    glBindRenderbuffer(GL_RENDERBUFFER, depth_rb);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, settings.msaa_samples, GL_DEPTH_COMPONENT24, w, h);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, depth_rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      settings.msaa_samples = 0;  // fall back to drawing directly
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      return;
    }
    fbo_w = w;
    fbo_h = h;
  }

  // Draws position + vec4 vertices with `program` (flat colour by default;
  // the shadow program reads the vec4 as blob parameters).
  void DrawFlat(const std::vector<ColoredVertex>& v, GLenum mode, const glm::mat4& vp, GLuint program = 0) {
    if (v.empty()) return;
    if (program == 0) program = flat_prog;
    glUseProgram(program);
    glUniformMatrix4fv(glGetUniformLocation(program, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    glBindVertexArray(flat_vao);
    glBindBuffer(GL_ARRAY_BUFFER, flat_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(v.size() * sizeof(ColoredVertex)), v.data(), GL_STREAM_DRAW);
    glDrawArrays(mode, 0, static_cast<GLsizei>(v.size()));
  }

  // Index buffers by BodyMesh::topology_id: topology never changes per
  // frame, so it is uploaded once per mesh (id 0: every draw, into slot 0).
  struct UploadedIndices {
    GLuint ibo = 0;
    size_t count = 0;
  };
  std::map<uint64_t, UploadedIndices> index_buffers;

  void DrawBody(const PosedBody& b, const glm::mat4& vp, const glm::vec3& eye) {
    const size_t nv = b.positions_m.size();
    UploadedIndices& ib = index_buffers[b.mesh->topology_id];
    if (ib.ibo == 0 || b.mesh->topology_id == 0) {
      if (ib.ibo == 0) glGenBuffers(1, &ib.ibo);
      glBindVertexArray(mesh_vao);
      glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ib.ibo);
      glBufferData(GL_ELEMENT_ARRAY_BUFFER, static_cast<GLsizeiptr>(b.mesh->indices.size() * sizeof(uint32_t)),
                   b.mesh->indices.data(), GL_STATIC_DRAW);
      ib.count = b.mesh->indices.size();
    }
    glUseProgram(mesh_prog);
    glUniformMatrix4fv(glGetUniformLocation(mesh_prog, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    glUniform4fv(glGetUniformLocation(mesh_prog, "u_color"), 1, glm::value_ptr(b.color));
    glUniform3fv(glGetUniformLocation(mesh_prog, "u_eye"), 1, glm::value_ptr(eye));
    glBindVertexArray(mesh_vao);
    // Positions and normals straight from the skinning output (no interleaving copy).
    glBindBuffer(GL_ARRAY_BUFFER, mesh_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(nv * sizeof(glm::vec3)), b.positions_m.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, mesh_normal_vbo);
    glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(nv * sizeof(glm::vec3)), b.normals.data(), GL_STREAM_DRAW);
    glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, sizeof(glm::vec3), nullptr);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ib.ibo);
    glDrawElements(GL_TRIANGLES, static_cast<GLsizei>(ib.count), GL_UNSIGNED_INT, nullptr);
  }
};

GlRenderer::GlRenderer(RenderSettings settings) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.settings = settings;
  m.mesh_prog = Program("mesh");
  m.ground_prog = Program("ground");
  m.flat_prog = Program("flat");
  m.shadow_prog = Program("shadow");
  glGenVertexArrays(1, &m.mesh_vao);
  glBindVertexArray(m.mesh_vao);
  glGenBuffers(1, &m.mesh_vbo);
  glGenBuffers(1, &m.mesh_normal_vbo);
  glEnableVertexAttribArray(0);
  glEnableVertexAttribArray(1);
  glGenVertexArrays(1, &m.flat_vao);
  glBindVertexArray(m.flat_vao);
  glGenBuffers(1, &m.flat_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.flat_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, sizeof(ColoredVertex), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_FLOAT, GL_FALSE, sizeof(ColoredVertex), reinterpret_cast<void*>(sizeof(glm::vec3)));
  glGenVertexArrays(1, &m.ground_vao);
  glBindVertexArray(m.ground_vao);
  glGenBuffers(1, &m.ground_vbo);
  glBindBuffer(GL_ARRAY_BUFFER, m.ground_vbo);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 3 * sizeof(float), nullptr);
  glBindVertexArray(0);
}

GlRenderer::~GlRenderer() {
  Impl& m = *impl_;
  glDeleteProgram(m.mesh_prog);
  glDeleteProgram(m.ground_prog);
  glDeleteProgram(m.flat_prog);
  glDeleteProgram(m.shadow_prog);
  GLuint vaos[] = {m.mesh_vao, m.flat_vao, m.ground_vao};
  glDeleteVertexArrays(3, vaos);
  GLuint bufs[] = {m.mesh_vbo, m.mesh_normal_vbo, m.flat_vbo, m.ground_vbo};
  glDeleteBuffers(4, bufs);
  for (const auto& [topology_id, ib] : m.index_buffers) glDeleteBuffers(1, &ib.ibo);
  if (m.fbo) {
    glDeleteFramebuffers(1, &m.fbo);
    glDeleteRenderbuffers(1, &m.color_rb);
    glDeleteRenderbuffers(1, &m.depth_rb);
  }
}

void GlRenderer::Render(const Scene& scene, const Camera& camera, int width, int height) {
  Impl& m = *impl_;
  GLint target_fbo = 0;
  glGetIntegerv(GL_DRAW_FRAMEBUFFER_BINDING, &target_fbo);
  m.EnsureFbo(width, height);
  const bool msaa = m.settings.msaa_samples > 1 && m.fbo;
  if (msaa) glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glViewport(0, 0, width, height);
  const glm::vec3 bg = m.settings.background;
  glClearColor(bg.r, bg.g, bg.b, 1.0f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  if (!scene.ui_occluders_px.empty()) {
    // Depth 0 under the UI: every later fragment there fails the depth test
    // before shading (GL_LEQUAL passes only at the near plane itself).
    glEnable(GL_SCISSOR_TEST);
    glClearDepth(0.0);
    for (const glm::vec4& r : scene.ui_occluders_px) {
      const int x = std::max(0, static_cast<int>(std::ceil(r.x))), w = static_cast<int>(std::floor(r.x + r.z)) - x;
      const int top = std::max(0, static_cast<int>(std::ceil(r.y))), h = static_cast<int>(std::floor(r.y + r.w)) - top;
      if (w <= 0 || h <= 0) continue;
      glScissor(x, height - top - h, w, h);
      glClear(GL_DEPTH_BUFFER_BIT);
    }
    glClearDepth(1.0);
    glDisable(GL_SCISSOR_TEST);
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_BLEND);
  glDepthMask(GL_TRUE);
  const glm::mat4 vp = camera.ViewProjection(static_cast<float>(width) / height);
  const glm::vec3 eye = camera.Eye();

  // Ground: a large quad around the focus.
  {
    const glm::vec3 c = scene.focus;
    const float r = 60.0f;
    const float quad[] = {c.x - r, 0, c.z - r, c.x + r, 0, c.z - r, c.x + r, 0, c.z + r,
                          c.x - r, 0, c.z - r, c.x + r, 0, c.z + r, c.x - r, 0, c.z + r};
    glUseProgram(m.ground_prog);
    glUniformMatrix4fv(glGetUniformLocation(m.ground_prog, "u_view_proj"), 1, GL_FALSE, glm::value_ptr(vp));
    glUniform3fv(glGetUniformLocation(m.ground_prog, "u_center"), 1, glm::value_ptr(c));
    glBindVertexArray(m.ground_vao);
    glBindBuffer(GL_ARRAY_BUFFER, m.ground_vbo);
    glBufferData(GL_ARRAY_BUFFER, sizeof quad, quad, GL_STREAM_DRAW);
    glDrawArrays(GL_TRIANGLES, 0, 6);
  }
  // Shadows, decals on the ground, then opaque bodies.
  glEnable(GL_BLEND);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(-1.0f, -4.0f);
  if (!scene.shadows.empty()) {
    m.shadow_quads.clear();
    for (const glm::vec4& blob : scene.shadows) {
      const float h = 1.7f * blob.z;  // exp(-2.5 d^2) < 1e-3 beyond
      const glm::vec3 a(blob.x - h, 0, blob.y - h), b(blob.x + h, 0, blob.y - h), c(blob.x + h, 0, blob.y + h),
          d(blob.x - h, 0, blob.y + h);
      for (const glm::vec3& p : {a, b, c, a, c, d}) m.shadow_quads.push_back({p, blob});
    }
    glDepthMask(GL_FALSE);
    glBlendFunc(GL_DST_COLOR, GL_ZERO);
    glUseProgram(m.shadow_prog);
    glUniform3fv(glGetUniformLocation(m.shadow_prog, "u_center"), 1, glm::value_ptr(scene.focus));
    m.DrawFlat(m.shadow_quads, GL_TRIANGLES, vp, m.shadow_prog);
    glDepthMask(GL_TRUE);
  }
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  m.DrawFlat(scene.decal_triangles, GL_TRIANGLES, vp);
  m.DrawFlat(scene.overlay_triangles, GL_TRIANGLES, vp);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisable(GL_BLEND);
  for (const PosedBody& b : scene.bodies)
    if (b.color.a >= 0.999f) m.DrawBody(b, vp, eye);
  m.DrawFlat(scene.lines, GL_LINES, vp);
  // Translucent bodies (ghosts, overlaid samples) without depth writes.
  glEnable(GL_BLEND);
  glDepthMask(GL_FALSE);
  for (const PosedBody& b : scene.bodies)
    if (b.color.a < 0.999f) m.DrawBody(b, vp, eye);
  glDepthMask(GL_TRUE);
  glDisable(GL_DEPTH_TEST);
  m.DrawFlat(scene.lines_on_top, GL_LINES, vp);
  glDisable(GL_BLEND);
  glBindVertexArray(0);
  if (msaa) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, static_cast<GLuint>(target_fbo));
    glBlitFramebuffer(0, 0, width, height, 0, 0, width, height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, static_cast<GLuint>(target_fbo));
  }
}

void DrawAnnotations(const Scene& scene, int width, int height) {
  DrawAnnotations(scene, AnnotationArea{0.0f, 0.0f, static_cast<float>(width), static_cast<float>(height)});
}

void DrawAnnotations(const Scene& scene, const AnnotationArea& area) {
  ImDrawList* dl = ImGui::GetForegroundDrawList();
  const float ax = area.x, ay = area.y;
  auto col = [](const glm::vec4& c) {
    // Linear tint -> sRGB-ish for the swatch, matching the shaded body.
    auto g = [](float v) { return static_cast<int>(std::pow(std::clamp(v, 0.0f, 1.0f), 1.0f / 2.2f) * 255.0f); };
    return IM_COL32(g(c.r), g(c.g), g(c.b), 255);
  };
  const ImU32 text = IM_COL32(25, 28, 34, 255);
  float y = ay + 12.0f;
  for (const LegendEntry& e : scene.legend) {
    dl->AddRectFilled(ImVec2(ax + 12, y), ImVec2(ax + 30, y + 14), col(e.color), 3.0f);
    dl->AddText(ImVec2(ax + 36, y), text, e.label.c_str());
    y += 20.0f;
  }
  if (scene.color_bar.visible) {
    const float x0 = ax + area.width - 232.0f, y0 = ay + 14.0f, w = 200.0f, h = 12.0f;
    dl->AddText(ImVec2(x0, y0), text, scene.color_bar.title.c_str());
    const int steps = 40;
    for (int i = 0; i < steps; ++i) {
      const float t0 = static_cast<float>(i) / steps;
      const glm::vec4 c = SlideColor(t0, 1.0f);
      const ImU32 u = IM_COL32(static_cast<int>(c.r * 255), static_cast<int>(c.g * 255), static_cast<int>(c.b * 255), 255);
      dl->AddRectFilled(ImVec2(x0 + w * t0, y0 + 18), ImVec2(x0 + w * (t0 + 1.0f / steps) + 0.5f, y0 + 18 + h), u);
    }
    char buf[32];
    dl->AddText(ImVec2(x0, y0 + 34), text, "0");
    std::snprintf(buf, sizeof buf, "%.0f+", scene.color_bar.max_value);
    dl->AddText(ImVec2(x0 + w - ImGui::CalcTextSize(buf).x, y0 + 34), text, buf);
  }
  float cy = ay + area.height - 8.0f - 16.0f * scene.captions.size();
  for (const std::string& c : scene.captions) {
    dl->AddText(ImVec2(ax + 12, cy), text, c.c_str());
    cy += 16.0f;
  }
}

OffscreenUi::OffscreenUi() {
  IMGUI_CHECKVERSION();
  ImGuiContext* previous = ImGui::GetCurrentContext();
  context_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(context_));
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;
  io.LogFilename = nullptr;
  ImGui_ImplOpenGL3_Init("#version 330 core");
  if (previous) ImGui::SetCurrentContext(previous);
}

OffscreenUi::~OffscreenUi() {
  ImGuiContext* previous = ImGui::GetCurrentContext();
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(context_));
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(static_cast<ImGuiContext*>(context_));
  if (previous != context_) ImGui::SetCurrentContext(previous);
}

void OffscreenUi::BeginFrame(int width, int height) {
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(context_));
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(static_cast<float>(width), static_cast<float>(height));
  io.DeltaTime = 1.0f / 60.0f;
  ImGui_ImplOpenGL3_NewFrame();
  ImGui::NewFrame();
}

void OffscreenUi::EndFrame() {
  ImGui::SetCurrentContext(static_cast<ImGuiContext*>(context_));
  ImGui::Render();
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
}

std::vector<uint8_t> RenderSceneToPixels(GlRenderer& renderer, OffscreenUi& ui, const Scene& scene,
                                         const Camera& camera, int width, int height) {
  renderer.Render(scene, camera, width, height);
  ui.BeginFrame(width, height);
  DrawAnnotations(scene, width, height);
  ui.EndFrame();
  glFinish();
  return ReadFramebufferRgba(width, height);
}

}  // namespace ainb::renderer

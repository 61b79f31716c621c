// Draws a Scene with OpenGL 3.3 core, the same code and shaders on both
// surfaces. Create after the surface's context is current; use on that
// context's thread only.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/camera.h"
#include "renderer/scene.h"

namespace ainb::renderer {

struct RenderSettings {
  // 0/1 = off; else renders into a multisampled FBO, then resolves. On
  // llvmpipe 4x costs ~12 ms at 1280x720, so it is for stills (ainb render).
  int msaa_samples = 0;
  glm::vec3 background{0.78f, 0.80f, 0.83f};  // sRGB
};

class GlRenderer {
 public:
  explicit GlRenderer(RenderSettings settings = {});
  ~GlRenderer();
  GlRenderer(const GlRenderer&) = delete;
  GlRenderer& operator=(const GlRenderer&) = delete;

  // Renders the scene into the current framebuffer (width x height pixels).
  void Render(const Scene& scene, const Camera& camera, int width, int height);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// 2D annotations (legend, colour bar, captions) for a Scene, drawn with
// Dear ImGui into the current frame's foreground draw list.
void DrawAnnotations(const Scene& scene, int width, int height);
// The same inside a rectangle of the window (pixels, top-left origin), for
// a viewport framed by UI panels.
struct AnnotationArea {
  float x = 0.0f, y = 0.0f, width = 0.0f, height = 0.0f;
};
void DrawAnnotations(const Scene& scene, const AnnotationArea& area);

// A Dear ImGui context with the OpenGL3 backend for offscreen images (the
// CLI): BeginFrame, draw with ImGui, EndFrame renders into the current
// framebuffer.
class OffscreenUi {
 public:
  OffscreenUi();
  ~OffscreenUi();
  void BeginFrame(int width, int height);
  void EndFrame();

 private:
  void* context_ = nullptr;  // ImGuiContext*, made current around each use
};

// Renders a scene offscreen with annotations and returns RGBA8 pixels, top
// row first. The surface must be current. Used by `ainb render` and tests.
std::vector<uint8_t> RenderSceneToPixels(GlRenderer& renderer, OffscreenUi& ui, const Scene& scene,
                                         const Camera& camera, int width, int height);

}  // namespace ainb::renderer

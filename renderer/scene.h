// What one image shows: posed bodies, ground decals, overlay lines and
// points, shadow blobs and 2D annotations. Built by renderer/clip_view from
// clips; drawn by the GL renderer. Plain data, no GL.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ainb::renderer {

struct BodyMesh;

struct PosedBody {
  const BodyMesh* mesh = nullptr;     // topology (indices); not owned
  std::vector<glm::vec3> positions_m; // skinned, world
  std::vector<glm::vec3> normals;
  glm::vec4 color{0.8f, 0.7f, 0.6f, 1.0f};  // linear RGB + opacity (< 1 = translucent)
};

struct ColoredVertex {
  glm::vec3 position_m;
  glm::vec4 color;
};

// A 2D colour legend entry and colour bar, drawn by the UI layer.
struct LegendEntry {
  std::string label;
  glm::vec4 color;
};
struct ColorBar {
  bool visible = false;
  std::string title;            // e.g. "foot slide (cm/s)"
  float max_value = 20.0f;      // value at the red end
};

struct Scene {
  std::vector<PosedBody> bodies;
  std::vector<ColoredVertex> decal_triangles;  // on the ground (footprints), 3 per triangle
  std::vector<ColoredVertex> overlay_triangles; // in the scene (markers), depth-tested
  std::vector<ColoredVertex> lines;            // depth-tested lines, 2 per segment
  std::vector<ColoredVertex> lines_on_top;     // skeleton overlay: drawn over everything
  std::vector<glm::vec4> shadows;              // x, z, radius (m), strength in [0, 1]
  glm::vec3 focus{0.0f};                       // ground fade centre
  std::vector<LegendEntry> legend;
  ColorBar color_bar;
  std::vector<std::string> captions;           // text lines (frame, slide values)
  glm::vec3 bounds_lo{0.0f}, bounds_hi{0.0f};  // of everything drawn, for framing
  // Screen rectangles (pixels: x, y from the top-left, width, height) that
  // opaque UI will cover: the renderer fills their depth so nothing is
  // shaded there (a software rasteriser pays per shaded pixel).
  std::vector<glm::vec4> ui_occluders_px;
};

}  // namespace ainb::renderer

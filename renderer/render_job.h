// High-level offscreen rendering used by `ainb render`, the tests and the
// bench: clips in, PNG pixels out. Creates its own OSMesa surface.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "motion/clip.h"
#include "renderer/camera.h"
#include "renderer/clip_view.h"

namespace ainb::renderer {

class Surface;
class GlRenderer;
class OffscreenUi;

// One clip to draw, with its segments and placement.
struct RenderClip {
  const motion::Clip* clip = nullptr;
  std::vector<ClipSegment> segments;
  glm::vec3 offset_m{0.0f};
  float opacity = 1.0f;
  motion::ContactParams contact_params;  // the contact overlay's thresholds
};

struct RenderRequest {
  std::vector<RenderClip> clips;
  int frame = 0;              // single-frame mode
  int filmstrip_every = 0;    // > 0: filmstrip mode
  float filmstrip_spread_m = -1.0f;  // see AddFilmstrip (< 0 = automatic)
  OverlayOptions overlays;
  int width = 1280, height = 720;
  bool legend = true;         // 2D legend, colour bar and captions
  // Pixel rectangles (x, y from the top-left, w, h) the caller covers with
  // its own opaque drawing: left at the background colour, never shaded.
  std::vector<glm::vec4> ui_occluders_px;
};

// Owns an offscreen GL context, renderer and body library; reuse it for
// many images (the bodies are generated once).
class OffscreenRenderer {
 public:
  // smpl_path may be "" (built-in body). Throws on failure (no OSMesa, bad
  // SMPL file) with a readable message.
  OffscreenRenderer(int width, int height, const std::string& smpl_path = "", int msaa_samples = 0);
  ~OffscreenRenderer();
  // Renders one image: RGBA8, top row first, width x height of the request
  // (must match the constructor's size).
  std::vector<uint8_t> Render(const RenderRequest& request);
  // The camera the last Render used (framing is automatic).
  const Camera& LastCamera() const { return camera_; }

 private:
  std::unique_ptr<Surface> surface_;
  std::unique_ptr<GlRenderer> gl_;
  std::unique_ptr<OffscreenUi> ui_;
  std::unique_ptr<SmplModel> smpl_;
  std::unique_ptr<BodyLibrary> bodies_;
  // FK and contact analysis of the last request's clips, reused while the
  // same clips are rendered again (frame sequences). Keyed by the request's
  // clips and a fingerprint of their data, since a clip's address may be
  // reused by another clip.
  std::vector<RenderClip> prepared_for_;
  std::vector<uint64_t> prepared_fingerprints_;
  std::vector<PreparedClip> prepared_;
  Camera camera_;
  int width_, height_;
};

// Default cameras: a 3/4 front view following the body at `frame`, and a
// side view framing a whole filmstrip.
Camera FollowCamera(const PreparedClip& clip, int frame);
// spread_m: the filmstrip's pose spread (then the camera looks at the row
// from the front instead of across the path).
// rows: how many clips lie in rows side by side (FilmstripRowOffsets).
Camera FilmstripCamera(const Scene& scene, const PreparedClip& clip, float aspect, float spread_m = 0.0f, int rows = 1);

}  // namespace ainb::renderer

#include "renderer/render_job.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "motion/rotation.h"
#include "renderer/gl_renderer.h"
#include "renderer/surface.h"

namespace ainb::renderer {
namespace {
// FNV-1a over a clip's motion data: tells clips apart that share an address.
uint64_t Fingerprint(const motion::Clip& c) {
  uint64_t h = 1469598103934665603ull;
  auto mix = [&](const void* p, size_t n) {
    const unsigned char* b = static_cast<const unsigned char*>(p);
    for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  };
  const auto& d = c.Data();
  mix(d.root_translation_m.data(), d.root_translation_m.size() * sizeof(glm::vec3));
  mix(d.local_rotations.data(), d.local_rotations.size() * sizeof(glm::quat));
  mix(d.skeleton.rest_offsets_m.data(), d.skeleton.rest_offsets_m.size() * sizeof(glm::vec3));
  return h;
}
}  // namespace

Camera FollowCamera(const PreparedClip& pc, int frame) {
  frame = std::clamp(frame, 0, pc.clip->FrameCount() - 1);
  const size_t i = static_cast<size_t>(frame) * pc.clip->JointCount();
  Camera c;
  const glm::vec3 root = pc.positions_m[i];
  c.target = glm::vec3(root.x, 0.85f, root.z);
  c.yaw_rad = motion::HeadingOfRotation(pc.rotations[i]) + 0.75f;
  c.pitch_rad = 0.22f;
  c.distance_m = 3.6f;
  return c;
}

Camera FilmstripCamera(const Scene& scene, const PreparedClip& pc, float aspect, float spread_m, int rows) {
  Camera c;
  const int last = pc.clip->FrameCount() - 1;
  const glm::vec3 d = pc.positions_m[static_cast<size_t>(last) * pc.clip->JointCount()] - pc.positions_m[0];
  // Look across the path (from its right-hand side), slightly from above;
  // a spread row of in-place poses is seen from the front, a little turned.
  if (spread_m > 0.0f) c.yaw_rad = motion::HeadingOfRotation(pc.rotations[0]) + 0.35f;
  else c.yaw_rad = (d.x * d.x + d.z * d.z > 0.01f ? std::atan2(d.x, d.z) : 0.0f) - 1.5707963f;
  c.pitch_rad = rows > 1 ? 0.75f : 0.3f;  // rows one behind the other: from higher up, so they part
  c.Frame(scene.bounds_lo, scene.bounds_hi, aspect);
  c.distance_m *= 0.8f;  // bounds are generous (a sphere): come in a little
  return c;
}

OffscreenRenderer::OffscreenRenderer(int width, int height, const std::string& smpl_path, int msaa_samples)
    : width_(width), height_(height) {
  surface_ = CreateOffscreenSurface(width, height);
  RenderSettings settings;
  settings.msaa_samples = msaa_samples;
  gl_ = std::make_unique<GlRenderer>(settings);
  ui_ = std::make_unique<OffscreenUi>();
  if (!smpl_path.empty()) smpl_ = std::make_unique<SmplModel>(SmplModel::Load(smpl_path));
  bodies_ = std::make_unique<BodyLibrary>(smpl_.get());
}

OffscreenRenderer::~OffscreenRenderer() {
  // GL objects go before the context.
  ui_.reset();
  gl_.reset();
  surface_.reset();
}

std::vector<uint8_t> OffscreenRenderer::Render(const RenderRequest& r) {
  if (r.clips.empty()) throw std::runtime_error("render: nothing to draw");
  if (r.width != width_ || r.height != height_) throw std::runtime_error("render: size differs from the renderer's");
  auto same = [](const RenderClip& a, const RenderClip& b) {
    if (a.clip != b.clip || a.offset_m != b.offset_m || a.opacity != b.opacity || a.segments.size() != b.segments.size())
      return false;
    for (size_t i = 0; i < a.segments.size(); ++i)
      if (a.segments[i].kind != b.segments[i].kind || a.segments[i].first != b.segments[i].first ||
          a.segments[i].count != b.segments[i].count)
        return false;
    return true;
  };
  // A filmstrip of several clips: each on its own row.
  std::vector<RenderClip> clips = r.clips;
  if (r.filmstrip_every > 0 && clips.size() > 1) {
    std::vector<const motion::Clip*> ptrs;
    for (const RenderClip& c : clips) ptrs.push_back(c.clip);
    const std::vector<glm::vec3> rows = FilmstripRowOffsets(ptrs, r.filmstrip_every);
    for (size_t i = 0; i < clips.size(); ++i) clips[i].offset_m = rows[i];
  }
  std::vector<uint64_t> prints;
  for (const RenderClip& c : clips) prints.push_back(Fingerprint(*c.clip));
  bool reuse = prepared_for_.size() == clips.size() && prints == prepared_fingerprints_;
  for (size_t i = 0; reuse && i < clips.size(); ++i) reuse = same(prepared_for_[i], clips[i]);
  if (!reuse) {
    prepared_.clear();
    prepared_.reserve(clips.size());
    for (const RenderClip& c : clips) prepared_.push_back(PreparedClip::Make(*c.clip, c.segments, c.offset_m, c.opacity, c.contact_params));
    prepared_for_ = clips;
    prepared_fingerprints_ = prints;
  }
  const std::vector<PreparedClip>& prepared = prepared_;
  Scene scene;
  float spread = 0.0f;
  for (const PreparedClip& p : prepared) {
    if (r.filmstrip_every > 0) {
      const size_t captions = scene.captions.size();
      const float used = AddFilmstrip(scene, p, r.filmstrip_every, r.overlays, *bodies_, r.filmstrip_spread_m);
      if (prepared.size() > 1)  // say which row is which
        for (size_t i = captions; i < scene.captions.size(); ++i)
          scene.captions[i] = "row " + std::to_string(&p - &prepared.front() + 1) + ": " + scene.captions[i];
      if (&p == &prepared.front()) spread = used;  // the camera follows the first row
    }
    else AddFrame(scene, p, r.frame, r.overlays, *bodies_);
  }
  std::vector<const PreparedClip*> ptrs;
  for (const PreparedClip& p : prepared) ptrs.push_back(&p);
  FinishScene(scene, ptrs, r.overlays);
  if (!r.legend) {
    scene.legend.clear();
    scene.captions.clear();
    scene.color_bar.visible = false;
  }
  const float aspect = static_cast<float>(width_) / height_;
  camera_ = r.filmstrip_every > 0 ? FilmstripCamera(scene, prepared[0], aspect, spread, static_cast<int>(prepared.size()))
                                  : FollowCamera(prepared[0], r.frame);
  if (r.filmstrip_every <= 0 && prepared.size() > 1) {
    // Several samples: frame them all.
    glm::vec3 lo = scene.bounds_lo, hi = scene.bounds_hi;
    camera_.Frame(lo, hi, aspect);
    camera_.target.y = 0.85f;
  }
  scene.ui_occluders_px = r.ui_occluders_px;
  surface_->MakeCurrent();
  return RenderSceneToPixels(*gl_, *ui_, scene, camera_, width_, height_);
}

}  // namespace ainb::renderer

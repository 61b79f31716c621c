#include "renderer/clip_view.h"

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::renderer {
namespace {

constexpr float kPi = 3.14159265358979f;

void AddDisc(std::vector<ColoredVertex>& tris, const glm::vec3& c, float rx, float rz, float yaw, const glm::vec4& color,
             int sides = 14) {
  const glm::vec3 ax(std::cos(yaw), 0.0f, -std::sin(yaw)), az(std::sin(yaw), 0.0f, std::cos(yaw));
  for (int i = 0; i < sides; ++i) {
    const float a0 = 2.0f * kPi * i / sides, a1 = 2.0f * kPi * (i + 1) / sides;
    tris.push_back({c, color});
    tris.push_back({c + ax * (rx * std::cos(a0)) + az * (rz * std::sin(a0)), color});
    tris.push_back({c + ax * (rx * std::cos(a1)) + az * (rz * std::sin(a1)), color});
  }
}

void Pose(PosedBody& body, const PreparedClip& pc, int frame, BodyLibrary& lib, BodyDetail detail) {
  const motion::Clip& clip = *pc.clip;
  const BodyMesh& mesh = lib.For(clip.GetSkeleton(), detail);
  const int n = clip.JointCount();
  std::vector<glm::vec3> rest = RestJointPositions(mesh.skeleton);
  std::vector<glm::vec3> joints(n);
  std::vector<glm::quat> rots(n);
  // FK on the mesh's own skeleton (SMPL's regressed joints, or the clip's).
  motion::ForwardKinematicsJob fk;
  fk.skeleton = &mesh.skeleton;
  fk.root_translation_m = clip.RootTranslation(frame) + pc.offset_m;
  fk.local_rotations = clip.FrameRotations(frame);
  fk.global_positions_m = joints;
  fk.global_rotations = rots;
  fk.Run();
  std::vector<glm::vec3> blend;
  if (lib.UsesSmpl()) lib.Smpl()->PoseOffsets(clip.FrameRotations(frame), blend);
  body.mesh = &mesh;
  body.positions_m.resize(mesh.rest_positions_m.size());
  body.normals.resize(mesh.rest_positions_m.size());
  SkinningJob job;
  job.mesh = &mesh;
  job.joint_rotations = rots;
  job.joint_positions_m = joints;
  job.rest_joint_positions_m = rest;
  job.rest_offsets_m = blend;
  job.out_positions_m = body.positions_m;
  job.out_normals = body.normals;
  job.Run();
}

const glm::vec3& JointAt(const PreparedClip& pc, int frame, int joint) {
  return pc.positions_m[static_cast<size_t>(frame) * pc.clip->JointCount() + joint];
}

void AddShadow(Scene& s, const PreparedClip& pc, int frame, float strength) {
  const glm::vec3 root = JointAt(pc, frame, motion::kPelvis);
  s.shadows.push_back({root.x, root.z, 0.38f, 0.38f * strength});
  for (int j : {motion::kLeftFoot, motion::kRightFoot, motion::kLeftAnkle, motion::kRightAnkle}) {
    const glm::vec3 p = JointAt(pc, frame, j);
    const float lift = std::clamp(1.0f - p.y / 0.4f, 0.0f, 1.0f);
    s.shadows.push_back({p.x, p.z, 0.09f, 0.35f * strength * lift});
  }
}

void AddOverlays(Scene& s, const PreparedClip& pc, int frame, const OverlayOptions& o) {
  const int n = pc.clip->JointCount();
  const float fps = pc.clip->Fps();
  using motion::kFootSlotCount;
  if (o.slide) {
    for (int f = 0; f <= frame; ++f) {
      for (int slot = 0; slot < kFootSlotCount; ++slot) {
        const size_t i = static_cast<size_t>(f) * kFootSlotCount + slot;
        if (!pc.contacts.contact[i]) continue;
        const glm::vec3 p = JointAt(pc, f, motion::FootSlotJoint(slot));
        const float cm_s = pc.contacts.slide_m[i] * fps * 100.0f;
        const float yaw = motion::HeadingOfRotation(pc.rotations[static_cast<size_t>(f) * n]);
        AddDisc(s.decal_triangles, glm::vec3(p.x, 0.002f, p.z), 0.022f, 0.03f, yaw, SlideColor(cm_s, o.slide_max_cm_s), 10);
      }
    }
  }
  if (o.contacts) {
    for (int side = 0; side < 2; ++side) {
      const int ankle = side ? motion::kRightAnkleSlot : motion::kLeftAnkleSlot;
      const int toe = side ? motion::kRightToeSlot : motion::kLeftToeSlot;
      const size_t base = static_cast<size_t>(frame) * kFootSlotCount;
      const bool on = pc.contacts.contact[base + ankle] || pc.contacts.contact[base + toe];
      const glm::vec3 a = JointAt(pc, frame, motion::FootSlotJoint(ankle)), t = JointAt(pc, frame, motion::FootSlotJoint(toe));
      const glm::vec3 c((a.x + t.x) * 0.5f, 0.004f, (a.z + t.z) * 0.5f);
      const glm::vec4 color = on ? glm::vec4(0.15f, 0.85f, 0.35f, 0.9f) : glm::vec4(0.95f, 0.95f, 0.95f, 0.45f);
      AddDisc(s.overlay_triangles, c, 0.07f, 0.07f, 0.0f, color, 20);
      // A vertical tick from the ground to the toe shows the lift.
      s.lines.push_back({glm::vec3(t.x, 0.004f, t.z), color});
      s.lines.push_back({t, color});
    }
  }
  if (o.trajectory) {
    for (int f = 1; f < pc.clip->FrameCount(); ++f) {
      const glm::vec3 a = JointAt(pc, f - 1, 0), b = JointAt(pc, f, 0);
      const glm::vec4 c = SegmentColor(pc.KindAt(f)) * glm::vec4(0.8f, 0.8f, 0.8f, 1.0f);
      s.lines.push_back({glm::vec3(a.x, 0.006f, a.z), c});
      s.lines.push_back({glm::vec3(b.x, 0.006f, b.z), c});
    }
    for (int f = 0; f < pc.clip->FrameCount(); f += 10) {
      const glm::vec3 p = JointAt(pc, f, 0);
      const float yaw = motion::HeadingOfRotation(pc.rotations[static_cast<size_t>(f) * n]);
      const glm::vec3 d(std::sin(yaw), 0.0f, std::cos(yaw));
      const glm::vec4 c(0.1f, 0.1f, 0.12f, 1.0f);
      s.lines.push_back({glm::vec3(p.x, 0.006f, p.z), c});
      s.lines.push_back({glm::vec3(p.x, 0.006f, p.z) + d * 0.15f, c});
    }
  }
  if (o.skeleton) {
    for (int j = 1; j < n; ++j) {
      const glm::vec4 c(0.05f, 0.05f, 0.08f, 1.0f);
      s.lines_on_top.push_back({JointAt(pc, frame, pc.clip->GetSkeleton().parents[j]), c});
      s.lines_on_top.push_back({JointAt(pc, frame, j), c});
    }
  }
}

}  // namespace

glm::vec4 SegmentColor(SegmentKind k) {
  switch (k) {
    case SegmentKind::kHistory: return {0.22f, 0.42f, 0.78f, 1.0f};
    case SegmentKind::kTransition: return {0.55f, 0.55f, 0.57f, 1.0f};
    case SegmentKind::kTarget: return {0.90f, 0.48f, 0.16f, 1.0f};
    default: return {0.76f, 0.62f, 0.50f, 1.0f};
  }
}

OverlayOptions ParseOverlays(const std::string& csv) {
  OverlayOptions o;
  std::stringstream ss(csv);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item.empty() || item == "none") continue;
    if (item == "all") {
      o.contacts = o.slide = o.trajectory = o.skeleton = true;
    } else if (item == "contacts") o.contacts = true;
    else if (item == "slide") o.slide = true;
    else if (item == "trajectory") o.trajectory = true;
    else if (item == "skeleton") o.skeleton = true;
    else if (item == "ghosts") o.ghost_count = 4;
    else throw motion::Error("unknown overlay '" + item + "' (valid: contacts, slide, trajectory, skeleton, ghosts, all, none)");
  }
  return o;
}

glm::vec4 SlideColor(float cm_s, float max_cm_s) {
  const float t = std::clamp(cm_s / std::max(max_cm_s, 1e-3f), 0.0f, 1.0f);
  const glm::vec3 planted(0.55f, 0.62f, 0.72f), mid(0.95f, 0.80f, 0.20f), hot(0.85f, 0.10f, 0.08f);
  const glm::vec3 c = t < 0.5f ? glm::mix(planted, mid, t * 2.0f) : glm::mix(mid, hot, (t - 0.5f) * 2.0f);
  return glm::vec4(c, 1.0f);
}

BodyLibrary::BodyLibrary(const SmplModel* smpl, std::vector<float> betas) : smpl_(smpl), betas_(std::move(betas)) {}

const BodyMesh& BodyLibrary::For(const motion::Skeleton& skeleton, BodyDetail detail) {
  if (smpl_) {
    if (!smpl_mesh_) smpl_mesh_ = std::make_unique<BodyMesh>(smpl_->ShapedMesh(betas_));
    return *smpl_mesh_;
  }
  std::vector<float> key;
  for (const glm::vec3& o : skeleton.rest_offsets_m) key.insert(key.end(), {o.x, o.y, o.z});
  key[0] = key[1] = key[2] = 0.0f;  // the root's rest position does not shape the body
  BuiltinBodyParams params;
  if (detail == BodyDetail::kLight) params.cell_m = 0.032f;
  key.push_back(params.cell_m);
  auto it = builtin_.find(key);
  if (it == builtin_.end())
    it = builtin_.emplace(key, std::make_unique<BodyMesh>(MakeBuiltinBody(BodySkeletonFor(skeleton), params))).first;
  return *it->second;
}

PreparedClip PreparedClip::Make(const motion::Clip& clip, std::vector<ClipSegment> segments, glm::vec3 offset_m,
                                float opacity,
                                const motion::ContactParams& contact_params) {
  if (!motion::IsCanonicalTopology(clip.GetSkeleton()))
    throw motion::Error("render: the clip is not on the canonical skeleton");
  PreparedClip p;
  p.clip = &clip;
  p.segments = std::move(segments);
  p.offset_m = offset_m;
  p.opacity = opacity;
  p.positions_m = motion::GlobalPositions(clip);
  p.rotations = motion::GlobalRotations(clip);
  p.contacts = motion::AnalyzeContacts(motion::Span<const glm::vec3>(p.positions_m), clip.FrameCount(), clip.Fps(), contact_params);
  for (glm::vec3& v : p.positions_m) v += offset_m;
  return p;
}

SegmentKind PreparedClip::KindAt(int frame) const {
  for (const ClipSegment& s : segments)
    if (frame >= s.first && frame < s.first + s.count) return s.kind;
  return SegmentKind::kPlain;
}

void AddFrame(Scene& scene, const PreparedClip& pc, int frame, const OverlayOptions& o, BodyLibrary& lib) {
  frame = std::clamp(frame, 0, pc.clip->FrameCount() - 1);
  for (int g = o.ghost_count; g >= 1; --g) {
    const int f = frame - g * std::max(o.ghost_step, 1);
    if (f < 0) continue;
    PosedBody ghost;
    Pose(ghost, pc, f, lib, BodyDetail::kLight);
    ghost.color = SegmentColor(pc.KindAt(f));
    ghost.color.a = 0.18f + 0.25f * (1.0f - static_cast<float>(g) / (o.ghost_count + 1));
    scene.bodies.push_back(std::move(ghost));
  }
  PosedBody body;
  Pose(body, pc, frame, lib, pc.opacity < 1.0f ? BodyDetail::kLight : BodyDetail::kFull);
  body.color = SegmentColor(pc.KindAt(frame));
  body.color.a = pc.opacity;
  scene.bodies.push_back(std::move(body));
  AddShadow(scene, pc, frame, pc.opacity);
  AddOverlays(scene, pc, frame, o);
  scene.focus = JointAt(pc, frame, 0);
  char buf[160];
  const size_t base = static_cast<size_t>(frame) * motion::kFootSlotCount;
  const float k = pc.clip->Fps() * 100.0f;
  const float left = std::max(pc.contacts.slide_m[base + motion::kLeftAnkleSlot], pc.contacts.slide_m[base + motion::kLeftToeSlot]) * k;
  const float right = std::max(pc.contacts.slide_m[base + motion::kRightAnkleSlot], pc.contacts.slide_m[base + motion::kRightToeSlot]) * k;
  std::snprintf(buf, sizeof buf, "frame %d / %d  (%s)   slide L %.1f cm/s  R %.1f cm/s", frame, pc.clip->FrameCount() - 1,
                SegmentName(pc.KindAt(frame)), left, right);
  scene.captions.push_back(buf);
}

float FilmstripPathLengthM(const motion::Clip& clip, int every_k) {
  every_k = std::max(every_k, 1);
  // The root's ground path through the poses drawn (sampled at the poses,
  // so the pelvis' sway between them adds little).
  float length = 0.0f;
  for (int f = every_k; f < clip.FrameCount(); f += every_k) {
    const glm::vec3 d = clip.RootTranslation(f) - clip.RootTranslation(f - every_k);
    length += glm::length(glm::vec2(d.x, d.z));
  }
  return length;
}

bool FilmstripInPlace(const motion::Clip& clip, int every_k) {
  every_k = std::max(every_k, 1);
  const int poses = (clip.FrameCount() - 1) / every_k + 1;
  // The poses crowd (< 0.3 m apart on average) and the whole path is shorter
  // than a stride (1 m): a long walk of many poses is not in place.
  const float length = FilmstripPathLengthM(clip, every_k);
  return length < 0.3f * std::max(poses - 1, 1) && length < 1.0f;
}

float AutoFilmstripSpread(const PreparedClip& pc, int every_k) { return FilmstripInPlace(*pc.clip, every_k) ? 0.55f : 0.0f; }

std::vector<glm::vec3> FilmstripRowOffsets(const std::vector<const motion::Clip*>& clips, int every_k) {
  std::vector<glm::vec3> offsets(clips.size(), glm::vec3(0.0f));
  if (clips.size() < 2) return offsets;
  const motion::Clip& first = *clips[0];
  const glm::vec3 d = first.RootTranslation(first.FrameCount() - 1) - first.RootTranslation(0);
  const glm::vec2 ahead(d.x, d.z);
  glm::vec3 across;
  if (!FilmstripInPlace(first, every_k) && glm::length(ahead) > 0.5f) {
    const glm::vec2 u = glm::normalize(ahead);
    across = glm::vec3(-u.y, 0.0f, u.x);  // the path's right
  } else {  // in place (or back where it began): rows one behind the other
    const float yaw = motion::RootHeadingRad(first, 0);
    across = glm::vec3(std::sin(yaw), 0.0f, std::cos(yaw));
  }
  float widest = 0.0f;
  for (const motion::Clip* c : clips) {
    float lo = 1e9f, hi = -1e9f;
    for (int f = 0; f < c->FrameCount(); ++f) {
      const float t = glm::dot(c->RootTranslation(f), across);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
    }
    widest = std::max(widest, hi - lo);
  }
  const float spacing = widest + 1.0f;
  for (size_t i = 0; i < clips.size(); ++i) offsets[i] = across * (spacing * static_cast<float>(i));
  return offsets;
}

float AddFilmstrip(Scene& scene, const PreparedClip& pc, int every_k, const OverlayOptions& o, BodyLibrary& lib,
                   float spread_m) {
  every_k = std::max(every_k, 1);
  if (spread_m < 0.0f) spread_m = AutoFilmstripSpread(pc, every_k);
  const int last = pc.clip->FrameCount() - 1;
  // The body's right at frame 0 (it faces +Z rotated by its heading).
  const float yaw0 = motion::HeadingOfRotation(pc.rotations[0]);
  const glm::vec3 right(-std::cos(yaw0), 0.0f, std::sin(yaw0));
  int index = 0;
  for (int f = 0; f <= last; f += every_k, ++index) {
    PosedBody body;
    Pose(body, pc, f, lib, BodyDetail::kFull);
    const glm::vec3 shift = right * (spread_m * index);
    for (glm::vec3& p : body.positions_m) p += shift;
    body.color = SegmentColor(pc.KindAt(f));
    body.color.a = pc.opacity;
    scene.bodies.push_back(std::move(body));
    const size_t before = scene.shadows.size();
    AddShadow(scene, pc, f, 0.7f * pc.opacity);
    for (size_t i = before; i < scene.shadows.size(); ++i) {
      scene.shadows[i].x += shift.x;
      scene.shadows[i].y += shift.z;
    }
  }
  char buf[128];
  if (spread_m <= 0.0f) {
    OverlayOptions lines = o;
    lines.ghost_count = 0;
    lines.skeleton = false;
    AddOverlays(scene, pc, last, lines);
    std::snprintf(buf, sizeof buf, "every %d frames, %d poses", every_k, index);
  } else {
    std::snprintf(buf, sizeof buf, "every %d frames, %d poses, spread %.2f m apart (the motion stays in place)", every_k,
                  index, spread_m);
  }
  const glm::vec3 mid = (JointAt(pc, 0, 0) + JointAt(pc, last, 0)) * 0.5f + right * (spread_m * (index - 1) * 0.5f);
  scene.focus = mid;
  scene.captions.push_back(buf);
  return spread_m;
}

void FinishScene(Scene& scene, const std::vector<const PreparedClip*>& clips, const OverlayOptions& o) {
  std::set<SegmentKind> kinds;
  for (const PreparedClip* c : clips) {
    if (c->segments.empty()) kinds.insert(SegmentKind::kPlain);
    for (const ClipSegment& s : c->segments) kinds.insert(s.kind);
  }
  for (SegmentKind k : {SegmentKind::kHistory, SegmentKind::kTransition, SegmentKind::kTarget})
    if (kinds.count(k)) scene.legend.push_back({SegmentName(k), SegmentColor(k)});
  if (o.slide) {
    scene.color_bar.visible = true;
    scene.color_bar.title = "foot slide in contact (cm/s)";
    scene.color_bar.max_value = o.slide_max_cm_s;
  }
  glm::vec3 lo(1e9f), hi(-1e9f);
  for (const PosedBody& b : scene.bodies)
    for (const glm::vec3& p : b.positions_m) {
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  if (lo.x > hi.x) lo = hi = glm::vec3(0.0f);
  lo.y = std::min(lo.y, 0.0f);
  scene.bounds_lo = lo;
  scene.bounds_hi = hi;
}

}  // namespace ainb::renderer

#include "motion/transitions.h"

#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

void CheckNeighbours(const Clip& before, const Clip& after, int frames) {
  if (frames < 1) throw Error("transition: needs at least 1 frame");
  if (before.FrameCount() < 2) throw Error("transition: the history needs at least 2 frames");
  if (after.FrameCount() < 1) throw Error("transition: the target is empty");
  if (before.JointCount() != after.JointCount()) throw Error("transition: history and target are on different skeletons");
}

// Rotation offset decay: q0 = source * inverse(target) as axis-angle, decayed
// along its axis (angular velocity projected on the axis).
glm::quat InertializeRotation(const glm::quat& source, const glm::quat& source_prev, const glm::quat& target, float fps,
                              float blend_s, float t_s) {
  glm::quat off = source * glm::inverse(target);
  if (off.w < 0) off = -off;
  const glm::vec3 aa = AxisAngleFromQuat(off);
  const float angle = glm::length(aa);
  if (angle < 1e-6f) return target;
  const glm::vec3 axis = aa / angle;
  glm::quat prev_off = source_prev * glm::inverse(target);
  if (glm::dot(prev_off, off) < 0) prev_off = -prev_off;
  // Angular velocity of the offset about its own axis (rad/s).
  const glm::vec3 dq = AxisAngleFromQuat(glm::normalize(off * glm::inverse(prev_off)));
  const float v0 = glm::dot(dq, axis) * fps;
  return glm::normalize(QuatFromAxisAngle(axis * InertializeOffset(angle, v0, blend_s, t_s)) * target);
}

}  // namespace

const char* TransitionMethodName(TransitionMethod m) {
  switch (m) {
    case TransitionMethod::kInterpolation: return "interp";
    case TransitionMethod::kInertialization: return "inertialization";
    case TransitionMethod::kHardCut: return "hard_cut";
    case TransitionMethod::kHold: return "hold";
  }
  return "?";
}

TransitionMethod ParseTransitionMethod(const std::string& name) {
  for (TransitionMethod m : {TransitionMethod::kInterpolation, TransitionMethod::kInertialization, TransitionMethod::kHardCut,
                             TransitionMethod::kHold})
    if (name == TransitionMethodName(m)) return m;
  throw Error("unknown transition method '" + name + "' (valid: interp, inertialization, hard_cut, hold)");
}

float InertializeOffset(float x0, float v0, float blend_s, float t) {
  if (x0 == 0.0f) return 0.0f;
  // Work with a positive offset; velocity away from zero would overshoot.
  const float sign = x0 > 0 ? 1.0f : -1.0f;
  x0 *= sign;
  v0 *= sign;
  if (v0 > 0) v0 = 0;
  float t1 = blend_s;
  if (v0 < 0) t1 = std::min(t1, -5.0f * x0 / v0);
  if (t1 <= 0 || t >= t1) return 0.0f;
  const float a0 = (-8.0f * v0 * t1 - 20.0f * x0) / (t1 * t1);
  const float A = -(a0 * t1 * t1 + 6.0f * v0 * t1 + 12.0f * x0) / (2.0f * std::pow(t1, 5.0f));
  const float B = (3.0f * a0 * t1 * t1 + 16.0f * v0 * t1 + 30.0f * x0) / (2.0f * std::pow(t1, 4.0f));
  const float C = -(3.0f * a0 * t1 * t1 + 12.0f * v0 * t1 + 20.0f * x0) / (2.0f * std::pow(t1, 3.0f));
  const float x = (((A * t + B) * t + C) * t + 0.5f * a0) * t * t + v0 * t + x0;
  return sign * x;
}

Clip MakeTransition(TransitionMethod method, const Clip& before, const Clip& after, int frames) {
  CheckNeighbours(before, after, frames);
  const int n = before.JointCount(), b1 = before.FrameCount() - 1;
  const float fps = before.Fps();
  ClipData d;
  d.fps = fps;
  d.skeleton = before.GetSkeleton();
  d.root_translation_m.resize(frames);
  d.local_rotations.resize(static_cast<size_t>(frames) * n);
  const glm::vec3 p0 = before.RootTranslation(b1), p1 = after.RootTranslation(0);
  // Inertialization blends over the whole gap plus the step onto the target.
  const float blend_s = (frames + 1) / fps;
  const glm::vec3 x0 = p0 - p1, v0 = (p0 - before.RootTranslation(b1 - 1)) * fps;
  const float x0_len = glm::length(x0);
  for (int k = 0; k < frames; ++k) {
    const float u = static_cast<float>(k + 1) / (frames + 1), t = (k + 1) / fps;
    glm::quat* rot = d.local_rotations.data() + static_cast<size_t>(k) * n;
    switch (method) {
      case TransitionMethod::kInterpolation:
        d.root_translation_m[k] = glm::mix(p0, p1, u);
        for (int j = 0; j < n; ++j) rot[j] = Slerp(before.Rotation(b1, j), after.Rotation(0, j), u);
        break;
      case TransitionMethod::kInertialization: {
        // Along the offset's direction (Bollo): the velocity's other
        // components are dropped.
        glm::vec3 off(0.0f);
        if (x0_len > 1e-6f) {
          const glm::vec3 dir = x0 / x0_len;
          off = dir * InertializeOffset(x0_len, glm::dot(v0, dir), blend_s, t);
        }
        d.root_translation_m[k] = p1 + off;
        for (int j = 0; j < n; ++j)
          rot[j] = InertializeRotation(before.Rotation(b1, j), before.Rotation(b1 - 1, j), after.Rotation(0, j), fps, blend_s, t);
        break;
      }
      case TransitionMethod::kHardCut:
        d.root_translation_m[k] = p1;
        for (int j = 0; j < n; ++j) rot[j] = after.Rotation(0, j);
        break;
      case TransitionMethod::kHold:
        d.root_translation_m[k] = p0;
        for (int j = 0; j < n; ++j) rot[j] = before.Rotation(b1, j);
        break;
    }
  }
  return Clip::Create(std::move(d), std::string(TransitionMethodName(method)) + " transition");
}

Clip ConcatClips(const std::vector<const Clip*>& parts, const std::string& name) {
  if (parts.empty()) throw Error(name + ": nothing to concatenate");
  ClipData d;
  d.fps = parts[0]->Fps();
  d.skeleton = parts[0]->GetSkeleton();
  for (const Clip* c : parts) {
    if (c->JointCount() != parts[0]->JointCount()) throw Error(name + ": parts are on different skeletons");
    if (std::fabs(c->Fps() - d.fps) > 1e-3f) throw Error(name + ": parts have different frame rates");
    const ClipData& cd = c->Data();
    d.root_translation_m.insert(d.root_translation_m.end(), cd.root_translation_m.begin(), cd.root_translation_m.end());
    d.local_rotations.insert(d.local_rotations.end(), cd.local_rotations.begin(), cd.local_rotations.end());
  }
  return Clip::Create(std::move(d), name);
}

}  // namespace ainb::motion

#include "motion/builtin_clip.h"

#include <algorithm>
#include <cmath>

#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {
constexpr float kPi = 3.14159265358979323846f;
constexpr float kDeg = kPi / 180.0f;
glm::quat Rx(float deg) { return glm::angleAxis(deg * kDeg, glm::vec3(1, 0, 0)); }
glm::quat Ry(float deg) { return glm::angleAxis(deg * kDeg, glm::vec3(0, 1, 0)); }
glm::quat Rz(float deg) { return glm::angleAxis(deg * kDeg, glm::vec3(0, 0, 1)); }
float SmoothStep(float a, float b, float x) {
  const float t = std::clamp((x - a) / (b - a), 0.0f, 1.0f);
  return t * t * (3.0f - 2.0f * t);
}
}  // namespace

Clip MakeBuiltinWalk(const BuiltinWalkParams& p) {
  const Skeleton& skel = CanonicalSkeleton();
  const int frames = static_cast<int>(std::round(p.duration_s * p.fps)) + 1;
  const int n = kCanonicalJointCount;
  ClipData d;
  d.fps = p.fps;
  d.skeleton = skel;
  d.root_translation_m.assign(frames, glm::vec3(0.0f));
  d.local_rotations.assign(static_cast<size_t>(frames) * n, glm::quat(1, 0, 0, 0));

  // A leg is in stance while its hip extends (sin(phase) > 0 for the left).
  std::vector<uint8_t> left_stance(frames);
  for (int f = 0; f < frames; ++f) {
    const float t = f / p.fps;
    const float phase = 2.0f * kPi * t / p.cycle_s;
    left_stance[f] = std::sin(phase) > 0.0f;
    const float heading = p.turn_deg * SmoothStep(p.turn_start_s, p.turn_end_s, t);
    glm::quat* q = &d.local_rotations[static_cast<size_t>(f) * n];
    // Legs: hip flexion (negative X rotation swings the leg forward), knee
    // flexion in swing, ankle keeps the foot level with the ground.
    for (int side = 0; side < 2; ++side) {
      const float ph = phase + side * kPi;
      const float hip = -22.0f * std::cos(ph);                        // + = leg back
      const float swing = std::max(0.0f, std::sin(ph - kPi));         // > 0 while swinging forward
      // The knee bends early in swing so the toes clear the floor at once;
      // the foot pitches toes-up (negative X) while it swings.
      const float knee = 4.0f + 60.0f * std::pow(swing, 0.7f) + 6.0f * std::max(0.0f, std::sin(ph));
      const float ankle = -(hip + knee) - 14.0f * std::pow(swing, 0.7f);
      q[side == 0 ? kLeftHip : kRightHip] = Rx(hip);
      q[side == 0 ? kLeftKnee : kRightKnee] = Rx(knee);
      q[side == 0 ? kLeftAnkle : kRightAnkle] = Rx(ankle);
    }
    // Pelvis: heading, a little yaw and roll with the steps; spine counters.
    const float yaw_osc = 5.0f * std::sin(phase);
    q[kPelvis] = Ry(heading) * Ry(yaw_osc) * Rz(2.0f * std::sin(2.0f * phase));
    q[kSpine1] = Ry(-0.4f * yaw_osc) * Rx(3.0f);
    q[kSpine2] = Ry(-0.3f * yaw_osc);
    q[kSpine3] = Ry(-0.3f * yaw_osc) * Rx(-2.0f);
    q[kNeck] = Rx(-4.0f);
    q[kHead] = Rx(6.0f) * Ry(0.3f * yaw_osc);
    // Arms hang (rotate down about Z) and swing opposite to the same-side leg.
    const float arm_swing = 18.0f * std::cos(phase);  // left arm back when left leg forward
    q[kLeftShoulder] = Rx(arm_swing) * Rz(-72.0f);
    q[kRightShoulder] = Rx(-arm_swing) * Rz(72.0f);
    q[kLeftElbow] = Ry(-(18.0f + 8.0f * std::max(0.0f, -std::cos(phase))));
    q[kRightElbow] = Ry(18.0f + 8.0f * std::max(0.0f, std::cos(phase)));
    q[kLeftCollar] = Rz(-3.0f);
    q[kRightCollar] = Rz(3.0f);
  }

  // Root translation: keep the stance ankle planted. Poses are first
  // evaluated with the root at the origin.
  std::vector<glm::vec3> pos(n);
  std::vector<glm::vec3> left(frames), right(frames);
  for (int f = 0; f < frames; ++f) {
    ForwardKinematicsJob job;
    job.skeleton = &skel;
    job.root_translation_m = glm::vec3(0.0f);
    job.local_rotations = Span<const glm::quat>(&d.local_rotations[static_cast<size_t>(f) * n], n);
    job.global_positions_m = pos;
    job.Run();
    left[f] = pos[kLeftAnkle];
    right[f] = pos[kRightAnkle];
  }
  const float planted_ankle_height_m = 0.10f;
  glm::vec3 root(0.0f);
  for (int f = 0; f < frames; ++f) {
    if (f > 0) {
      const glm::vec3 delta = left_stance[f] ? left[f] - left[f - 1] : right[f] - right[f - 1];
      root.x -= delta.x;
      root.z -= delta.z;
    }
    root.y = planted_ankle_height_m - std::min(left[f].y, right[f].y);
    d.root_translation_m[f] = root;
  }
  return Clip::Create(std::move(d), "built-in walk");
}

}  // namespace ainb::motion

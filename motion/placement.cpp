#include "motion/placement.h"

#include <algorithm>
#include <cmath>

#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {

namespace {
constexpr float kDegToRad = 3.14159265f / 180.0f;
}

float GaitSpeedMS(Gait g) {
  switch (g) {
    case Gait::kWalk: return 1.2f;
    case Gait::kJog: return 2.4f;
    case Gait::kRun: return 3.6f;
    default: return 0.6f;
  }
}

float HistoryEndSpeedMS(const Clip& history, int last, int first) {
  return MeanRootSpeedMS(history, std::max(last - kPlacementSpeedPairs, first), last);
}

PlacementSpeeds TransitionEndSpeeds(const Clip& history, int last, const Clip& target) {
  return {HistoryEndSpeedMS(history, last), MeanRootSpeedMS(target, 0, std::min(kPlacementSpeedPairs, target.FrameCount() - 1))};
}

float DefaultPlacementDistanceM(Gait gait, int transition_frames, float turn_deg, PlacementSpeeds ends, float fps) {
  const float v_gait = GaitSpeedMS(gait);
  const float v_from = std::isnan(ends.history_m_s) ? v_gait : ends.history_m_s;
  const float v_to = std::isnan(ends.target_m_s) ? v_gait : ends.target_m_s;
  // The speed ramp's mean, never below the still-to-still floor (a third of the gait's).
  const float mean = std::max(0.5f * (v_from + v_to), v_gait / 3.0f);
  const float path = mean * static_cast<float>(transition_frames + 1) / fps;
  const float half = 0.5f * std::fabs(turn_deg) * kDegToRad;
  return half < 1e-4f ? path : path * std::sin(half) / half;
}

PlacedStart PlacementStart(const glm::vec3& root, float yaw, const TargetPlacement& p) {
  const float turn = p.turn_deg * kDegToRad;
  const float dir = yaw + 0.5f * turn;
  return {glm::vec3(root.x + p.distance_m * std::sin(dir), 0.0f, root.z + p.distance_m * std::cos(dir)), yaw + turn};
}

TargetPlacement PlacementThrough(const glm::vec3& root, float yaw, const glm::vec3& ground_point) {
  const float dx = ground_point.x - root.x, dz = ground_point.z - root.z;
  const float dir = std::atan2(dx, dz);
  TargetPlacement p;
  p.turn_deg = std::clamp(2.0f * WrapAngle(dir - yaw) / kDegToRad, -180.0f, 180.0f);
  p.distance_m = std::sqrt(dx * dx + dz * dz);
  return p;
}

PlacedStart PlacementStartAfter(const Clip& history, int last, const TargetPlacement& p) {
  return PlacementStart(history.RootTranslation(last), RootHeadingRad(history, last), p);
}

Clip PlaceTarget(const Clip& target, const PlacedStart& start) {
  return TransformClip(Canonicalize(target, 0), start.heading_rad, start.position);
}

}  // namespace ainb::motion

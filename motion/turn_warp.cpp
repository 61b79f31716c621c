#include "motion/turn_warp.h"

#include <cmath>
#include <string>

#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

constexpr float kPi = 3.14159265358979f;

// The frame's share of the turn and the point it turns about (world, the
// input clip), from the contact flags of frame f.
struct Pivot {
  float share = 0.0f;
  glm::vec3 point{0.0f};
};

Pivot PivotAt(const std::vector<glm::vec3>& positions, const std::vector<uint8_t>& contact, const Clip& clip, int f) {
  const int joints = clip.JointCount();
  auto down = [&](int slot) { return contact[static_cast<size_t>(f) * kFootSlotCount + slot] != 0; };
  auto at = [&](int slot) { return positions[static_cast<size_t>(f) * joints + FootSlotJoint(slot)]; };
  const bool left = down(kLeftAnkleSlot) || down(kLeftToeSlot), right = down(kRightAnkleSlot) || down(kRightToeSlot);
  if (left && right) return {};
  if (!left && !right) return {1.0f, clip.RootTranslation(f)};
  const int ankle = left ? kLeftAnkleSlot : kRightAnkleSlot, toe = left ? kLeftToeSlot : kRightToeSlot;
  if (down(ankle) && down(toe)) return {kTurnWarpFlatFootShare, 0.5f * (at(ankle) + at(toe))};
  return {1.0f, at(down(ankle) ? ankle : toe)};
}

}  // namespace

TurnWarpResult WarpTurn(const Clip& clip, int first, int count, float turn_rad, const ContactParams& params) {
  const int frames = clip.FrameCount();
  if (!IsCanonicalTopology(clip.GetSkeleton())) throw Error("turn warp: the clip is not on the canonical skeleton");
  if (first < 0 || count < 1 || first + count > frames)
    throw Error("turn warp: frames [" + std::to_string(first) + ", " + std::to_string(first + count) + ") outside a clip of " +
                std::to_string(frames) + " frames");
  if (!std::isfinite(turn_rad) || std::fabs(turn_rad) > kPi + 1e-4f)
    throw Error("turn warp: turn " + std::to_string(turn_rad) + " rad is not within [-pi, pi]");
  const std::vector<glm::vec3> positions = GlobalPositions(clip);
  const ContactAnalysis contacts = AnalyzeContacts(positions, frames, clip.Fps(), params);
  std::vector<Pivot> pivots(count);
  float total_share = 0.0f;
  for (int k = 0; k < count; ++k) {
    pivots[k] = PivotAt(positions, contacts.contact, clip, first + k);
    pivots[k].share *= std::sin(kPi * (k + 0.5f) / count);
    total_share += pivots[k].share;
  }
  TurnWarpResult r{false, clip, std::vector<float>(frames, 0.0f)};
  if (!(total_share > 0.0f)) return r;
  // Frame f is placed by the yaw `heading` about the origin, then `offset`.
  float heading = 0.0f;
  glm::vec3 offset(0.0f);
  ClipData d = clip.Data();
  const int joints = clip.JointCount();
  for (int f = first; f < frames; ++f) {
    if (f < first + count) {
      const Pivot& p = pivots[f - first];
      const float delta = turn_rad * p.share / total_share;
      // Where the previous frame's placement puts this frame's pivot stays put.
      const glm::vec3 centre = QuatFromYaw(heading) * p.point + offset;
      offset = QuatFromYaw(delta) * (offset - centre) + centre;
      heading += delta;
    }
    const glm::quat yaw = QuatFromYaw(heading);
    d.root_translation_m[f] = yaw * clip.RootTranslation(f) + offset;
    glm::quat& q = d.local_rotations[static_cast<size_t>(f) * joints];
    q = glm::normalize(yaw * q);
    r.added_heading_rad[f] = heading;
  }
  r.warped = true;
  r.clip = Clip::Create(std::move(d), "turn warp");
  return r;
}

}  // namespace ainb::motion

#include "motion/clip.h"

#include <cmath>

#include "motion/error.h"

namespace ainb::motion {
namespace {
bool Finite(const glm::vec3& v) { return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z); }
}  // namespace

std::string Clip::Validate(const ClipData& d) {
  if (!(d.fps > 0.0f) || !std::isfinite(d.fps)) return "fps must be a positive number (got " + std::to_string(d.fps) + ")";
  if (std::string why = d.skeleton.Validate(); !why.empty()) return why;
  const size_t frames = d.root_translation_m.size();
  if (frames == 0) return "clip has no frames";
  const size_t joints = d.skeleton.names.size();
  if (d.local_rotations.size() != frames * joints)
    return "rotation count " + std::to_string(d.local_rotations.size()) + " does not match " +
           std::to_string(frames) + " frames x " + std::to_string(joints) + " joints";
  for (size_t f = 0; f < frames; ++f)
    if (!Finite(d.root_translation_m[f])) return "root translation of frame " + std::to_string(f) + " is not finite";
  for (size_t i = 0; i < d.local_rotations.size(); ++i) {
    const glm::quat& q = d.local_rotations[i];
    const float n = std::sqrt(q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z);
    if (!std::isfinite(n) || std::fabs(n - 1.0f) > kUnitTolerance)
      return "rotation of joint '" + d.skeleton.names[i % joints] + "' in frame " + std::to_string(i / joints) +
             (std::isfinite(n) ? " is not a unit quaternion (norm " + std::to_string(n) + ")" : " is not finite");
  }
  return {};
}

Clip Clip::Create(ClipData data, const std::string& source) {
  if (std::string why = Validate(data); !why.empty()) throw Error((source.empty() ? "clip" : source) + ": " + why);
  // Unit quaternions (within float rounding) are kept bit for bit, so that
  // re-creating a clip from its own data changes nothing.
  for (glm::quat& q : data.local_rotations)
    if (std::fabs(glm::dot(q, q) - 1.0f) > 4e-7f) q = glm::normalize(q);
  return Clip(std::move(data));
}

Clip Clip::WithSkeleton(const Skeleton& skeleton) const {
  ClipData d = data_;
  d.skeleton = skeleton;
  return Create(std::move(d), "clip on another skeleton");
}

Clip Clip::Slice(int first, int count) const {
  if (first < 0 || count <= 0 || first + count > FrameCount())
    throw Error("clip: slice [" + std::to_string(first) + ", " + std::to_string(first + count) +
                ") is outside 0.." + std::to_string(FrameCount()));
  ClipData d;
  d.fps = data_.fps;
  d.skeleton = data_.skeleton;
  d.root_translation_m.assign(data_.root_translation_m.begin() + first, data_.root_translation_m.begin() + first + count);
  const size_t j = JointCount();
  d.local_rotations.assign(data_.local_rotations.begin() + first * j, data_.local_rotations.begin() + (first + count) * j);
  return Clip(std::move(d));
}

}  // namespace ainb::motion

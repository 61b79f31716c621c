#include "motion/contact_heights.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "motion/error.h"
#include "motion/kinematics.h"

namespace ainb::motion {
namespace {

float LowQuartile(std::vector<float> v) {
  const size_t k = v.size() / 4;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

}  // namespace

PlantedHeights EstimatePlantedHeights(Span<const glm::vec3> p, int frames) {
  PlantedHeights h;
  if (frames < 1 || p.size() < static_cast<size_t>(frames) * kCanonicalJointCount) return h;
  std::vector<float> toe(static_cast<size_t>(frames)), ankle(static_cast<size_t>(frames));
  for (int f = 0; f < frames; ++f) {
    const glm::vec3* q = &p[static_cast<size_t>(f) * kCanonicalJointCount];
    toe[f] = std::min(q[kLeftFoot].y, q[kRightFoot].y);
    ankle[f] = std::min(q[kLeftAnkle].y, q[kRightAnkle].y);
  }
  h.toe_m = LowQuartile(std::move(toe));
  h.ankle_m = LowQuartile(std::move(ankle));
  return h;
}

ContactParams ContactParamsFor(const PlantedHeights& planted, const ContactParams& base) {
  const float dt = planted.toe_m - kReferencePlantedToeM, da = planted.ankle_m - kReferencePlantedAnkleM;
  if (!std::isfinite(dt) || !std::isfinite(da) ||
      (std::fabs(dt) <= kPlantedHeightToleranceM && std::fabs(da) <= kPlantedHeightToleranceM))
    return base;
  ContactParams c = base;
  c.toe_height_threshold_m = std::max(base.toe_height_threshold_m + dt, 0.01f);
  c.ankle_height_threshold_m = std::max(base.ankle_height_threshold_m + da, 0.01f);
  c.skate_height_threshold_m = std::max(base.skate_height_threshold_m + dt, 0.01f);
  return c;
}

ContactParams ContactParamsForClip(const Clip& clip, const ContactParams& base) {
  if (!IsCanonicalTopology(clip.GetSkeleton()))
    throw Error("contacts: the clip is not on the canonical 24-joint skeleton (retarget it first)");
  const std::vector<glm::vec3> pos = GlobalPositions(clip);
  return ContactParamsFor(EstimatePlantedHeights(Span<const glm::vec3>(pos), clip.FrameCount()), base);
}

}  // namespace ainb::motion

#include "motion/contacts.h"

#include <cmath>

#include "motion/error.h"
#include "motion/kinematics.h"

namespace ainb::motion {
namespace {
float HorizontalDistance(const glm::vec3& a, const glm::vec3& b) {
  const float dx = a.x - b.x, dz = a.z - b.z;
  return std::sqrt(dx * dx + dz * dz);
}
bool IsToe(int slot) { return slot == kLeftToeSlot || slot == kRightToeSlot; }
}  // namespace

int FootSlotJoint(int slot) {
  static const int joints[kFootSlotCount] = {kLeftAnkle, kLeftFoot, kRightAnkle, kRightFoot};
  return joints[slot];
}

bool FootContactJob::Validate() const {
  const size_t frames = static_cast<size_t>(frame_count);
  return fps > 0.0f && frame_count >= 1 && global_positions_m.size() == frames * kCanonicalJointCount &&
         contact.size() == frames * kFootSlotCount && slide_m.size() == frames * kFootSlotCount;
}

bool FootContactJob::Run() const {
  if (!Validate()) return false;
  const auto pos = [&](int f, int slot) -> const glm::vec3& {
    return global_positions_m[static_cast<size_t>(f) * kCanonicalJointCount + FootSlotJoint(slot)];
  };
  for (int f = 0; f < frame_count; ++f) {
    for (int s = 0; s < kFootSlotCount; ++s) {
      const int a = std::max(f - 1, 0), b = std::min(f + 1, frame_count - 1);
      const float speed = b > a ? HorizontalDistance(pos(b, s), pos(a, s)) * fps / (b - a) : 0.0f;
      const float height = pos(f, s).y - params.floor_height_m;
      const float limit = IsToe(s) ? params.toe_height_threshold_m : params.ankle_height_threshold_m;
      contact[static_cast<size_t>(f) * kFootSlotCount + s] =
          (height < limit && speed < params.contact_speed_threshold_m_s) ? 1 : 0;
    }
  }
  for (int s = 0; s < kFootSlotCount; ++s) slide_m[s] = 0.0f;
  for (int f = 1; f < frame_count; ++f) {
    for (int s = 0; s < kFootSlotCount; ++s) {
      const size_t i = static_cast<size_t>(f) * kFootSlotCount + s;
      slide_m[i] = (contact[i] && contact[i - kFootSlotCount]) ? HorizontalDistance(pos(f, s), pos(f - 1, s)) : 0.0f;
    }
  }
  return true;
}

ContactAnalysis AnalyzeContacts(Span<const glm::vec3> positions, int frame_count, float fps,
                                const ContactParams& params) {
  ContactAnalysis out;
  out.contact.resize(static_cast<size_t>(frame_count) * kFootSlotCount);
  out.slide_m.resize(out.contact.size());
  FootContactJob job;
  job.params = params;
  job.fps = fps;
  job.frame_count = frame_count;
  job.global_positions_m = positions;
  job.contact = out.contact;
  job.slide_m = out.slide_m;
  if (!job.Run()) throw Error("contacts: inconsistent input (need frames x 24 canonical joint positions)");

  double slide_total = 0.0;
  int pairs_in_contact = 0, skating_pairs = 0;
  SlidingStats& st = out.stats;
  for (int f = 0; f < frame_count; ++f) {
    const uint8_t* c = &out.contact[static_cast<size_t>(f) * kFootSlotCount];
    st.contact_frames_left += (c[kLeftAnkleSlot] || c[kLeftToeSlot]) ? 1 : 0;
    st.contact_frames_right += (c[kRightAnkleSlot] || c[kRightToeSlot]) ? 1 : 0;
    if (f == 0) continue;
    for (int s = 0; s < kFootSlotCount; ++s) {
      const size_t i = static_cast<size_t>(f) * kFootSlotCount + s;
      if (out.contact[i] && out.contact[i - kFootSlotCount]) {
        ++pairs_in_contact;
        slide_total += out.slide_m[i];
      }
    }
    bool skate = false;
    for (int s : {kLeftToeSlot, kRightToeSlot}) {
      const glm::vec3& p0 = positions[static_cast<size_t>(f - 1) * kCanonicalJointCount + FootSlotJoint(s)];
      const glm::vec3& p1 = positions[static_cast<size_t>(f) * kCanonicalJointCount + FootSlotJoint(s)];
      const float h = params.skate_height_threshold_m + params.floor_height_m;
      if (p0.y < h && p1.y < h && HorizontalDistance(p0, p1) * fps > params.skate_speed_threshold_m_s) skate = true;
    }
    skating_pairs += skate ? 1 : 0;
  }
  st.mean_sliding_cm_s = pairs_in_contact ? static_cast<float>(slide_total / pairs_in_contact * fps * 100.0) : 0.0f;
  st.skating_ratio = frame_count > 1 ? static_cast<float>(skating_pairs) / (frame_count - 1) : 0.0f;
  return out;
}

ContactAnalysis AnalyzeContacts(const Clip& clip, const ContactParams& params) {
  if (!IsCanonicalTopology(clip.GetSkeleton()))
    throw Error("contacts: the clip is not on the canonical 24-joint skeleton (retarget it first)");
  const std::vector<glm::vec3> pos = GlobalPositions(clip);
  return AnalyzeContacts(Span<const glm::vec3>(pos), clip.FrameCount(), clip.Fps(), params);
}

}  // namespace ainb::motion

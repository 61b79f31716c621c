#include "motion/contacts.h"

#include <algorithm>
#include <cmath>
#include <string>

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

float FootSpeedMS(Span<const glm::vec3> positions, int frame_count, float fps, int frame, int slot) {
  const int a = std::max(frame - 1, 0), b = std::min(frame + 1, frame_count - 1);
  if (b <= a) return 0.0f;
  const int j = FootSlotJoint(slot);
  return HorizontalDistance(positions[static_cast<size_t>(b) * kCanonicalJointCount + j],
                            positions[static_cast<size_t>(a) * kCanonicalJointCount + j]) *
         fps / static_cast<float>(b - a);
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
      const float speed = FootSpeedMS(global_positions_m, frame_count, fps, f, s);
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
  out.skating.assign(static_cast<size_t>(std::max(frame_count, 0)), 0);
  FootContactJob job;
  job.params = params;
  job.fps = fps;
  job.frame_count = frame_count;
  job.global_positions_m = positions;
  job.contact = out.contact;
  job.slide_m = out.slide_m;
  if (!job.Run()) throw Error("contacts: inconsistent input (need frames x 24 canonical joint positions)");

  // GMD: per toe, the speed of each pair and its centred running mean.
  const int pairs = frame_count - 1, half = std::max(params.skate_average_pairs, 1) / 2;
  const float h = params.skate_height_threshold_m + params.floor_height_m;
  std::vector<float> speed(static_cast<size_t>(std::max(pairs, 0)));
  for (int s : {kLeftToeSlot, kRightToeSlot}) {
    auto at = [&](int f) -> const glm::vec3& { return positions[static_cast<size_t>(f) * kCanonicalJointCount + FootSlotJoint(s)]; };
    for (int p = 0; p < pairs; ++p) speed[p] = HorizontalDistance(at(p + 1), at(p)) * fps;
    for (int p = 0; p < pairs; ++p) {
      double sum = 0.0;
      for (int q = p - half; q <= p + half; ++q)
        if (q >= 0 && q < pairs) sum += speed[q];
      const double mean = sum / std::max(params.skate_average_pairs, 1);
      if (at(p).y < h && at(p + 1).y < h && speed[p] > params.skate_speed_threshold_m_s &&
          mean > params.skate_speed_threshold_m_s)
        out.skating[p + 1] = 1;
    }
  }
  if (frame_count > 1) out.stats = SlidingOverPairs(out, positions, frame_count, fps, 1, frame_count - 1, false, params);
  for (int f = 0; f < frame_count; ++f) {
    const uint8_t* c = &out.contact[static_cast<size_t>(f) * kFootSlotCount];
    out.stats.contact_frames_left += (c[kLeftAnkleSlot] || c[kLeftToeSlot]) ? 1 : 0;
    out.stats.contact_frames_right += (c[kRightAnkleSlot] || c[kRightToeSlot]) ? 1 : 0;
  }
  return out;
}

SlidingStats SlidingOverPairs(const ContactAnalysis& a, Span<const glm::vec3> positions, int frame_count, float fps,
                              int first, int last, bool seams, const ContactParams& params) {
  if (first < 1 || last < first || last >= frame_count || a.skating.size() != static_cast<size_t>(frame_count) ||
      positions.size() != static_cast<size_t>(frame_count) * kCanonicalJointCount)
    throw Error("contacts: pair range [" + std::to_string(first) + ", " + std::to_string(last) + "] outside the clip's " +
                std::to_string(frame_count) + " frames");
  SlidingStats st;
  double slide_total = 0.0;
  int pairs_in_contact = 0, skating_pairs = 0;
  for (int f = first; f <= last; ++f) {
    const bool seam = seams && (f == first || f == last);
    for (int s = 0; s < kFootSlotCount; ++s) {
      const glm::vec3& p0 = positions[static_cast<size_t>(f - 1) * kCanonicalJointCount + FootSlotJoint(s)];
      const glm::vec3& p1 = positions[static_cast<size_t>(f) * kCanonicalJointCount + FootSlotJoint(s)];
      const size_t i = static_cast<size_t>(f) * kFootSlotCount + s;
      const float limit = (IsToe(s) ? params.toe_height_threshold_m : params.ankle_height_threshold_m) + params.floor_height_m;
      const bool in_contact = seam ? (p0.y < limit && p1.y < limit) : (a.contact[i] && a.contact[i - kFootSlotCount]);
      if (!in_contact) continue;
      ++pairs_in_contact;
      slide_total += HorizontalDistance(p1, p0);
    }
    skating_pairs += a.skating[f] ? 1 : 0;
  }
  st.mean_sliding_cm_s = pairs_in_contact ? static_cast<float>(slide_total / pairs_in_contact * fps * 100.0) : 0.0f;
  st.skating_ratio = static_cast<float>(skating_pairs) / (last - first + 1);
  st.contact_ratio = static_cast<float>(pairs_in_contact) / (kFootSlotCount * (last - first + 1));
  return st;
}

SeamJump MeasureSeam(Span<const glm::vec3> positions, int frame_count, float fps, int k) {
  if (k < 2 || k + 1 >= frame_count || positions.size() != static_cast<size_t>(frame_count) * kCanonicalJointCount)
    throw Error("seam: a join at frame " + std::to_string(k) + " needs two frames before and after it (clip of " +
                std::to_string(frame_count) + ")");
  SeamJump j;
  const int joints[] = {kPelvis, FootSlotJoint(0), FootSlotJoint(1), FootSlotJoint(2), FootSlotJoint(3)};
  for (int joint : joints) {
    auto p = [&](int f) { return glm::dvec3(positions[static_cast<size_t>(f) * kCanonicalJointCount + joint]); };
    const glm::dvec3 before = p(k - 1) - p(k - 2);
    j.pos_cm += glm::length(p(k) - (p(k - 1) + before)) * 100.0;
    j.vel_cm_s += glm::length((p(k + 1) - p(k)) - before) * fps * 100.0;
  }
  j.pos_cm /= 5.0;
  j.vel_cm_s /= 5.0;
  return j;
}

ContactAnalysis AnalyzeContacts(const Clip& clip, const ContactParams& params) {
  if (!IsCanonicalTopology(clip.GetSkeleton()))
    throw Error("contacts: the clip is not on the canonical 24-joint skeleton (retarget it first)");
  const std::vector<glm::vec3> pos = GlobalPositions(clip);
  return AnalyzeContacts(Span<const glm::vec3>(pos), clip.FrameCount(), clip.Fps(), params);
}

}  // namespace ainb::motion

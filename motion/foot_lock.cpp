#include "motion/foot_lock.h"

#include <algorithm>
#include <cmath>

#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

struct Leg {
  int hip, knee, ankle, toe;
  int ankle_slot, toe_slot;
};
constexpr Leg kLegs[2] = {{kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot, kLeftAnkleSlot, kLeftToeSlot},
                          {kRightHip, kRightKnee, kRightAnkle, kRightFoot, kRightAnkleSlot, kRightToeSlot}};

// A lock of one joint: where it is held, and how strongly (1 in contact,
// easing to 0 after it).
struct Lock {
  bool active = false;  // in a contact run or easing out of one
  glm::vec3 at{0.0f};   // where the run began
  int since_end = -1;   // frames since the run ended (-1: in the run)
  int blend = 0;        // frames this lock eases out over (set when its run ends)
  // A run that lasts into the fixed end frames: its target moves evenly from
  // `at` (frame `first`) to where the fixed end holds the joint (`end_at`,
  // frame `end`), so neither context is left with a jump.
  bool to_end = false;
  int first = 0, end = 0;
  glm::vec3 end_at{0.0f};

  glm::vec3 Target(int f) const {
    if (!to_end || end <= first) return at;
    return glm::mix(at, end_at, static_cast<float>(f - first) / static_cast<float>(end - first));
  }
};

// A joint held horizontally at `lock` with weight w; its height stays as
// generated (within the contact band while the rule calls it planted, and
// free to rise at lift-off, so the hold does not fight the leg's reach).
glm::vec3 Held(const glm::vec3& generated, const glm::vec3& lock, float w) {
  return glm::vec3(generated.x + (lock.x - generated.x) * w, generated.y, generated.z + (lock.z - generated.z) * w);
}

float EaseOut(int since_end, int blend) {
  if (since_end < 0) return 1.0f;
  if (since_end >= blend) return 0.0f;
  const float t = static_cast<float>(since_end + 1) / static_cast<float>(blend + 1);
  return 1.0f - t * t * (3.0f - 2.0f * t);
}

void Forward(const Skeleton& s, const glm::vec3& root, const glm::quat* local, glm::vec3* pos, glm::quat* rot) {
  for (int j = 0; j < s.JointCount(); ++j) {
    const int p = s.parents[j];
    if (p < 0) {
      rot[j] = local[j];
      pos[j] = root;
    } else {
      rot[j] = rot[p] * local[j];
      pos[j] = pos[p] + rot[p] * s.rest_offsets_m[j];
    }
  }
}

}  // namespace

bool FootLockJob::Validate() const {
  if (!skeleton || !IsCanonicalTopology(*skeleton) || frame_count < 1 || params.blend_frames < 0 || !(fps > 0.0f) ||
      !(params.max_catch_up_m_s > 0.0f) ||
      !(params.max_reach_fraction > 0.0f && params.max_reach_fraction <= 1.0f))
    return false;
  const size_t f = static_cast<size_t>(frame_count), n = kCanonicalJointCount;
  return first_editable >= 0 && (end_editable < 0 || (end_editable >= first_editable && end_editable <= frame_count)) &&
         root_translation_m.size() == f && local_rotations.size() == f * n &&
         contact.size() == f * kFootSlotCount && out_local_rotations.size() == f * n && unreachable.size() == f * 2 &&
         scratch_positions.size() >= 2 * n && scratch_rotations.size() >= 2 * n &&
         out_local_rotations.data() != local_rotations.data();
}

bool FootLockJob::Run() const {
  if (!Validate()) return false;
  const Skeleton& s = *skeleton;
  const int n = kCanonicalJointCount;
  glm::vec3* in_pos = scratch_positions.data();
  glm::quat* in_rot = scratch_rotations.data();
  Lock ankle_lock[2], toe_lock[2];
  const int blend = params.blend_frames;
  const int end_fixed = end_editable < 0 ? frame_count : std::min(end_editable, frame_count);
  // The first fixed end frame's pose, for runs that last into it.
  glm::vec3* end_pos = scratch_positions.data() + n;
  if (end_fixed < frame_count)
    Forward(s, root_translation_m[end_fixed], local_rotations.data() + static_cast<size_t>(end_fixed) * n, end_pos,
            scratch_rotations.data() + n);
  auto step = [&](Lock& l, int slot, int joint, const glm::vec3& here, int f) {
    const bool in_contact = contact[static_cast<size_t>(f) * kFootSlotCount + slot] != 0;
    if (in_contact) {
      if (!l.active || l.since_end >= 0) {
        // A new run starts where the foot is: generated, or where the lock
        // easing out of the previous run still holds it.
        l.at = l.active ? Held(here, l.Target(f), EaseOut(l.since_end + 1, l.blend)) : here;
        l.first = f;
        int last = f;
        while (last + 1 < frame_count && contact[static_cast<size_t>(last + 1) * kFootSlotCount + slot]) ++last;
        l.to_end = end_fixed < frame_count && last >= end_fixed && f < end_fixed;
        l.end = end_fixed;
        l.end_at = end_pos[joint];
      }
      l.active = true;
      l.since_end = -1;
    } else if (l.active) {
      if (++l.since_end == 0) {
        // The run just ended: ease out over enough frames that the foot's
        // catch-up (smoothstep: peak 1.5x its mean speed) stays within
        // max_catch_up_m_s.
        const glm::vec3 off = l.Target(f) - here;
        const float dist = std::sqrt(off.x * off.x + off.z * off.z), per_frame = params.max_catch_up_m_s / fps;
        l.blend = std::max(blend, static_cast<int>(std::ceil(1.5f * dist / per_frame)) - 1);
      }
      if (l.since_end >= l.blend) l.active = false;
    }
  };
  for (int f = 0; f < frame_count; ++f) {
    const glm::quat* in_local = local_rotations.data() + static_cast<size_t>(f) * n;
    glm::quat* out_local = out_local_rotations.data() + static_cast<size_t>(f) * n;
    std::copy(in_local, in_local + n, out_local);
    Forward(s, root_translation_m[f], in_local, in_pos, in_rot);
    for (int leg = 0; leg < 2; ++leg) {
      const Leg& L = kLegs[leg];
      step(ankle_lock[leg], L.ankle_slot, L.ankle, in_pos[L.ankle], f);
      step(toe_lock[leg], L.toe_slot, L.toe, in_pos[L.toe], f);
      unreachable[static_cast<size_t>(f) * 2 + leg] = 0;
    }
    if (f < first_editable || f >= end_fixed) continue;  // fixed context: copied, locks only tracked
    for (int leg = 0; leg < 2; ++leg) {
      const Leg& L = kLegs[leg];
      Lock& al = ankle_lock[leg];
      Lock& tl = toe_lock[leg];
      const float wa = al.active ? EaseOut(al.since_end, al.blend) : 0.0f;
      const float wt = tl.active ? EaseOut(tl.since_end, tl.blend) : 0.0f;
      if (wa <= 0.0f && wt <= 0.0f) continue;
      const bool toe_in = tl.active && tl.since_end < 0, ankle_in = al.active && al.since_end < 0;
      // The foot keeps its generated orientation. A planted toe comes first:
      // the ankle sits where that orientation puts it around the held toe
      // (flat foot and heel-off alike, so a lifting heel is followed, not
      // pinned). A planted ankle whose toe is up (heel strike, or the heel
      // still down after the toe lifted) is held itself. Locks that are only
      // easing out come last, the toe's before the ankle's.
      const glm::vec3 toe_offset = s.rest_offsets_m[L.toe];
      const glm::quat foot = in_rot[L.ankle];
      const glm::vec3 ankle_held = Held(in_pos[L.ankle], al.Target(f), wa);
      // A toe run that begins while the ankle is held starts where the held
      // ankle puts the toe, so the hand-over from heel to toe does not jump.
      if (ankle_in && toe_in && tl.first == f) tl.at = ankle_held + foot * toe_offset;
      const glm::vec3 around_toe = Held(in_pos[L.toe], tl.Target(f), wt) - foot * toe_offset;
      const glm::vec3 target = toe_in ? around_toe : ankle_in ? ankle_held : wt > 0.0f ? around_toe : ankle_held;
      // While the toe holds the foot, the ankle's lock follows what is
      // written, so the hand-over back to the heel does not jump either.
      if (toe_in && ankle_in && !al.to_end) {
        al.at = target;
        al.first = f;
      }
      // Two-bone IK hip -> knee -> ankle.
      const glm::vec3 hip = in_pos[L.hip], knee0 = in_pos[L.knee], ankle0 = in_pos[L.ankle];
      const float a = glm::length(s.rest_offsets_m[L.knee]), b = glm::length(s.rest_offsets_m[L.ankle]);
      glm::vec3 axis = target - hip;
      float d = glm::length(axis);
      if (d < 1e-6f) continue;
      axis /= d;
      const float reach = (a + b) * params.max_reach_fraction, shortest = std::fabs(a - b) + 1e-4f;
      if (d > reach) {
        // Reported when the leg misses by more than a millimetre (a straight
        // stance leg on its lock is reached, not "out of reach").
        if (d > a + b + 1e-3f) unreachable[static_cast<size_t>(f) * 2 + leg] = 1;
        d = reach;
      }
      d = std::max(d, shortest);
      // The knee's pole: the input knee's offset across the new hip-target axis.
      glm::vec3 pole = (knee0 - hip) - glm::dot(knee0 - hip, axis) * axis;
      if (glm::dot(pole, pole) < 1e-10f) pole = in_rot[kPelvis] * glm::vec3(0, 0, 1) - glm::dot(in_rot[kPelvis] * glm::vec3(0, 0, 1), axis) * axis;
      if (glm::dot(pole, pole) < 1e-10f) continue;
      pole = glm::normalize(pole);
      const float x = (a * a + d * d - b * b) / (2.0f * d);
      const float h = std::sqrt(std::max(a * a - x * x, 0.0f));
      const glm::vec3 knee = hip + x * axis + h * pole, ankle = hip + d * axis;
      // Global rotations: the thigh turned onto the new knee, the shin onto
      // the new ankle, the foot as decided above.
      const glm::quat thigh_turn = RotationBetween(knee0 - hip, knee - hip);
      const glm::quat thigh = glm::normalize(thigh_turn * in_rot[L.hip]);
      const glm::vec3 shin_now = thigh_turn * (ankle0 - knee0);
      const glm::quat shin = glm::normalize(RotationBetween(shin_now, ankle - knee) * thigh_turn * in_rot[L.knee]);
      const int hip_parent = s.parents[L.hip];
      out_local[L.hip] = glm::normalize(glm::inverse(in_rot[hip_parent]) * thigh);
      out_local[L.knee] = glm::normalize(glm::inverse(thigh) * shin);
      out_local[L.ankle] = glm::normalize(glm::inverse(shin) * foot);  // the foot's global orientation kept
    }
  }
  return true;
}

std::vector<uint8_t> LockContacts(const Clip& clip, const FootLockParams& params) {
  ContactParams rule;
  rule.contact_speed_threshold_m_s = params.contact_speed_m_s;
  return AnalyzeContacts(clip, rule).contact;
}

FootLockResult LockFeet(const Clip& clip, int first_editable, const std::vector<uint8_t>& contact, const FootLockParams& params,
                        int end_editable) {
  if (!IsCanonicalTopology(clip.GetSkeleton()))
    throw Error("foot lock: the clip is not on the canonical 24-joint skeleton (retarget it first)");
  const int frames = clip.FrameCount();
  std::vector<uint8_t> flags = contact.empty() ? LockContacts(clip, params) : contact;
  if (flags.size() != static_cast<size_t>(frames) * kFootSlotCount)
    throw Error("foot lock: contact flags for " + std::to_string(flags.size() / kFootSlotCount) + " frames, clip has " +
                std::to_string(frames));
  ClipData d = clip.Data();
  std::vector<glm::quat> out(d.local_rotations.size());
  std::vector<uint8_t> unreachable(static_cast<size_t>(frames) * 2);
  std::vector<glm::vec3> sp(2 * kCanonicalJointCount);
  std::vector<glm::quat> sr(2 * kCanonicalJointCount);
  FootLockJob job;
  job.params = params;
  job.skeleton = &clip.GetSkeleton();
  job.frame_count = frames;
  job.fps = clip.Fps();
  job.first_editable = std::clamp(first_editable, 0, frames);
  job.end_editable = end_editable < 0 ? -1 : std::clamp(end_editable, job.first_editable, frames);
  job.root_translation_m = d.root_translation_m;
  job.local_rotations = d.local_rotations;
  job.contact = flags;
  job.out_local_rotations = out;
  job.unreachable = unreachable;
  job.scratch_positions = sp;
  job.scratch_rotations = sr;
  if (!job.Run()) throw Error("foot lock: inconsistent input");
  int unreachable_frames = 0;
  for (int f = 0; f < frames; ++f) unreachable_frames += (unreachable[2 * f] || unreachable[2 * f + 1]) ? 1 : 0;
  d.local_rotations = std::move(out);
  return FootLockResult{Clip::Create(std::move(d), "foot-locked clip"), unreachable_frames};
}

}  // namespace ainb::motion

#include "motion/foot_lock.h"

#include <algorithm>
#include <cmath>

#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

constexpr float kPi = 3.14159265358979f;

struct Leg {
  int hip, knee, ankle, toe;
  int ankle_slot, toe_slot;
};
constexpr Leg kLegs[2] = {{kLeftHip, kLeftKnee, kLeftAnkle, kLeftFoot, kLeftAnkleSlot, kLeftToeSlot},
                          {kRightHip, kRightKnee, kRightAnkle, kRightFoot, kRightAnkleSlot, kRightToeSlot}};

float Flat(const glm::vec3& v) { return std::sqrt(v.x * v.x + v.z * v.z); }
bool IsAnkleSlot(int slot) { return slot == kLeftAnkleSlot || slot == kRightAnkleSlot; }

// A joint held horizontally at `lock` with weight w; its height stays as
// generated (within the contact band while the rule calls it planted, and
// free to rise at lift-off, so the hold does not fight the leg's reach).
glm::vec3 Held(const glm::vec3& generated, const glm::vec3& lock, float w) {
  return glm::vec3(generated.x + (lock.x - generated.x) * w, generated.y, generated.z + (lock.z - generated.z) * w);
}

// A lock of one joint: where it is held, and how strongly (1 in contact,
// easing to 0 after it).
struct Lock {
  bool active = false;  // in a contact run or easing out of one
  glm::vec3 at{0.0f};   // where the run began
  int since_end = -1;   // frames since the run ended (-1: in the run)
  int blend = 0;        // frames this lock eases out over (set when its run ends)
  // With FootLockParams::fade_release: the horizontal correction on the
  // run's last frame (held minus generated), which eases out after it on
  // top of the generated motion, so a foot lifting off keeps its generated
  // swing instead of being pulled back towards where it stood.
  glm::vec3 release_offset{0.0f};
  glm::vec3 last_generated{0.0f};  // the joint as generated on the run's latest frame
  glm::quat last_foot{1.0f, 0.0f, 0.0f, 0.0f};  // ... and the foot's orientation then
  // A run that lasts into the fixed end frames: its target moves evenly from
  // `at` (frame `first`) to where the fixed end holds the joint (`end_at`,
  // frame `end`), so neither context is left with a jump.
  bool to_end = false;
  // ... unless `end_at` is too far to slide to: then the target stays `at`
  // and the foot steps to `end_at` before the end (FootLockParams::end_slide_limit_m).
  bool step_to_end = false;
  int first = 0, end = 0;
  glm::vec3 end_at{0.0f};
  // With FootLockParams::heel_pivot (ankle locks): what is held is the floor
  // point below the ankle when the hold began, carried with the foot, so the
  // ankle rolls forward about it as the foot comes down from its heel
  // strike, as a real one does. `pivot` is the ankle's offset up from that
  // point in the foot's frame (0 = the ankle itself is held).
  glm::vec3 pivot{0.0f};

  // The hold moved by the foot's roll about its pivot since the hold began
  // (the foot's global orientation now: `foot`; after the run, as it ended).
  glm::vec3 Rolled(const glm::quat& foot) const {
    const glm::vec3 up = (since_end < 0 ? foot : last_foot) * pivot;
    return glm::vec3(at.x + up.x, at.y, at.z + up.z);
  }
  glm::vec3 Target(int f, const glm::quat& foot) const {
    if (!to_end || step_to_end || end <= first) return Rolled(foot);
    return glm::mix(Rolled(foot), end_at, static_cast<float>(f - first) / static_cast<float>(end - first));
  }
  // Where the joint is written on frame f, generated at `generated` with the
  // foot at global orientation `foot`, with weight w (1 in the run, EaseOut
  // after it): held horizontally at the target in the run; after it eased
  // towards the target, or with `fade` (FootLockParams::fade_release) the
  // generated motion plus the fading correction.
  glm::vec3 Written(const glm::vec3& generated, const glm::quat& foot, int f, float w, bool fade) const {
    if (since_end < 0 || !fade) return Held(generated, Target(f, foot), w);
    return glm::vec3(generated.x + release_offset.x * w, generated.y, generated.z + release_offset.z * w);
  }
};

// A step of one foot from a hold the body moved away from to a new one:
// frames [start, land) carry the ankle across; at `land` the new hold
// begins at `to` (the ankle's horizontal position; y unused).
struct Step {
  bool active = false;
  int start = 0, land = 0;
  glm::vec3 from{0.0f}, to{0.0f};
};

// A step to where a fixed end context holds the foot lands this many frames
// before the context begins, so the foot stands still across the join.
constexpr int kEndStepSettleFrames = 2;

// How far a toe at height toe_y moving horizontally at speed_m_s must be
// raised to clear the floor: up to `clearance`, not at all below speed v0,
// in full from v1 on (m/s, v0 < v1).
float SwingLift(float clearance, float toe_y, float speed_m_s, float v0, float v1) {
  if (clearance <= 0.0f || toe_y >= clearance) return 0.0f;  // 0 = never, even for a toe below the floor
  return (clearance - toe_y) * std::clamp((speed_m_s - v0) / (v1 - v0), 0.0f, 1.0f);
}
// A free toe is lifted from GMD's skating speed on, in full from the rule's
// contact speed; a stepping toe in full by the skating speed (it is meant to
// be in the air).
const ContactParams kRule;
const float kFreeLiftFrom = kRule.skate_speed_threshold_m_s, kFreeLiftFull = kRule.contact_speed_threshold_m_s;
const float kStepLiftFull = kRule.skate_speed_threshold_m_s;

float Smoothstep(float t) { return t * t * (3.0f - 2.0f * t); }

float EaseOut(int since_end, int blend) {
  if (since_end < 0) return 1.0f;
  if (since_end >= blend) return 0.0f;
  const float t = static_cast<float>(since_end + 1) / static_cast<float>(blend + 1);
  return 1.0f - Smoothstep(t);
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
      !(params.max_reach_fraction > 0.0f && params.max_reach_fraction <= 1.0f) || !(params.end_slide_limit_m >= 0.0f) ||
      params.release_lookahead_frames < 0 || params.landing_frames < 0)
    return false;
  const size_t f = static_cast<size_t>(frame_count), n = kCanonicalJointCount;
  return first_editable >= 0 && (end_editable < 0 || (end_editable >= first_editable && end_editable <= frame_count)) &&
         root_translation_m.size() == f && local_rotations.size() == f * n &&
         contact.size() == f * kFootSlotCount && out_local_rotations.size() == f * n && unreachable.size() == f * 2 &&
         scratch_positions.size() >= 3 * n && scratch_rotations.size() >= 3 * n &&
         out_local_rotations.data() != local_rotations.data();
}

bool FootLockJob::Run() const {
  if (!Validate()) return false;
  const Skeleton& s = *skeleton;
  const int n = kCanonicalJointCount;
  glm::vec3* in_pos = scratch_positions.data();
  glm::quat* in_rot = scratch_rotations.data();
  // The third pose of the scratch space: a later frame's, where a step lands.
  glm::vec3* ahead_pos = scratch_positions.data() + 2 * n;
  glm::quat* ahead_rot = scratch_rotations.data() + 2 * n;
  Lock ankle_lock[2], toe_lock[2];
  Step steps[2];
  // The generated toes: last frame's position, this frame's horizontal speed (m/s).
  glm::vec3 prev_toe[2]{};
  float toe_speed[2] = {0.0f, 0.0f};
  const int blend = params.blend_frames;
  const int end_fixed = end_editable < 0 ? frame_count : std::min(end_editable, frame_count);
  const float per_frame = params.max_catch_up_m_s / fps;
  // Frames a foot needs to travel `dist` metres beyond its generated motion
  // (smoothstep: peak 1.5x its mean speed) within max_catch_up_m_s.
  auto travel_frames = [&](float dist) { return std::max(blend, static_cast<int>(std::ceil(1.5f * dist / per_frame)) - 1); };
  // The first fixed end frame's pose, for runs that last into it.
  glm::vec3* end_pos = scratch_positions.data() + n;
  if (end_fixed < frame_count)
    Forward(s, root_translation_m[end_fixed], local_rotations.data() + static_cast<size_t>(end_fixed) * n, end_pos,
            scratch_rotations.data() + n);
  // Whether a contact slot holds its joint on frame f: as its flag says; an
  // ankle without heel_holds only while its toe is down too.
  static_assert(kLeftToeSlot == kLeftAnkleSlot + 1 && kRightToeSlot == kRightAnkleSlot + 1, "a toe's slot follows its ankle's");
  auto down = [&](int f, int slot) {
    const uint8_t* c = contact.data() + static_cast<size_t>(f) * kFootSlotCount;
    return c[slot] != 0 && (!IsAnkleSlot(slot) || params.heel_holds || c[slot + 1] != 0);
  };
  // The pivot a hold of `slot` carries (Lock::pivot), the foot at global
  // orientation `foot` and the ankle `ankle_y` metres high: none for a toe
  // or without heel_pivot.
  auto pivot_of = [&](int slot, const glm::quat& foot, float ankle_y) {
    if (!params.heel_pivot || !IsAnkleSlot(slot)) return glm::vec3(0.0f);
    return glm::inverse(foot) * glm::vec3(0.0f, std::max(ankle_y - kRule.floor_height_m, 0.0f), 0.0f);
  };
  // A run of a joint (contact slot) starts at f, held at `at`, the foot at
  // global orientation `foot` and the ankle `ankle_y` metres high (an ankle's
  // pivot, FootLockParams::heel_pivot).
  auto start_run = [&](Lock& l, int slot, int joint, const glm::vec3& at, int f, const glm::quat& foot, float ankle_y) {
    l.at = at;
    l.first = f;
    l.pivot = pivot_of(slot, foot, ankle_y);
    int last = f;
    while (last + 1 < frame_count && down(last + 1, slot)) ++last;
    l.to_end = end_fixed < frame_count && last >= end_fixed && f < end_fixed;
    l.end = end_fixed;
    l.end_at = end_pos[joint];
    l.step_to_end = l.to_end && params.steps && Flat(l.end_at - at) > params.end_slide_limit_m;
    l.active = true;
    l.since_end = -1;
  };
  // `foot`: the foot's generated global orientation on frame f; `ankle_y`
  // the generated ankle's height.
  auto track = [&](Lock& l, int slot, int joint, const glm::vec3& here, int f, const glm::quat& foot, float ankle_y) {
    const bool in_contact = down(f, slot);
    if (in_contact) {
      // A new run starts where the foot is: generated, or where the lock
      // easing out of the previous run still holds it.
      if (!l.active) start_run(l, slot, joint, here, f, foot, ankle_y);
      else if (l.since_end >= 0)
        start_run(l, slot, joint, l.Written(here, foot, f, EaseOut(l.since_end + 1, l.blend), params.fade_release), f,
                  foot, ankle_y);
      l.last_generated = here;
      l.last_foot = foot;
    } else if (l.active) {
      if (l.since_end < 0) {
        // The run just ended: ease out, over more frames the farther the
        // foot is from the generated motion. With fade_release, its correction on
        // its last frame fades (none where that frame is a copied history
        // frame).
        const bool ran = l.first < f;
        const int last = ran ? f - 1 : f;
        const glm::vec3 off = !params.fade_release ? l.Target(f, foot) - here
                              : last < first_editable ? glm::vec3(0.0f)
                                                      : l.Target(last, ran ? l.last_foot : foot) - (ran ? l.last_generated : here);
        l.release_offset = glm::vec3(off.x, 0.0f, off.z);
        l.since_end = 0;
        l.blend = travel_frames(Flat(off));
      } else {
        ++l.since_end;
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
      Step& st = steps[leg];
      const glm::vec3 moved = in_pos[L.toe] - prev_toe[leg];
      toe_speed[leg] = f > 0 ? std::sqrt(moved.x * moved.x + moved.z * moved.z) * fps : 0.0f;
      prev_toe[leg] = in_pos[L.toe];
      if (st.active && f == st.land) {
        // The step lands: both joints are held where it put them, and let go
        // at once (eased) where the contacts say the foot is up.
        st.active = false;
        const glm::quat foot = in_rot[L.ankle];
        const float ankle_y = in_pos[L.ankle].y;
        start_run(ankle_lock[leg], L.ankle_slot, L.ankle, st.to, f, foot, ankle_y);
        start_run(toe_lock[leg], L.toe_slot, L.toe, st.to + foot * s.rest_offsets_m[L.toe], f, foot, ankle_y);
      }
      if (!st.active) {
        track(ankle_lock[leg], L.ankle_slot, L.ankle, in_pos[L.ankle], f, in_rot[L.ankle], in_pos[L.ankle].y);
        track(toe_lock[leg], L.toe_slot, L.toe, in_pos[L.toe], f, in_rot[L.ankle], in_pos[L.ankle].y);
      }
      unreachable[static_cast<size_t>(f) * 2 + leg] = 0;
    }
    if (f < first_editable || f >= end_fixed) continue;  // fixed context: copied, locks only tracked
    for (int leg = 0; leg < 2; ++leg) {
      const Leg& L = kLegs[leg];
      Lock& al = ankle_lock[leg];
      Lock& tl = toe_lock[leg];
      Step& st = steps[leg];
      const float wa = al.active ? EaseOut(al.since_end, al.blend) : 0.0f;
      const float wt = tl.active ? EaseOut(tl.since_end, tl.blend) : 0.0f;
      const bool toe_in = tl.active && tl.since_end < 0, ankle_in = al.active && al.since_end < 0;
      // A foot not held that skims the floor fast is lifted clear of it.
      const float lift = !st.active && !toe_in && !ankle_in
                             ? SwingLift(params.swing_clearance_m, in_pos[L.toe].y, toe_speed[leg], kFreeLiftFrom, kFreeLiftFull)
                             : 0.0f;
      if (!st.active && wa <= 0.0f && wt <= 0.0f && lift <= 0.0f) continue;
      // The foot keeps its generated orientation. A planted toe comes first:
      // the ankle sits where that orientation puts it around the held toe
      // (flat foot and heel-off alike, so a lifting heel is followed, not
      // pinned). A planted ankle whose toe is up (heel strike, or the heel
      // still down after the toe lifted) is held itself. Locks that are only
      // easing out come last, the toe's before the ankle's.
      const glm::vec3 toe_offset = s.rest_offsets_m[L.toe];
      const glm::quat foot = in_rot[L.ankle];
      const glm::vec3 hip = in_pos[L.hip], knee0 = in_pos[L.knee], ankle0 = in_pos[L.ankle];
      const float a = glm::length(s.rest_offsets_m[L.knee]), b = glm::length(s.rest_offsets_m[L.ankle]);
      glm::vec3 target(0.0f);
      if (!st.active) {
        // Where the ankle goes on `frame` (that frame's generated pose
        // pos/rot): held itself with weight w, or around the toe held with
        // weight w at the foot's generated attitude.
        auto ankle_held_at = [&](const glm::vec3* pos, const glm::quat* rot, int frame, float w) {
          return al.Written(pos[L.ankle], rot[L.ankle], frame, w, params.fade_release);
        };
        auto around_toe_at = [&](const glm::vec3* pos, const glm::quat* rot, int frame, float w) {
          return tl.Written(pos[L.toe], rot[L.ankle], frame, w, params.fade_release) - rot[L.ankle] * toe_offset;
        };
        const glm::vec3 ankle_held = ankle_held_at(in_pos, in_rot, f, wa);
        // A toe run that begins while the ankle is held starts where the held
        // ankle puts the toe, so the hand-over from heel to toe does not jump.
        if (ankle_in && toe_in && tl.first == f) tl.at = ankle_held + foot * toe_offset;
        const glm::vec3 around_toe = around_toe_at(in_pos, in_rot, f, wt);
        target = toe_in ? around_toe : ankle_in ? ankle_held : wt > 0.0f ? around_toe : ankle_held;
        const glm::vec3 from(target.x, 0.0f, target.z);
        const Lock& holding = toe_in ? tl : al;
        const bool held = toe_in || ankle_in;
        const float release_reach = params.release_reach_fraction * (a + b);
        // Where the end context holds the foot; a step there lands
        // kEndStepSettleFrames before it and stands. It is due once a foot
        // at `at` on frame `frame` has no more than a step's time left.
        const glm::vec3 end_to(end_pos[L.ankle].x, 0.0f, end_pos[L.ankle].z);
        const int end_land = end_fixed - kEndStepSettleFrames;
        auto end_step_due = [&](int frame, const glm::vec3& at) { return frame + travel_frames(Flat(end_to - at)) >= end_land; };
        auto step = [&](int land, const glm::vec3& to) {
          st = Step{true, f, std::max(f + 1, land), from, to};
          al.active = tl.active = false;
        };
        // Whether the hip is farther from the hold than release_reach now,
        // or will be within release_lookahead_frames while its run lasts
        // (the hold as it will then be, in that frame's pose).
        auto leaves_reach = [&]() {
          if (glm::length(target - hip) > release_reach) return true;
          const int slot = toe_in ? L.toe_slot : L.ankle_slot;
          const int until = std::min(f + params.release_lookahead_frames, end_fixed - 1);
          for (int g = f + 1; g <= until && down(g, slot); ++g) {
            Forward(s, root_translation_m[g], local_rotations.data() + static_cast<size_t>(g) * n, ahead_pos, ahead_rot);
            const glm::vec3 then = toe_in ? around_toe_at(ahead_pos, ahead_rot, g, 1.0f) : ankle_held_at(ahead_pos, ahead_rot, g, 1.0f);
            if (glm::length(then - ahead_pos[L.hip]) > release_reach) return true;
          }
          return false;
        };
        // A hold too far from the end context to slide there waits for a
        // step's time before the end, and for the end spot to come within
        // the leg's reach (a foot a metre behind takes steps along first,
        // not one long glide), unless the end is only a blend away.
        if (held && holding.step_to_end && end_step_due(f, from) &&
            (glm::length(glm::vec3(end_to.x, target.y, end_to.z) - hip) <= release_reach || f + blend >= end_land)) {
          step(end_land, end_to);
        } else if (params.steps && held && leaves_reach()) {
          // The body has moved away from the hold: the foot steps. It lands
          // where the generated ankle will be half a step's time after the
          // landing (so the new hold lasts), within the editable frames; or,
          // for a hold bound for the end context that would land too late to
          // step there after, at the end context's spot.
          const int last = end_fixed - 1;
          auto plan = [&](int frames) {
            const int ahead = std::min(f + frames + (frames + 1) / 2, last);
            Forward(s, root_translation_m[ahead], local_rotations.data() + static_cast<size_t>(ahead) * n, ahead_pos, ahead_rot);
            return glm::vec3(ahead_pos[L.ankle].x, 0.0f, ahead_pos[L.ankle].z);
          };
          glm::vec3 to = plan(travel_frames(Flat(in_pos[L.ankle] - target)));
          const int frames = travel_frames(Flat(to - from));
          to = plan(frames);
          const int land = std::max(f + 1, std::min(f + frames + 1, last));
          if (holding.step_to_end && end_step_due(land, to)) step(end_land, end_to);
          else step(land, to);
        }
      }
      target.y += lift;
      if (st.active) {
        // Along the way from one hold to the next: smoothstep across, a sine
        // arc of step_height_m up, over the generated ankle's height.
        // The toe (at the generated foot's attitude) is kept clear of the
        // floor where the step moves it fast, as a free swing toe is: a
        // generated foot pitched toe-down, or below the floor, would
        // otherwise drag its toe across it near take-off and landing.
        const float span = static_cast<float>(st.land - st.start + 1);
        const float t = static_cast<float>(f - st.start + 1) / span;
        const float e = Smoothstep(t), moved = e - Smoothstep(static_cast<float>(f - st.start) / span);
        target = glm::vec3(st.from.x + (st.to.x - st.from.x) * e, in_pos[L.ankle].y + params.step_height_m * std::sin(kPi * t),
                           st.from.z + (st.to.z - st.from.z) * e);
        const float toe_y = target.y + (in_pos[L.toe].y - in_pos[L.ankle].y);
        target.y += SwingLift(params.swing_clearance_m, toe_y, Flat(st.to - st.from) * moved * fps, 0.0f, kStepLiftFull);
      }
      // While the toe holds the foot, the ankle's lock follows what is
      // written, so the hand-over back to the heel does not jump either.
      if (!st.active && toe_in && ankle_in && !al.to_end) {
        al.at = target;
        al.first = f;
        al.pivot = pivot_of(L.ankle_slot, foot, in_pos[L.ankle].y);  // its pivot, if any, from here on
      }
      // Two-bone IK hip -> knee -> ankle.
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
  const int frames = clip.FrameCount();
  const std::vector<glm::vec3> pos = GlobalPositions(clip);
  std::vector<uint8_t> contact = AnalyzeContacts(Span<const glm::vec3>(pos), frames, clip.Fps(), rule).contact;
  if (params.landing_frames <= 0) return contact;
  const float settled = kRule.contact_speed_threshold_m_s;
  for (int slot = 0; slot < kFootSlotCount; ++slot) {
    auto speed = [&](int f) { return FootSpeedMS(Span<const glm::vec3>(pos), frames, clip.Fps(), f, slot); };
    auto in = [&](int f) -> uint8_t& { return contact[static_cast<size_t>(f) * kFootSlotCount + slot]; };
    for (int f = 0; f < frames;) {
      if (!in(f)) {
        ++f;
        continue;
      }
      int last = f;
      while (last + 1 < frames && in(last + 1)) ++last;
      // Landing: still at or above the rule's speed and slowing down.
      for (int g = f; g < last && g - f < params.landing_frames && speed(g) >= settled && speed(g + 1) < speed(g); ++g) in(g) = 0;
      f = last + 1;
    }
  }
  return contact;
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
  std::vector<glm::vec3> sp(3 * kCanonicalJointCount);
  std::vector<glm::quat> sr(3 * kCanonicalJointCount);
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

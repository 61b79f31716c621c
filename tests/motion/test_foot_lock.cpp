// motion/foot_lock.h on hand-made clips: a sliding planted foot ends still,
// out-of-reach targets are reported, bones keep their lengths, the history
// and the root are untouched, a heel down with its toe up is held unless
// heel holds are off (and rolls about the floor point below it with a heel
// pivot), a fading release keeps the lifting foot's generated
// swing, the job validates its spans, a foot the body
// moves away from steps (let go before the leg runs out), a toe skimming the
// floor is lifted clear, a foot far from a fixed end context steps there (and
// steps along first when the body leaves it behind), a stepping toe clears
// the floor.
#include <gtest/gtest.h>

#include <cmath>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "motion/kinematics.h"

using namespace ainb::motion;

namespace {
// The built-in walk lowered 6 cm (its stance legs are nearly straight; this
// gives them the slack real stances have) with its root drifting sideways at
// `speed` m/s: every planted foot then slides at that speed (below the 1 m/s
// contact limit).
Clip Drifting(float speed, int frames = 90) {
  ClipData d = MakeBuiltinWalk().Slice(0, frames).Data();
  for (size_t f = 0; f < d.root_translation_m.size(); ++f) {
    d.root_translation_m[f].x += speed * f / d.fps;
    d.root_translation_m[f].y -= 0.06f;
  }
  return Clip::Create(std::move(d));
}

// One stride of the built-in walk whose legs swing outwards about the hips
// at `rad_s` (abduction): each planted foot slides sideways at about
// 0.77 m x rad_s while staying as far from its hip as before, so a lock can
// hold it exactly.
Clip Swinging(float rad_s) {
  ClipData d = MakeBuiltinWalk().Slice(0, 33).Data();
  for (size_t f = 0; f < d.root_translation_m.size(); ++f)
    for (int hip : {kLeftHip, kRightHip}) {
      glm::quat& q = d.local_rotations[f * 24 + hip];
      q = glm::angleAxis((hip == kLeftHip ? 1.0f : -1.0f) * rad_s * f / d.fps, glm::vec3(0, 0, 1)) * q;
    }
  return Clip::Create(std::move(d));
}

float Dist(const glm::vec3& a, const glm::vec3& b) { return glm::length(a - b); }
}  // namespace

TEST(FootLock, ASlidingPlantedFootEndsStill) {
  const Clip in = Swinging(0.4f);
  const ContactAnalysis before = AnalyzeContacts(in);
  ASSERT_GT(before.stats.mean_sliding_cm_s, 15.0f);
  const FootLockResult r = LockFeet(in, 0, before.contact);
  EXPECT_EQ(r.unreachable_frames, 0);
  // Held by the input's own contact flags: a planted toe does not move, nor
  // a planted ankle whose toe is up.
  const std::vector<glm::vec3> p = GlobalPositions(r.clip);
  double worst = 0.0;
  auto planted = [&](int f, int slot) { return before.contact[f * 4 + slot] && before.contact[(f - 1) * 4 + slot]; };
  for (int f = 1; f < in.FrameCount(); ++f)
    for (int leg = 0; leg < 2; ++leg) {
      const int ankle = leg ? kRightAnkleSlot : kLeftAnkleSlot, toe = leg ? kRightToeSlot : kLeftToeSlot;
      const bool toe_up = !before.contact[f * 4 + toe] && !before.contact[(f - 1) * 4 + toe];
      const int slot = planted(f, toe) ? toe : (planted(f, ankle) && toe_up) ? ankle : -1;
      if (slot < 0) continue;
      const int j = FootSlotJoint(slot);
      const glm::vec3 a = p[f * 24 + j], b = p[(f - 1) * 24 + j];
      worst = std::max(worst, static_cast<double>(std::hypot(a.x - b.x, a.z - b.z)));
    }
  EXPECT_LT(worst, 1e-3) << "a held foot joint moved";
  // Where the rootward drift of the built-in walk's nearly straight stance
  // legs makes a lock unreachable, the foot is approached and reported.
  const FootLockResult drift = LockFeet(Drifting(0.3f), 0);
  EXPECT_GT(drift.unreachable_frames, 0);
  EXPECT_LT(AnalyzeContacts(drift.clip).stats.mean_sliding_cm_s, AnalyzeContacts(Drifting(0.3f)).stats.mean_sliding_cm_s);
  // The rule measured on the result agrees: far less sliding; without heel
  // holds a third of it is left, where the heels slide before their toes land.
  EXPECT_LT(AnalyzeContacts(r.clip).stats.mean_sliding_cm_s, 0.3f * before.stats.mean_sliding_cm_s);
  FootLockParams toes_only;
  toes_only.heel_holds = false;
  EXPECT_LT(AnalyzeContacts(LockFeet(in, 0, before.contact, toes_only).clip).stats.mean_sliding_cm_s, 0.4f * before.stats.mean_sliding_cm_s);
}

TEST(FootLock, AFadingReleaseKeepsTheGeneratedSwing) {
  // With fade_release, after a toe's run ends the correction it had on the
  // run's last frame fades on top of the generated motion: it never grows
  // while the foot swings away, where the default ease-out, towards the
  // fixed hold, pulls the lifting foot back, more the faster it swings.
  // Checked on every toe release of a sliding walk, in the frames before
  // the next run begins.
  const Clip in = Drifting(0.3f);
  FootLockParams p;
  p.steps = false;  // holds only, so every correction comes from a hold
  p.fade_release = true;
  const std::vector<uint8_t> flags = LockContacts(in, p);
  const std::vector<glm::vec3> a = GlobalPositions(in), b = GlobalPositions(LockFeet(in, 0, flags, p).clip);
  FootLockParams eased = p;
  eased.fade_release = false;
  const std::vector<glm::vec3> e = GlobalPositions(LockFeet(in, 0, flags, eased).clip);
  // How far a locked clip's joint j is from the input's on frame f, horizontally.
  auto moved = [&](const std::vector<glm::vec3>& locked, int f, int j) {
    return glm::length(glm::vec2(locked[f * 24 + j].x - a[f * 24 + j].x, locked[f * 24 + j].z - a[f * 24 + j].z));
  };
  auto offset = [&](int f, int j) { return moved(b, f, j); };
  auto eased_offset = [&](int f, int j) { return moved(e, f, j); };
  int releases = 0, pulled_back = 0;
  for (int leg = 0; leg < 2; ++leg) {
    const int toe = leg ? kRightToeSlot : kLeftToeSlot, ankle = leg ? kRightAnkleSlot : kLeftAnkleSlot, j = FootSlotJoint(toe);
    auto down = [&](int f) { return flags[f * 4 + toe] || flags[f * 4 + ankle]; };
    for (int f = 1; f < in.FrameCount(); ++f) {
      if (!flags[(f - 1) * 4 + toe] || flags[f * 4 + toe] || down(f)) continue;
      const float at_release = offset(f - 1, j);
      if (at_release < 0.01f) continue;  // a release with (almost) nothing to fade
      ++releases;
      for (int g = f; g < in.FrameCount() && !down(g); ++g) {
        EXPECT_LE(offset(g, j), at_release + 1e-3f) << "leg " << leg << ": released at frame " << f << ", frame " << g;
        pulled_back += eased_offset(g, j) > eased_offset(f - 1, j) + 1e-2f ? 1 : 0;
      }
    }
  }
  EXPECT_GT(releases, 0);
  EXPECT_GT(pulled_back, 0) << "the default ease-out no longer pulls a lifting foot back: update this test and docs/foot_lock.md";
}

// One standing pose (the built-in walk's first, 6 cm lower) carried over
// the floor at speed(f) m/s between frames f and f + 1, 20 frames.
static Clip Carried(float (*speed)(int)) {
  ClipData d = MakeBuiltinWalk().Slice(0, 20).Data();
  float x = 0.0f;
  for (int f = 0; f < 20; ++f) {
    for (int j = 0; j < 24; ++j) d.local_rotations[f * 24 + j] = d.local_rotations[j];
    d.root_translation_m[f] = d.root_translation_m[0] + glm::vec3(x, -0.06f, 0.0f);
    x += speed(f) / d.fps;
  }
  return Clip::Create(std::move(d));
}

TEST(FootLock, AContactRunBeginsAfterItsLanding) {
  // Carried at 1.8, 1.6, 1.4, 0.5 m/s, then still: every low foot joint
  // comes down slowing from above the rule's 1 m/s, under the lock's 2 m/s.
  const Clip c = Carried([](int f) {
    const float steps[] = {1.8f, 1.6f, 1.4f, 0.5f};
    return f < 4 ? steps[f] : 0.0f;
  });
  FootLockParams none, more;
  none.landing_frames = 0;
  more.landing_frames = 5;
  const std::vector<uint8_t> whole = LockContacts(c, none), trimmed = LockContacts(c), longer = LockContacts(c, more);
  int planted = 0;
  for (int slot = 0; slot < 4; ++slot) {
    if (!whole[10 * 4 + slot]) continue;  // a foot joint up in this pose
    ++planted;
    SCOPED_TRACE(testing::Message() << "slot " << slot);
    // The speed limit alone: in contact from frame 0 (1.8 m/s).
    for (int f = 0; f < 20; ++f) EXPECT_TRUE(whole[f * 4 + slot]) << f;
    // Frames 0 and 1 (1.8, 1.7 m/s, slowing) are the landing; the hold
    // starts at frame 2 (at most landing_frames = 2 of them).
    EXPECT_FALSE(trimmed[0 * 4 + slot]);
    EXPECT_FALSE(trimmed[1 * 4 + slot]);
    for (int f = 2; f < 20; ++f) EXPECT_TRUE(trimmed[f * 4 + slot]) << f;
    // With more allowed, it ends where the foot is below 1 m/s (frame 3: 0.95).
    EXPECT_FALSE(longer[2 * 4 + slot]);
    for (int f = 3; f < 20; ++f) EXPECT_TRUE(longer[f * 4 + slot]) << f;
  }
  EXPECT_GT(planted, 0);
  // Carried at a steady 1.5 m/s: not slowing down, so no landing, the
  // skating foot is held from its first frame.
  const Clip skating = Carried([](int) { return 1.5f; });
  EXPECT_EQ(LockContacts(skating), LockContacts(skating, none));
}

TEST(FootLock, BonesKeepTheirLengthsAndTheRootIsAsGenerated) {
  const Clip in = Drifting(0.6f);
  const Clip out = LockFeet(in, 0).clip;
  const std::vector<glm::vec3> p = GlobalPositions(out);
  const Skeleton& s = in.GetSkeleton();
  for (int f = 0; f < out.FrameCount(); ++f) {
    EXPECT_EQ(out.RootTranslation(f), in.RootTranslation(f));
    for (int j = 1; j < 24; ++j)
      ASSERT_NEAR(Dist(p[f * 24 + j], p[f * 24 + s.parents[j]]), glm::length(s.rest_offsets_m[j]), 1e-4) << f << " " << j;
    for (int j : {kPelvis, kSpine1, kSpine2, kSpine3, kNeck, kHead, kLeftShoulder, kRightWrist})
      EXPECT_EQ(out.Rotation(f, j), in.Rotation(f, j)) << "joint " << j << " changed at " << f;
  }
}

TEST(FootLock, HistoryFramesAreNeverChanged) {
  const Clip in = Drifting(0.5f);
  const Clip out = LockFeet(in, 30).clip;
  for (int f = 0; f < 30; ++f)
    for (int j = 0; j < 24; ++j) ASSERT_EQ(out.Rotation(f, j), in.Rotation(f, j)) << f;
  bool changed = false;
  for (int f = 30; f < in.FrameCount() && !changed; ++f)
    for (int j = 0; j < 24; ++j) changed |= out.Rotation(f, j) != in.Rotation(f, j);
  EXPECT_TRUE(changed);
}

TEST(FootLock, AnUnreachableTargetIsReportedNotStretched) {
  // The root rises 60 cm in the middle of the clip while the contact flags
  // say both feet stay planted: no leg reaches the floor.
  ClipData d = MakeBuiltinWalk().Slice(0, 40).Data();
  for (int f = 20; f < 40; ++f) d.root_translation_m[f].y += 0.6f;
  const Clip in = Clip::Create(std::move(d));
  const std::vector<uint8_t> planted(40 * 4, 1);
  const FootLockResult r = LockFeet(in, 0, planted);
  EXPECT_GT(r.unreachable_frames, 10);
  const std::vector<glm::vec3> p = GlobalPositions(r.clip);
  const Skeleton& s = in.GetSkeleton();
  for (int f = 20; f < 40; ++f)
    for (int j : {kLeftKnee, kLeftAnkle, kRightKnee, kRightAnkle})
      EXPECT_NEAR(Dist(p[f * 24 + j], p[f * 24 + s.parents[j]]), glm::length(s.rest_offsets_m[j]), 1e-4);
}

TEST(FootLock, EasesOutWithoutAPop) {
  // The largest frame-to-frame ankle step of the locked clip stays within
  // that of the input plus what easing a lock out can add.
  const Clip in = Drifting(0.5f);
  const Clip out = LockFeet(in, 0).clip;
  const std::vector<glm::vec3> a = GlobalPositions(in), b = GlobalPositions(out);
  float step_in = 0, step_out = 0;
  for (int f = 1; f < in.FrameCount(); ++f)
    for (int j : {kLeftAnkle, kRightAnkle}) {
      step_in = std::max(step_in, Dist(a[f * 24 + j], a[(f - 1) * 24 + j]));
      step_out = std::max(step_out, Dist(b[f * 24 + j], b[(f - 1) * 24 + j]));
    }
  EXPECT_LT(step_out, step_in * 1.6f + 0.01f) << "in " << step_in << " out " << step_out;
}

TEST(FootLock, JobValidatesItsSpans) {
  const Clip in = MakeBuiltinWalk().Slice(0, 3);
  std::vector<glm::quat> rot(in.Data().local_rotations), out(rot.size());
  std::vector<glm::vec3> root(in.Data().root_translation_m), sp(72);
  std::vector<glm::quat> sr(72);
  std::vector<uint8_t> contact(12, 0), unreachable(6);
  FootLockJob job;
  job.skeleton = &in.GetSkeleton();
  job.frame_count = 3;
  job.root_translation_m = root;
  job.local_rotations = rot;
  job.contact = contact;
  job.out_local_rotations = out;
  job.unreachable = unreachable;
  job.scratch_positions = sp;
  job.scratch_rotations = sr;
  EXPECT_TRUE(job.Run());
  EXPECT_EQ(out, rot);  // no contact: nothing to hold
  job.out_local_rotations = Span<glm::quat>(rot);  // aliasing the input
  EXPECT_FALSE(job.Validate());
  job.out_local_rotations = out;
  job.contact = Span<const uint8_t>(contact.data(), 11);
  EXPECT_FALSE(job.Run());
  EXPECT_THROW(LockFeet(in, 0, std::vector<uint8_t>(5)), Error);
}

TEST(FootLock, AnEndContextStaysFixedAndIsJoinedWithoutAJump) {
  // In-betweening: frames from 60 on are a fixed end context. A contact run
  // lasting into it moves its lock to where the context holds the foot
  // (evenly, or by a step when that is far), so the join at frame 60 jumps
  // no more than the input's does.
  const Clip in = Drifting(0.5f);
  const Clip out = LockFeet(in, 10, {}, {}, 60).clip;
  for (int f = 60; f < in.FrameCount(); ++f)
    for (int j = 0; j < 24; ++j) ASSERT_EQ(out.Rotation(f, j), in.Rotation(f, j)) << f;
  const std::vector<glm::vec3> a = GlobalPositions(in), b = GlobalPositions(out);
  const SeamJump ji = MeasureSeam(Span<const glm::vec3>(a), in.FrameCount(), in.Fps(), 60);
  const SeamJump jo = MeasureSeam(Span<const glm::vec3>(b), out.FrameCount(), out.Fps(), 60);
  EXPECT_LT(jo.pos_cm, ji.pos_cm + 1.0) << "input " << ji.pos_cm << " cm, locked " << jo.pos_cm << " cm";
  EXPECT_LT(AnalyzeContacts(out.Slice(10, 50)).stats.mean_sliding_cm_s, AnalyzeContacts(in.Slice(10, 50)).stats.mean_sliding_cm_s);
}

namespace {
// The built-in walk's first pose (its legs straight) held for `frames`
// frames, the knees bent by `bend` radians (hips and ankles by half as much
// the other way, so the feet keep their attitude), its root moving along x at
// `speed` m/s and shifted so its lower toe stands `toe_height_m` above the
// floor.
Clip Gliding(float speed, float toe_height_m, int frames, float bend = 0.0f) {
  ClipData d = MakeBuiltinWalk().Slice(0, 1).Data();
  for (int j : {kLeftHip, kRightHip, kLeftAnkle, kRightAnkle})
    d.local_rotations[j] = d.local_rotations[j] * glm::angleAxis(-0.5f * bend, glm::vec3(1, 0, 0));
  for (int j : {kLeftKnee, kRightKnee}) d.local_rotations[j] = d.local_rotations[j] * glm::angleAxis(bend, glm::vec3(1, 0, 0));
  const std::vector<glm::vec3> p0 = GlobalPositions(Clip::Create(ClipData(d)));
  const float lowest = std::min(p0[kLeftFoot].y, p0[kRightFoot].y);
  ClipData out = d;
  out.root_translation_m.clear();
  out.local_rotations.clear();
  for (int f = 0; f < frames; ++f) {
    glm::vec3 r = d.root_translation_m[0];
    r.x += speed * f / d.fps;
    r.y += toe_height_m - lowest;
    out.root_translation_m.push_back(r);
    out.local_rotations.insert(out.local_rotations.end(), d.local_rotations.begin(), d.local_rotations.end());
  }
  return Clip::Create(std::move(out));
}
}  // namespace

TEST(FootLock, AHeelDownWithItsToeUpIsHeldUnlessHeelHoldsAreOff) {
  // Flags that say only the ankles are down, all the way: a heel strike
  // that never rolls onto the toe, on a standing pose (knees bent for
  // slack) gliding at 10 cm/s.
  const Clip in = Gliding(0.1f, 0.0f, 20, 0.4f);
  std::vector<uint8_t> heels_down(20 * 4, 0);
  for (int f = 0; f < 20; ++f) heels_down[f * 4 + kLeftAnkleSlot] = heels_down[f * 4 + kRightAnkleSlot] = 1;
  FootLockParams heels;
  heels.swing_clearance_m = 0.0f;  // nothing else edits the legs
  FootLockParams toes_only = heels;
  toes_only.heel_holds = false;
  const Clip plain = LockFeet(in, 0, heels_down, toes_only).clip;
  for (int f = 0; f < 20; ++f)
    for (int j = 0; j < 24; ++j) ASSERT_EQ(plain.Rotation(f, j), in.Rotation(f, j)) << "frame " << f << " joint " << j;
  const std::vector<glm::vec3> a = GlobalPositions(in), b = GlobalPositions(LockFeet(in, 0, heels_down, heels).clip);
  for (int j : {kLeftAnkle, kRightAnkle}) {
    auto flat = [&](const std::vector<glm::vec3>& p, int f) { return glm::vec2(p[f * 24 + j].x, p[f * 24 + j].z); };
    EXPECT_GT(glm::length(flat(a, 19) - flat(a, 0)), 0.05f);
    EXPECT_LT(glm::length(flat(b, 19) - flat(b, 0)), 1e-3f) << "joint " << j;
  }
}

TEST(FootLock, AHeelPivotLetsTheAnkleRollAboutTheFloorPointBelowIt) {
  // A heel strike whose foot comes down 20 degrees onto the floor about a
  // still ankle (a standing pose, knees bent for slack): flags say the
  // ankles are down and the toes up, all the way. The default hold keeps the
  // ankle joint still, so it changes nothing here; with heel_pivot the floor
  // point below the ankle on the first frame is what stays still, carried
  // with the foot, so the ankle rolls forward about it (as a real heel's
  // ankle does) by about h sin(20 deg) for an ankle h above the floor.
  constexpr int kFrames = 12;
  ClipData d = Gliding(0.0f, 0.0f, kFrames, 0.4f).Data();
  for (int f = 0; f < kFrames; ++f)
    for (int j : {kLeftAnkle, kRightAnkle})
      d.local_rotations[f * 24 + j] = d.local_rotations[f * 24 + j] * glm::angleAxis(glm::radians(-20.0f) * (1.0f - f / (kFrames - 1.0f)), glm::vec3(1, 0, 0));
  const Clip in = Clip::Create(std::move(d));
  std::vector<uint8_t> heels_down(kFrames * 4, 0);
  for (int f = 0; f < kFrames; ++f) heels_down[f * 4 + kLeftAnkleSlot] = heels_down[f * 4 + kRightAnkleSlot] = 1;
  FootLockParams held;
  held.swing_clearance_m = 0.0f;  // nothing else edits the legs
  FootLockParams pivot = held;
  pivot.heel_pivot = true;
  const Clip a = LockFeet(in, 0, heels_down, held).clip, b = LockFeet(in, 0, heels_down, pivot).clip;
  const std::vector<glm::vec3> pa = GlobalPositions(a), pb = GlobalPositions(b), p0 = GlobalPositions(in);
  const std::vector<glm::quat> rb = GlobalRotations(b);
  auto flat = [](const glm::vec3& v) { return glm::vec2(v.x, v.z); };
  for (int j : {kLeftAnkle, kRightAnkle}) {
    const float h = p0[j].y;
    ASSERT_GT(h, 0.05f);
    const glm::vec3 below = glm::inverse(rb[j]) * glm::vec3(0.0f, -h, 0.0f);  // in the foot's frame on frame 0
    float rolled = 0.0f;
    for (int f = 0; f < kFrames; ++f) {
      EXPECT_LT(glm::length(flat(pa[f * 24 + j] - p0[f * 24 + j])), 1e-3f) << "joint " << j << " frame " << f << ": the ankle hold moved a still ankle";
      const glm::vec3 point = pb[f * 24 + j] + rb[f * 24 + j] * below;
      EXPECT_LT(glm::length(flat(point) - flat(pb[j] + rb[j] * below)), 1e-3f) << "joint " << j << " frame " << f << ": the pivot moved";
      rolled = glm::length(flat(pb[f * 24 + j] - p0[f * 24 + j]));
    }
    EXPECT_NEAR(rolled, h * std::sin(glm::radians(20.0f)), 0.2f * h * std::sin(glm::radians(20.0f))) << "joint " << j;
  }
  // Bones keep their lengths.
  const Skeleton& s = in.GetSkeleton();
  for (int f = 0; f < kFrames; ++f)
    for (int j : {kLeftKnee, kLeftAnkle, kRightKnee, kRightAnkle})
      ASSERT_NEAR(Dist(pb[f * 24 + j], pb[f * 24 + s.parents[j]]), glm::length(s.rest_offsets_m[j]), 1e-4) << f;
}

TEST(FootLock, AFootTheBodyMovesAwayFromStepsInsteadOfTrailing) {
  // The body glides on at 0.8 m/s while the flags keep both feet planted (a
  // skating model's output), its knees bent as real stances are. Held for good, the feet would trail behind
  // stretched legs, lifted off the floor; instead each foot is let go where
  // the hold leaves the leg's reach and steps ahead, through the air, to a
  // new hold.
  const Clip in = Gliding(0.8f, 0.02f, 75, 0.8f);
  const std::vector<uint8_t> planted(75 * 4, 1);
  const FootLockResult r = LockFeet(in, 0, planted);
  EXPECT_LE(r.unreachable_frames, 2);
  const std::vector<glm::vec3> p = GlobalPositions(r.clip), g = GlobalPositions(in);
  const FootLockParams params;
  for (int leg : {kLeftFoot, kRightFoot}) {
    int held = 0, high = 0;
    float top = 0.0f;
    for (int f = 1; f < in.FrameCount(); ++f) {
      const glm::vec3 a = p[f * 24 + leg], b = p[(f - 1) * 24 + leg];
      held += std::hypot(a.x - b.x, a.z - b.z) < 1e-3f ? 1 : 0;
      const float up = a.y - g[f * 24 + leg].y;
      high += up > 0.05f ? 1 : 0;
      top = std::max(top, up);
    }
    EXPECT_GT(held, in.FrameCount() / 3) << "joint " << leg << ": the feet are held most of the time";
    EXPECT_LT(high, in.FrameCount() / 2) << "joint " << leg << ": the foot trails in the air";
    EXPECT_GT(top, 0.5f * params.step_height_m) << "joint " << leg << ": no step through the air";
    EXPECT_LT(top, 1.5f * params.step_height_m) << "joint " << leg;
    // Each foot ends ahead of where it began: it stepped along.
    EXPECT_GT(p[(in.FrameCount() - 1) * 24 + leg].x - p[leg].x, 0.5f) << "joint " << leg;
  }
  // Bones keep their lengths through the steps.
  const Skeleton& s = in.GetSkeleton();
  for (int f = 0; f < in.FrameCount(); ++f)
    for (int j : {kLeftKnee, kLeftAnkle, kRightKnee, kRightAnkle})
      ASSERT_NEAR(Dist(p[f * 24 + j], p[f * 24 + s.parents[j]]), glm::length(s.rest_offsets_m[j]), 1e-4) << f;
}

TEST(FootLock, ASwingToeSkimmingTheFloorIsLiftedClear) {
  // No contacts (the feet are in the air by the flags) but the toes glide
  // 2 cm over the floor at 3 m/s: GMD's skating. Lifted to the clearance
  // height, straight up, they no longer skate.
  const Clip fast = Gliding(3.0f, 0.02f, 30);
  const std::vector<uint8_t> none(30 * 4, 0);
  const Clip out = LockFeet(fast, 0, none).clip;
  const std::vector<glm::vec3> a = GlobalPositions(fast), b = GlobalPositions(out);
  const FootLockParams params;
  for (int f = 1; f < fast.FrameCount(); ++f)
    for (int j : {kLeftFoot, kRightFoot}) {
      EXPECT_GE(b[f * 24 + j].y, std::min(a[f * 24 + j].y, params.swing_clearance_m) - 1e-3f) << f;
      EXPECT_NEAR(b[f * 24 + j].x, a[f * 24 + j].x, 1e-3f) << f;
      EXPECT_NEAR(b[f * 24 + j].z, a[f * 24 + j].z, 1e-3f) << f;
    }
  EXPECT_GT(AnalyzeContacts(fast).stats.skating_ratio, 0.5f);
  EXPECT_EQ(AnalyzeContacts(out).stats.skating_ratio, 0.0f);
  // Slower than GMD's skating speed the toe is left as it is.
  const Clip slow = Gliding(0.3f, 0.02f, 30);
  const Clip kept = LockFeet(slow, 0, none).clip;
  for (int f = 0; f < slow.FrameCount(); ++f)
    for (int j = 0; j < 24; ++j) ASSERT_EQ(kept.Rotation(f, j), slow.Rotation(f, j)) << f;
}

TEST(FootLock, AFootFarFromTheEndContextStepsThereInsteadOfSkating) {
  // In-betweening: history 0-9, editable 10-19, end context from 20 on
  // standing 20 cm ahead; the flags keep both feet planted throughout (a
  // transition that shuffles its feet forward). Sliding evenly from the
  // hold to the end context slides at 0.3 m/s; the lock keeps the hold and
  // steps each foot there through the air, standing by frame 19.
  ClipData d = Gliding(0.0f, 0.02f, 30, 0.8f).Data();
  for (int f = 10; f < 30; ++f) d.root_translation_m[f].x += 0.2f * std::min(f - 10, 10) / 10.0f;
  const Clip in = Clip::Create(std::move(d));
  const std::vector<uint8_t> planted(30 * 4, 1);
  FootLockParams slide;
  slide.end_slide_limit_m = 10.0f;
  const Clip slid = LockFeet(in, 10, planted, slide, 20).clip;
  const FootLockParams params;
  const FootLockResult r = LockFeet(in, 10, planted, params, 20);
  EXPECT_EQ(r.unreachable_frames, 0);
  for (int f = 0; f < 30; ++f) {
    if (f >= 10 && f < 20) continue;
    for (int j = 0; j < 24; ++j) ASSERT_EQ(r.clip.Rotation(f, j), in.Rotation(f, j)) << f;
  }
  const std::vector<glm::vec3> p = GlobalPositions(r.clip), g = GlobalPositions(in);
  for (int toe : {kLeftFoot, kRightFoot}) {
    float top = 0.0f;
    for (int f = 10; f < 20; ++f) top = std::max(top, p[f * 24 + toe].y - g[f * 24 + toe].y);
    EXPECT_GT(top, 0.5f * params.step_height_m) << "joint " << toe << ": no step through the air";
    EXPECT_LT(Dist(p[19 * 24 + toe], p[20 * 24 + toe]), 0.01f) << "joint " << toe << ": not down where the end context is";
  }
  const SlidingStats before = AnalyzeContacts(slid.Slice(9, 12)).stats, after = AnalyzeContacts(r.clip.Slice(9, 12)).stats;
  EXPECT_GT(before.mean_sliding_cm_s, 20.0f);
  EXPECT_LT(after.mean_sliding_cm_s, 5.0f);
  EXPECT_EQ(after.skating_ratio, 0.0f);
  const SeamJump ji = MeasureSeam(Span<const glm::vec3>(g), 30, in.Fps(), 20);
  const SeamJump jo = MeasureSeam(Span<const glm::vec3>(p), 30, in.Fps(), 20);
  EXPECT_LT(jo.pos_cm, ji.pos_cm + 1.0) << "input " << ji.pos_cm << " cm, locked " << jo.pos_cm << " cm";
}

TEST(FootLock, AStepLiftsAToeBelowTheFloorClearOfIt) {
  // As the gliding test, but the generated toes 3 cm below the floor (a
  // model's foot through it): the steps must still carry each toe over the
  // floor, not drag it across (no GMD skating), and land it.
  const Clip in = Gliding(0.8f, -0.03f, 75, 0.8f);
  const std::vector<uint8_t> planted(75 * 4, 1);
  const Clip out = LockFeet(in, 0, planted).clip;
  EXPECT_EQ(AnalyzeContacts(out).stats.skating_ratio, 0.0f);
  const std::vector<glm::vec3> p = GlobalPositions(out);
  for (int toe : {kLeftFoot, kRightFoot})
    EXPECT_GT(p[(in.FrameCount() - 1) * 24 + toe].x - p[toe].x, 0.5f) << "joint " << toe << ": did not step along";
}

TEST(FootLock, AFootWaitingForItsEndStepStillStepsWhenTheBodyMovesAway) {
  // In-betweening: history 0-9, editable 10-49, the end context from 50 on.
  // The body glides 0.6 m ahead at 0.8 m/s (frames 10-32), then stands,
  // while the flags keep both feet planted. Each hold is too far from the
  // end context to slide to, so it waits for its end step; but the body
  // leaves the leg's reach before that step is due. The foot must be let go
  // and step along then (not trail behind a stretched leg), and still stand
  // where the end context holds it by the join.
  ClipData d = Gliding(0.0f, 0.02f, 60, 0.8f).Data();
  for (int f = 10; f < 60; ++f) d.root_translation_m[f].x += 0.8f * std::min(f - 10, 22) / 30.0f;
  const Clip in = Clip::Create(std::move(d));
  const std::vector<uint8_t> planted(60 * 4, 1);
  const FootLockResult r = LockFeet(in, 10, planted, {}, 50);
  EXPECT_LE(r.unreachable_frames, 2);
  const std::vector<glm::vec3> p = GlobalPositions(r.clip);
  for (int toe : {kLeftFoot, kRightFoot})
    EXPECT_LT(Dist(p[49 * 24 + toe], p[50 * 24 + toe]), 0.01f) << "joint " << toe << ": not down where the end context is";
  const SlidingStats st = AnalyzeContacts(r.clip.Slice(9, 42)).stats;
  EXPECT_LT(st.mean_sliding_cm_s, 5.0f);
  EXPECT_EQ(st.skating_ratio, 0.0f);
}

TEST(FootLock, AHoldIsLetGoBeforeTheLegRunsOut) {
  // The body glides on at 1 m/s while the flags keep both feet planted. Let
  // go only once the hold is out of reach, a foot starts its step from
  // where the leg can no longer reach it (3 such frames here); let go when
  // it will be out of reach on the next frame (the default lookahead), the
  // step is under way in time and no frame is out of reach.
  const Clip in = Gliding(1.0f, 0.02f, 75, 0.8f);
  const std::vector<uint8_t> planted(75 * 4, 1);
  const FootLockParams params;
  ASSERT_GE(params.release_lookahead_frames, 1);
  FootLockParams late = params;
  late.release_lookahead_frames = 0;
  EXPECT_GT(LockFeet(in, 0, planted, late).unreachable_frames, 0) << "the clip no longer shows the late release";
  const FootLockResult r = LockFeet(in, 0, planted, params);
  EXPECT_EQ(r.unreachable_frames, 0);
  // The feet are still held on a good share of the frames (steps, not a shuffle).
  const std::vector<glm::vec3> p = GlobalPositions(r.clip);
  for (int leg : {kLeftFoot, kRightFoot}) {
    int held = 0;
    for (int f = 1; f < in.FrameCount(); ++f) held += Dist(p[f * 24 + leg], p[(f - 1) * 24 + leg]) < 1e-3f ? 1 : 0;
    EXPECT_GT(held, in.FrameCount() / 4) << "joint " << leg;
  }
}

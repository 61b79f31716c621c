#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>

#include "motion/contacts.h"
#include "motion/transitions.h"
#include "motion/builtin_clip.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

using namespace ainb::motion;

namespace {
ClipData StillClip(int frames) {
  ClipData d;
  d.fps = 30.0f;
  d.skeleton = CanonicalSkeleton();
  d.root_translation_m.assign(frames, glm::vec3(0, 0.93f, 0));
  d.local_rotations.assign(static_cast<size_t>(frames) * kCanonicalJointCount, glm::quat(1, 0, 0, 0));
  return d;
}
}  // namespace

TEST(Skeleton, CanonicalIsSmplTopology) {
  const Skeleton& s = CanonicalSkeleton();
  ASSERT_EQ(s.JointCount(), 24);
  EXPECT_EQ(s.Validate(), "");
  EXPECT_EQ(s.names[kLeftHip], "left_hip");
  EXPECT_EQ(s.names[kRightHand], "right_hand");
  EXPECT_EQ(s.parents[kHead], kNeck);
  EXPECT_EQ(s.parents[kLeftShoulder], kLeftCollar);
  EXPECT_GT(s.rest_offsets_m[kLeftHip].x, 0.0f) << "left is +X when facing +Z";
  EXPECT_GT(s.rest_offsets_m[kLeftFoot].z, 0.0f) << "toes point forward (+Z)";
}

TEST(Clip, ValidationNamesTheProblem) {
  ClipData d = StillClip(3);
  EXPECT_EQ(Clip::Validate(d), "");
  d.local_rotations[5] = glm::quat(2, 0, 0, 0);
  EXPECT_NE(Clip::Validate(d).find("not a unit quaternion"), std::string::npos);
  d = StillClip(3);
  d.root_translation_m[1].x = std::nanf("");
  EXPECT_NE(Clip::Validate(d).find("frame 1"), std::string::npos);
  d = StillClip(3);
  d.local_rotations.pop_back();
  EXPECT_NE(Clip::Validate(d).find("does not match"), std::string::npos);
  d = StillClip(3);
  d.fps = 0.0f;
  EXPECT_NE(Clip::Validate(d).find("fps"), std::string::npos);
  d = StillClip(0);
  EXPECT_NE(Clip::Validate(d).find("no frames"), std::string::npos);
  d = StillClip(2);
  d.local_rotations[0] = glm::quat(std::nanf(""), 0, 0, 0);
  EXPECT_THROW(Clip::Create(d, "x.bvh"), Error);
  try {
    Clip::Create(d, "x.bvh");
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.bvh: ", 0), 0u);
  }
}

TEST(Kinematics, ForwardKinematicsHandComputed) {
  ClipData d = StillClip(1);
  // Rotate the left hip 90 deg about X: the leg points forward (+Z)... with
  // -90 (negative X rotation swings the leg forward).
  d.local_rotations[kLeftHip] = glm::angleAxis(-1.5707963f, glm::vec3(1, 0, 0));
  const Clip c = Clip::Create(d);
  const auto pos = GlobalPositions(c);
  const Skeleton& s = CanonicalSkeleton();
  const glm::vec3 hip = glm::vec3(0, 0.93f, 0) + s.rest_offsets_m[kLeftHip];
  EXPECT_LT(glm::length(pos[kLeftHip] - hip), 1e-6f);
  const glm::vec3 knee = hip + glm::vec3(0, 0, 0.39f);
  EXPECT_LT(glm::length(pos[kLeftKnee] - knee), 1e-5f);
  // The FK job refuses inconsistent sizes and writes nothing.
  std::vector<glm::vec3> out(3, glm::vec3(7.0f));
  ForwardKinematicsJob job;
  job.skeleton = &s;
  job.local_rotations = c.FrameRotations(0);
  job.global_positions_m = out;
  EXPECT_FALSE(job.Validate());
  EXPECT_FALSE(job.Run());
  EXPECT_EQ(out[0], glm::vec3(7.0f));
}

TEST(Kinematics, HeadingSpeedAndCanonicalize) {
  const Clip walk = MakeBuiltinWalk();
  EXPECT_NEAR(TotalHeadingChangeRad(walk) * 57.29578f, 90.0f, 5.0f);
  const float speed = MeanRootSpeedMS(walk);
  EXPECT_GT(speed, 0.8f);
  EXPECT_LT(speed, 2.0f);
  const Clip c = Canonicalize(walk, 100);
  EXPECT_NEAR(RootHeadingRad(c, 100), 0.0f, 1e-5f);
  EXPECT_NEAR(c.RootTranslation(100).x, 0.0f, 1e-5f);
  EXPECT_NEAR(c.RootTranslation(100).z, 0.0f, 1e-5f);
  EXPECT_NEAR(c.RootTranslation(100).y, walk.RootTranslation(100).y, 1e-6f);
  // Rigid: distances between frames are kept.
  EXPECT_NEAR(glm::length(c.RootTranslation(0) - c.RootTranslation(180)),
              glm::length(walk.RootTranslation(0) - walk.RootTranslation(180)), 1e-4f);
  EXPECT_THROW(Canonicalize(walk, 1000), Error);
}

TEST(Kinematics, LegLengthAndRootScale) {
  // The canonical legs hang 0.08 + 0.39 + 0.38 m below the root; the shared
  // mocap's 0.8226 m. Motion the models made for the latter, carried by the
  // former, has its root scaled by their ratio (exactly 1 for the same legs).
  EXPECT_NEAR(RestAnkleDropM(CanonicalSkeleton()), 0.85f, 1e-6);
  EXPECT_NEAR(LegScaleFromSharedMocap(CanonicalSkeleton()), 0.85f / kSharedMocapAnkleDropM, 1e-6);
  Skeleton shared = CanonicalSkeleton();
  for (int j : {kLeftKnee, kRightKnee}) shared.rest_offsets_m[j].y += 0.85f - kSharedMocapAnkleDropM - 0.0002f;
  EXPECT_EQ(LegScaleFromSharedMocap(shared), 1.0f);
  const Clip walk = MakeBuiltinWalk().Slice(0, 5);
  const Clip scaled = ScaleRootTranslation(walk, 1.5f);
  for (int f = 0; f < 5; ++f) {
    EXPECT_NEAR(glm::length(scaled.RootTranslation(f) - 1.5f * walk.RootTranslation(f)), 0.0f, 1e-6);
    for (int j = 0; j < 24; ++j) EXPECT_EQ(scaled.Rotation(f, j), walk.Rotation(f, j));
  }
  EXPECT_THROW(ScaleRootTranslation(walk, 0.0f), Error);
}

TEST(Kinematics, RootJitterIsTheRootsDeviationFromItsFiveFrameMean) {
  ClipData d = StillClip(30);
  for (int f = 0; f < 30; ++f) d.root_translation_m[f] = glm::vec3(0.04f * f, 0.9f, -0.02f * f);  // constant velocity
  EXPECT_NEAR(RootJitterM(Clip::Create(d)), 0.0, 1e-6);
  // +-1 cm flipping every frame about that path: 0.8 cm (the 5-frame mean keeps a fifth of it).
  for (int f = 0; f < 30; ++f) d.root_translation_m[f].y += (f % 2 ? 0.01f : -0.01f);
  EXPECT_NEAR(RootJitterM(Clip::Create(d)), 0.008, 1e-6);
  EXPECT_EQ(RootJitterM(Clip::Create(StillClip(4))), 0.0) << "too short to have a 5-frame mean";
}

TEST(Kinematics, ResampleKeepsDurationAndInterpolates) {
  ClipData d = StillClip(31);
  for (int f = 0; f < 31; ++f) {
    d.root_translation_m[f].x = f * 0.1f;
    d.local_rotations[static_cast<size_t>(f) * kCanonicalJointCount] = QuatFromYaw(f * 0.02f);
  }
  const Clip c = Clip::Create(d);
  const Clip r = Resample(c, 60.0f);
  EXPECT_EQ(r.FrameCount(), 61);
  EXPECT_NEAR(r.DurationS(), c.DurationS(), 1e-5f);
  EXPECT_NEAR(r.RootTranslation(1).x, 0.05f, 1e-5f);
  EXPECT_NEAR(RootHeadingRad(r, 3), 0.03f, 1e-5f);
  const Clip down = Resample(c, 15.0f);
  EXPECT_EQ(down.FrameCount(), 16);
  EXPECT_NEAR(down.RootTranslation(15).x, 3.0f, 1e-5f);
}

TEST(BuiltinClip, DeterministicWalkWithPlantedFeet) {
  const Clip a = MakeBuiltinWalk(), b = MakeBuiltinWalk();
  ASSERT_EQ(a.FrameCount(), 181);
  for (int f = 0; f < a.FrameCount(); f += 17) EXPECT_EQ(a.RootTranslation(f), b.RootTranslation(f));
  const auto pos = GlobalPositions(a);
  float lowest = 1e9f;
  for (int f = 0; f < a.FrameCount(); ++f)
    for (int j : {kLeftFoot, kRightFoot}) lowest = std::min(lowest, pos[f * 24 + j].y);
  EXPECT_GT(lowest, 0.0f);
  EXPECT_LT(lowest, 0.06f);
}

#include "motion/join.h"

TEST(Join, SpreadsBothGapsOverTheTransition) {
  const Clip walk = MakeBuiltinWalk();
  const Clip before = walk.Slice(0, 20), truth = walk.Slice(20, 30), after = walk.Slice(50, 20);
  // A generated transition that is right but shifted 0.3 m and yawed.
  const Clip shifted = TransformClip(truth, 0.0f, glm::vec3(0.3f, 0.0f, -0.2f));
  JoinGaps gaps;
  const Clip fixed = JoinTransition(shifted, before, after, &gaps);
  EXPECT_GT(gaps.start_m, 0.3f);
  EXPECT_GT(gaps.end_m, 0.3f);
  // Both joins now step like the motion itself.
  const float step_in = glm::length(fixed.RootTranslation(0) - before.RootTranslation(19));
  const float step_out = glm::length(after.RootTranslation(0) - fixed.RootTranslation(29));
  const float own = glm::length(walk.RootTranslation(21) - walk.RootTranslation(20));
  EXPECT_LT(step_in, 2.0f * own + 1e-3f);
  EXPECT_LT(step_out, 2.0f * own + 1e-3f);
  // A transition that already fits is left nearly alone (only the
  // one-frame extrapolation error of a walk's uneven root speed remains).
  JoinGaps none;
  const Clip same = JoinTransition(truth, before, after, &none);
  EXPECT_LT(none.start_m, 0.05f);
  EXPECT_LT(glm::length(same.RootTranslation(15) - truth.RootTranslation(15)), 0.08f);
  EXPECT_THROW(JoinTransition(truth.Slice(0, 1), before, after), Error);
}

TEST(Kinematics, ResampleRefusesAnAbsurdFrameRate) {
  // 19 frames with a frame time of 100000 s (a hostile BVH): resampled to
  // 30 fps that would be 54 million frames (~21 GB); refused by name.
  ClipData d = MakeBuiltinWalk().Slice(0, 19).Data();
  d.fps = 1e-5f;
  const Clip slow = Clip::Create(std::move(d));
  try {
    Resample(slow, 30.0f);
    FAIL() << "resampled";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("frame time"), std::string::npos) << e.what();
  }
  EXPECT_EQ(Resample(MakeBuiltinWalk(), 60.0f).Fps(), 60.0f);
}

// Pose and root stay consistent across both joins: a joined transition
// continues the history and leads into the target with position and
// velocity jumps (root + feet) close to the real walk's own at those frames.
TEST(Join, SeamsContinuePoseAndRootAtTheirOwnVelocity) {
  const Clip walk = MakeBuiltinWalk();
  const Clip before = walk.Slice(0, 20), truth = walk.Slice(20, 30), after = walk.Slice(50, 20);
  auto seams = [&](const Clip& transition) {
    const Clip all = ConcatClips({&before, &transition, &after}, "joined");
    const std::vector<glm::vec3> g = GlobalPositions(all);
    return std::make_pair(MeasureSeam(Span<const glm::vec3>(g), all.FrameCount(), all.Fps(), 20),
                          MeasureSeam(Span<const glm::vec3>(g), all.FrameCount(), all.Fps(), 50));
  };
  const auto real = seams(truth);
  // A transition in the wrong gait phase (6 frames late), shifted and yawed.
  const Clip wrong = TransformClip(walk.Slice(26, 30), 0.2f, glm::vec3(0.3f, 0.0f, -0.2f));
  for (const Clip* t : {&truth, &wrong}) {
    const auto got = seams(JoinTransition(*t, before, after));
    std::printf("seams: in %.2f cm %.1f cm/s, out %.2f cm %.1f cm/s (real walk %.2f %.1f / %.2f %.1f)\n", got.first.pos_cm,
                got.first.vel_cm_s, got.second.pos_cm, got.second.vel_cm_s, real.first.pos_cm, real.first.vel_cm_s,
                real.second.pos_cm, real.second.vel_cm_s);
    // Positions continue at the neighbours' velocity: no jump beyond the
    // real walk's own deviation from constant velocity (pinning the pose to
    // the history's last frame, as the first join did, froze the body for a
    // frame: a 3.2 cm jump on the way in where the real walk has 1.4).
    EXPECT_LT(got.first.pos_cm, std::max(1.0, real.first.pos_cm));
    EXPECT_LT(got.second.pos_cm, real.second.pos_cm + 1.0);
    if (t == &truth) {  // a transition in the right phase keeps the walk's velocities too
      EXPECT_NEAR(got.first.vel_cm_s, real.first.vel_cm_s, 10.0);
      EXPECT_NEAR(got.second.vel_cm_s, real.second.vel_cm_s, 10.0);
    }
  }
}

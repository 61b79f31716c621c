// Pivot-turn warping (motion/turn_warp.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/skeleton.h"
#include "motion/turn_warp.h"
#include "test_support.h"
#include "warp_test_support.h"

using namespace ainb::motion;

namespace {

constexpr float kDeg = 3.14159265f / 180.0f;

Clip StraightWalk() { return ainb::test::StraightWalk(3.0f); }

using ainb::test::SlidingCmS;

// The same heading schedule turned about the root instead of the planted
// foot (what turning a clip in place does): the reference the warp beats.
Clip TurnedAboutRoot(const Clip& clip, const std::vector<float>& heading) {
  ClipData d = clip.Data();
  glm::vec3 at = clip.RootTranslation(0);
  for (int f = 1; f < clip.FrameCount(); ++f) {
    at += QuatFromYaw(heading[f]) * (clip.RootTranslation(f) - clip.RootTranslation(f - 1));
    d.root_translation_m[f] = at;
    d.local_rotations[static_cast<size_t>(f) * clip.JointCount()] =
        glm::normalize(QuatFromYaw(heading[f]) * clip.Rotation(f, 0));
  }
  return Clip::Create(std::move(d));
}

}  // namespace

TEST(TurnWarp, AddsTheTurnOverTheRangeAndKeepsTheRestRigid) {
  const Clip walk = StraightWalk();
  const int first = 20, count = 40, n = walk.FrameCount();
  for (float turn_deg : {150.0f, -90.0f}) {
    const TurnWarpResult r = WarpTurn(walk, first, count, turn_deg * kDeg);
    ASSERT_TRUE(r.warped);
    ASSERT_EQ(r.clip.FrameCount(), n);
    ASSERT_EQ(static_cast<int>(r.added_heading_rad.size()), n);
    // Frames before the range are the input's, bit for bit.
    for (int f = 0; f < first; ++f) {
      EXPECT_EQ(r.clip.RootTranslation(f), walk.RootTranslation(f)) << f;
      EXPECT_EQ(r.added_heading_rad[f], 0.0f);
    }
    // The whole turn is added by the range's end; the headings move monotonically.
    const float change = WrapAngle(RootHeadingRad(r.clip, first + count) - RootHeadingRad(walk, first + count));
    EXPECT_NEAR(change, turn_deg * kDeg, 1e-3f) << turn_deg;
    for (int f = first; f < n; ++f) {
      EXPECT_GE(std::fabs(r.added_heading_rad[f]) + 1e-6f, std::fabs(r.added_heading_rad[f - 1]));
      if (f >= first + count) {
        EXPECT_NEAR(r.added_heading_rad[f], turn_deg * kDeg, 1e-5f);
      }
    }
    // After the range the clip moves rigidly: root steps keep their length.
    for (int f = first + count + 1; f < n; ++f)
      EXPECT_NEAR(glm::length(r.clip.RootTranslation(f) - r.clip.RootTranslation(f - 1)),
                  glm::length(walk.RootTranslation(f) - walk.RootTranslation(f - 1)), 1e-5f);
    // Only the root moves: every other local rotation is kept, so no bone length changes.
    for (int f = 0; f < n; ++f)
      for (int j = 1; j < walk.JointCount(); ++j) ASSERT_EQ(r.clip.Rotation(f, j), walk.Rotation(f, j));
  }
}

TEST(TurnWarp, ThePlantedFootKeepsItsPlaceWhereTurningInPlaceSlides) {
  const Clip walk = StraightWalk();
  const int first = 20, count = 40;
  const float before = SlidingCmS(walk, first, first + count);
  const TurnWarpResult r = WarpTurn(walk, first, count, 150.0f * kDeg);
  ASSERT_TRUE(r.warped);
  const float warped = SlidingCmS(r.clip, first, first + count);
  const float about_root = SlidingCmS(TurnedAboutRoot(walk, r.added_heading_rad), first, first + count);
  std::printf("straight walk, 150 deg over %d frames: sliding %.1f cm/s (input %.1f, turned about the root %.1f)\n", count,
              warped, before, about_root);
  EXPECT_LT(warped - before, 0.4f * (about_root - before));
  // Frames with one foot joint down turn about it: that joint does not move at all.
  const std::vector<glm::vec3> g = GlobalPositions(walk), gw = GlobalPositions(r.clip);
  const ContactAnalysis a = AnalyzeContacts(g, walk.FrameCount(), walk.Fps());
  int exact = 0;
  for (int f = first; f < first + count; ++f) {
    for (int foot = 0; foot < 2; ++foot) {
      const int ankle = foot ? kRightAnkleSlot : kLeftAnkleSlot, toe = foot ? kRightToeSlot : kLeftToeSlot;
      const int other_ankle = foot ? kLeftAnkleSlot : kRightAnkleSlot, other_toe = foot ? kLeftToeSlot : kRightToeSlot;
      auto down = [&](int slot) { return a.contact[f * kFootSlotCount + slot] != 0; };
      if (down(other_ankle) || down(other_toe) || down(ankle) == down(toe)) continue;
      const int slot = down(ankle) ? ankle : toe, j = FootSlotJoint(slot), J = walk.JointCount();
      // The joint's step from the previous frame is the input's, turned.
      const glm::vec3 step = gw[f * J + j] - gw[(f - 1) * J + j];
      const glm::vec3 expect = QuatFromYaw(r.added_heading_rad[f - 1]) * (g[f * J + j] - g[(f - 1) * J + j]);
      EXPECT_NEAR(glm::length(step - expect), 0.0f, 1e-4f) << "frame " << f;
      ++exact;
    }
  }
  EXPECT_GT(exact, 0);
}

TEST(TurnWarp, StandingOnBothFeetCannotTurnAndBadInputsAreRefused) {
  ClipData d;
  d.skeleton = CanonicalSkeleton();
  for (int f = 0; f < 10; ++f) d.root_translation_m.push_back(d.skeleton.rest_offsets_m[0]);
  d.local_rotations.assign(10 * d.skeleton.JointCount(), glm::quat(1, 0, 0, 0));
  const Clip stand = Clip::Create(d);
  const TurnWarpResult r = WarpTurn(stand, 2, 6, 1.0f);
  EXPECT_FALSE(r.warped) << "a rest pose stands on both feet: nothing to turn about";
  EXPECT_EQ(r.clip.RootTranslation(5), stand.RootTranslation(5));
  const Clip walk = StraightWalk();
  EXPECT_THROW(WarpTurn(walk, -1, 5, 1.0f), Error);
  EXPECT_THROW(WarpTurn(walk, 0, 0, 1.0f), Error);
  EXPECT_THROW(WarpTurn(walk, walk.FrameCount() - 2, 5, 1.0f), Error);
  EXPECT_THROW(WarpTurn(walk, 0, 5, std::nanf("")), Error);
  EXPECT_THROW(WarpTurn(walk, 0, 5, 4.0f), Error);
}

// On real gait windows of the train split, warped by turns up to 180
// degrees over their 40 transition frames: the planted feet slide far less
// than turning the same windows about the root would make them.
TEST(TurnWarp, RealGaitWindowsTurnWithoutMuchSliding) {
  AINB_REQUIRE_SHARED_DATA(root);
  const Dataset data = ainb::test::LoadSharedData(root);
  std::mt19937 rng(3);
  const std::vector<ClipWindow> windows = ainb::test::SomeTrainGaitWindows(data, 40, rng);
  std::uniform_real_distribution<float> turn(90.0f, 180.0f);
  double input = 0.0, warped = 0.0, about_root = 0.0;
  int n = 0;
  for (const ClipWindow& w : windows) {
    const Clip clip = data.clips[w.clip_index].clip.Slice(w.first, w.length);
    const float t = (n % 2 ? 1.0f : -1.0f) * turn(rng) * kDeg;
    const TurnWarpResult r = WarpTurn(clip, 5, 40, t);
    if (!r.warped) continue;
    input += SlidingCmS(clip, 5, 45);
    warped += SlidingCmS(r.clip, 5, 45);
    about_root += SlidingCmS(TurnedAboutRoot(clip, r.added_heading_rad), 5, 45);
    ++n;
  }
  ASSERT_GT(n, 200);
  input /= n, warped /= n, about_root /= n;
  std::printf("%d train windows turned 90-180 deg over 40 frames: sliding %.1f cm/s (input %.1f, turned about the root %.1f)\n",
              n, warped, input, about_root);
  EXPECT_LT(warped - input, 0.5 * (about_root - input));
}

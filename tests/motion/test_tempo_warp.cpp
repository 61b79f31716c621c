// Tempo warping (motion/tempo_warp.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/tempo_warp.h"
#include "test_support.h"
#include "warp_test_support.h"

using namespace ainb::motion;

namespace {

Clip StraightWalk() { return ainb::test::StraightWalk(4.0f); }

using ainb::test::SlidingCmS;

// A rest pose gliding along +Z at 4 cm per frame.
Clip Glide(int frames) {
  ClipData d;
  d.skeleton = CanonicalSkeleton();
  for (int f = 0; f < frames; ++f) d.root_translation_m.push_back(d.skeleton.rest_offsets_m[0] + glm::vec3(0.0f, 0.0f, 0.04f * f));
  d.local_rotations.assign(static_cast<size_t>(frames) * d.skeleton.JointCount(), glm::quat(1, 0, 0, 0));
  return Clip::Create(d);
}

float GroundDistance(const Clip& c, int a, int b) {
  const glm::vec3 d = c.RootTranslation(b) - c.RootTranslation(a);
  return std::hypot(d.x, d.z);
}

}  // namespace

TEST(TempoWarp, ResamplesTheStretchAndKeepsTheFramesAroundIt) {
  const Clip walk = StraightWalk();
  const int first = 20, count = 40, n = walk.FrameCount();
  for (int span : {30, 40, 50}) {
    const Clip r = WarpTempo(walk, first, count, span);
    ASSERT_EQ(r.FrameCount(), n - span + count) << span;
    // Before the stretch, and from its end on, the input's frames bit for bit.
    for (int f = 0; f < first; ++f) ASSERT_EQ(r.RootTranslation(f), walk.RootTranslation(f));
    for (int f = first + span; f < n; ++f) {
      ASSERT_EQ(r.RootTranslation(f - span + count), walk.RootTranslation(f)) << span;
      for (int j = 0; j < walk.JointCount(); ++j) ASSERT_EQ(r.Rotation(f - span + count, j), walk.Rotation(f, j));
    }
    // The transition covers the stretch's ground in `count` frames.
    EXPECT_NEAR(GroundDistance(r, first - 1, first + count), GroundDistance(walk, first - 1, first + span), 1e-4f);
    if (span == count) {
      for (int f = 0; f < n; ++f) ASSERT_NEAR(glm::length(r.RootTranslation(f) - walk.RootTranslation(f)), 0.0f, 1e-5f);
    }
  }
}

TEST(TempoWarp, TimeRunsForwardAtTheRealSpeedAtBothEnds) {
  // The re-timed root is the time map itself.
  const Clip glide = Glide(80);
  const int first = 10, count = 40;
  for (int span : {14, 30, 50, 60}) {
    const Clip r = WarpTempo(glide, first, count, span);
    for (int f = first; f <= first + count; ++f) EXPECT_GT(r.RootTranslation(f).z, r.RootTranslation(f - 1).z) << span << " " << f;
    // The time map's slope is 1 at both ends (a frame's step of 4 cm), span / count on average.
    EXPECT_NEAR(r.RootTranslation(first).z - r.RootTranslation(first - 1).z, 0.04f, 0.004f) << span;
    EXPECT_NEAR(r.RootTranslation(first + count).z - r.RootTranslation(first + count - 1).z, 0.04f, 0.004f) << span;
    EXPECT_NEAR(r.RootTranslation(first + count).z - r.RootTranslation(first - 1).z, 0.04f * (span + 1), 1e-4f) << span;
  }
}

TEST(TempoWarp, PlantedFeetStayPlantedAtAnotherTempo) {
  const Clip walk = StraightWalk();
  const int first = 20, count = 40;
  const float input = SlidingCmS(walk, first, first + count);
  for (int span : {30, 50}) {
    const Clip r = WarpTempo(walk, first, count, span);
    const float warped = SlidingCmS(r, first, first + count);
    std::printf("built-in walk, %d frames re-timed from %d: sliding %.2f cm/s (input %.2f)\n", count, span, warped, input);
    EXPECT_LT(warped, input + 1.5f) << span;
  }
}

TEST(TempoWarp, BadInputsAreRefused) {
  const Clip walk = StraightWalk();
  const int n = walk.FrameCount();
  EXPECT_THROW(WarpTempo(walk, 0, 10, 10), Error);       // no frame before the stretch
  EXPECT_THROW(WarpTempo(walk, 5, 0, 10), Error);        // nothing to make
  EXPECT_THROW(WarpTempo(walk, 5, 10, 0), Error);        // nothing to sample
  EXPECT_THROW(WarpTempo(walk, 5, 10, n - 5), Error);    // no frame after the stretch
  EXPECT_THROW(WarpTempo(walk, 5, 40, 12), Error);       // time would run backwards
  EXPECT_NO_THROW(WarpTempo(walk, 5, 40, 14));
}

// On real gait windows of the train split re-timed by up to a quarter
// either way, the planted feet slide about as much as in the input.
TEST(TempoWarp, RealGaitWindowsKeepTheirFeetAtAnotherTempo) {
  AINB_REQUIRE_SHARED_DATA(root);
  const Dataset data = ainb::test::LoadSharedData(root);
  std::mt19937 rng(5);
  const std::vector<ClipWindow> windows = ainb::test::SomeTrainGaitWindows(data, 50, rng);
  std::uniform_int_distribution<int> span(30, 50);
  double input = 0.0, warped = 0.0;
  int n = 0;
  for (const ClipWindow& w : windows) {
    const int s = span(rng);
    const Clip clip = data.clips[w.clip_index].clip.Slice(w.first, 5 + s + 5);
    input += SlidingCmS(clip, 5, 5 + s);
    warped += SlidingCmS(WarpTempo(clip, 5, 40, s), 5, 45);
    ++n;
  }
  ASSERT_GT(n, 200);
  input /= n, warped /= n;
  std::printf("%d train windows re-timed from 30-50 frames into 40: sliding %.1f cm/s (input %.1f)\n", n, warped, input);
  EXPECT_LT(warped, input * 1.25 + 1.0);
}

TEST(SlowToStop, KeepsTheFramesBeforeAndSlowsToTheEndRate) {
  // The slowed root is the time map itself.
  const Clip glide = Glide(60);
  const int first = 5, count = 40;
  for (float rate : {kMinStopRate, 0.25f, 1.0f}) {
    const Clip r = SlowToStop(glide, first, count, rate);
    ASSERT_EQ(r.FrameCount(), glide.FrameCount());
    for (int f = 0; f < first; ++f) ASSERT_EQ(r.RootTranslation(f), glide.RootTranslation(f));
    // At the real speed at the start join, slowing without stopping.
    EXPECT_NEAR(r.RootTranslation(first).z - r.RootTranslation(first - 1).z, 0.04f, 0.002f) << rate;
    for (int f = first; f < r.FrameCount(); ++f) {
      const float step = r.RootTranslation(f).z - r.RootTranslation(f - 1).z;
      ASSERT_GT(step, 0.0f) << rate << " " << f;
      ASSERT_LE(step, r.RootTranslation(f - 1).z - r.RootTranslation(f - 2).z + 1e-5f) << rate << " " << f;
    }
    // From the transition's end on, at the end rate.
    for (int f = first + count + 1; f < r.FrameCount(); ++f)
      EXPECT_NEAR(r.RootTranslation(f).z - r.RootTranslation(f - 1).z, 0.04f * rate, 1e-4f) << rate << " " << f;
    // The transition covers (count + 1) (1 + rate) / 2 real frames.
    EXPECT_NEAR(r.RootTranslation(first + count).z - r.RootTranslation(first - 1).z, 0.04f * (count + 1) * (1.0f + rate) / 2.0f, 1e-4f);
  }
  // Rate 1 is the clip itself.
  const Clip same = SlowToStop(glide, first, count, 1.0f);
  for (int f = 0; f < glide.FrameCount(); ++f) ASSERT_NEAR(glm::length(same.RootTranslation(f) - glide.RootTranslation(f)), 0.0f, 1e-5f);
}

TEST(SlowToStop, BadInputsAreRefused) {
  const Clip walk = StraightWalk();
  const int n = walk.FrameCount();
  EXPECT_THROW(SlowToStop(walk, 0, 10, 0.1f), Error);                  // no frame before
  EXPECT_THROW(SlowToStop(walk, 5, 0, 0.1f), Error);                   // nothing to slow
  EXPECT_THROW(SlowToStop(walk, 5, n - 5, 0.1f), Error);               // no frame after
  EXPECT_THROW(SlowToStop(walk, 5, 10, kMinStopRate * 0.5f), Error);   // too slow
  EXPECT_THROW(SlowToStop(walk, 5, 10, 1.5f), Error);                  // faster is WarpTempo's
  EXPECT_THROW(SlowToStop(walk, 5, 10, NAN), Error);
  EXPECT_NO_THROW(SlowToStop(walk, 5, n - 6, kMinStopRate));
}

// Real gait windows of the train split slowed to a stop keep their planted
// feet, and end slow.
TEST(SlowToStop, RealGaitWindowsStopWithoutSliding) {
  AINB_REQUIRE_SHARED_DATA(root);
  const Dataset data = ainb::test::LoadSharedData(root);
  std::mt19937 rng(6);
  const std::vector<ClipWindow> windows = ainb::test::SomeTrainGaitWindows(data, 40, rng);
  std::uniform_real_distribution<float> rate(kMinStopRate, 0.25f);
  double input = 0.0, slowed = 0.0, start_speed = 0.0, end_speed = 0.0;
  int n = 0;
  for (const ClipWindow& w : windows) {
    const Clip clip = data.clips[w.clip_index].clip.Slice(w.first, w.length);
    const Clip r = SlowToStop(clip, 5, 40, rate(rng));
    input += SlidingCmS(clip, 5, 45);
    slowed += SlidingCmS(r, 5, 49);
    start_speed += MeanRootSpeedMS(clip, 0, 4);
    end_speed += MeanRootSpeedMS(r, 45, 49);
    ++n;
  }
  ASSERT_GT(n, 200);
  input /= n, slowed /= n, start_speed /= n, end_speed /= n;
  std::printf("%d train windows slowed to a stop over 40 frames: sliding %.1f cm/s (input %.1f), root %.2f -> %.2f m/s\n", n, slowed,
              input, start_speed, end_speed);
  EXPECT_LT(slowed, input * 1.25 + 1.0);
  EXPECT_LT(end_speed, 0.25 * start_speed);
}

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
  // A rest pose gliding along +Z at 4 cm per frame: the re-timed root is
  // the time map itself.
  ClipData d;
  d.skeleton = CanonicalSkeleton();
  for (int f = 0; f < 80; ++f) d.root_translation_m.push_back(d.skeleton.rest_offsets_m[0] + glm::vec3(0.0f, 0.0f, 0.04f * f));
  d.local_rotations.assign(80 * d.skeleton.JointCount(), glm::quat(1, 0, 0, 0));
  const Clip glide = Clip::Create(d);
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
  DatasetOptions o;
  o.root = root;
  const Dataset data = LoadDataset(o);
  std::vector<ClipWindow> windows = InbetweenWindows(data, Split::kTrain, 5, 50, 5, 40);
  std::mt19937 rng(5);
  std::shuffle(windows.begin(), windows.end(), rng);
  windows.resize(std::min<size_t>(windows.size(), 300));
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

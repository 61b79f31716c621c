// Target placement and its inverse (motion/placement.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <vector>

#include "motion/builtin_clip.h"
#include "motion/dataset.h"
#include "motion/kinematics.h"
#include "motion/placement.h"
#include "motion/rotation.h"
#include "test_support.h"

using namespace ainb::motion;

TEST(Placement, DefaultDistanceIsTheGaitOverTheTransition) {
  EXPECT_FLOAT_EQ(DefaultPlacementDistanceM(Gait::kWalk, 40, 0.0f), 1.2f * 41.0f / 30.0f);
  EXPECT_FLOAT_EQ(DefaultPlacementDistanceM(Gait::kRun, 20, 0.0f), 3.6f * 21.0f / 30.0f);
  EXPECT_FLOAT_EQ(DefaultPlacementDistanceM(Gait::kStep, 40, 0.0f, {}, 60.0f), 0.6f * 41.0f / 60.0f);
  EXPECT_FLOAT_EQ(GaitSpeedMS(Gait::kJog), 2.4f);
  // Turning, the same path length covers less ground: 2 / pi of it at 180
  // degrees, either way round.
  const float path = 1.2f * 41.0f / 30.0f;
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kWalk, 40, 180.0f), path * 2.0f / 3.14159265f, 1e-5f);
  EXPECT_FLOAT_EQ(DefaultPlacementDistanceM(Gait::kWalk, 40, -90.0f), DefaultPlacementDistanceM(Gait::kWalk, 40, 90.0f));
  EXPECT_LT(DefaultPlacementDistanceM(Gait::kWalk, 40, 90.0f), path);
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kWalk, 40, 1e-4f), path, 1e-5f);
}

TEST(Placement, DefaultDistanceRampsFromTheHistorysSpeedToTheTargets) {
  const float path = 1.2f * 41.0f / 30.0f;
  // Both ends at the gait's speed, or not known: the gait's speed throughout.
  EXPECT_FLOAT_EQ(DefaultPlacementDistanceM(Gait::kWalk, 40, 0.0f, {1.2f, 1.2f}), path);
  EXPECT_FLOAT_EQ(DefaultPlacementDistanceM(Gait::kWalk, 40, 0.0f, {NAN, 1.2f}), path);
  // From standing to standing: the floor, a third of the gait's speed.
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kWalk, 40, 0.0f, {0.0f, 0.0f}), path / 3.0f, 1e-6f);
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kJog, 40, 0.0f, {0.1f, 0.0f}), 0.8f * 41.0f / 30.0f, 1e-5f);
  // A run slowing to a standing target: the ramp's mean, (3.6 + 0) / 2,
  // whatever the gait.
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kWalk, 40, 0.0f, {3.6f, 0.0f}), 1.8f * 41.0f / 30.0f, 1e-5f);
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kStep, 40, 0.0f, {0.0f, 3.6f}), 1.8f * 41.0f / 30.0f, 1e-5f);
  // The turn's chord applies to that path as to any.
  EXPECT_NEAR(DefaultPlacementDistanceM(Gait::kWalk, 40, 180.0f, {0.6f, 0.4f}), 0.5f * 41.0f / 30.0f * 2.0f / 3.14159265f, 1e-5f);
}

// On real T40 windows of the train split, the distance the rule gives for
// their own end speeds and heading change, against where the performer got:
// about right where the body slows down, keeps its speed or speeds up.
TEST(Placement, DefaultDistanceMatchesRealWindowsThatSlowOrKeepTheirSpeed) {
  AINB_REQUIRE_SHARED_DATA(root);
  DatasetOptions o;
  o.root = root;
  const Dataset data = LoadDataset(o);
  const int t_s = 5, t_b = 40, t_e = 5;
  std::vector<double> slowing, others, slowing_before, others_before;
  for (const ClipWindow& w : InbetweenWindows(data, Split::kTrain, t_s, t_b, t_e, 5)) {
    const DatasetClip& dc = data.clips[w.clip_index];
    const Clip c = dc.clip.Slice(w.first, w.length);
    const PlacementSpeeds ends = TransitionEndSpeeds(c, t_s - 1, c.Slice(t_s + t_b, t_e));
    const float turn = WrapAngle(RootHeadingRad(c, t_s + t_b) - RootHeadingRad(c, t_s - 1)) * 57.2957795f;
    const float rule = DefaultPlacementDistanceM(*dc.gait, t_b, turn, ends);
    const glm::vec3 d = c.RootTranslation(t_s + t_b) - c.RootTranslation(t_s - 1);
    if (!(rule > 0.05f)) continue;
    const double ratio = std::hypot(d.x, d.z) / rule;
    // The rule before (session 18): the Bezier profile through the gait's speed.
    const float g = GaitSpeedMS(*dc.gait);
    const double mean_now = std::max(0.5f * (ends.history_m_s + ends.target_m_s), g / 3.0f);
    const double before = ratio * mean_now / ((ends.history_m_s + g + ends.target_m_s) / 3.0);
    const bool slows = ends.target_m_s < 0.5f * ends.history_m_s;
    (slows ? slowing : others).push_back(ratio);
    (slows ? slowing_before : others_before).push_back(before);
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  ASSERT_GT(slowing.size(), 30u);
  ASSERT_GT(others.size(), 1000u);
  std::printf("train T40 windows, real / default distance (median): slowing to below half %.2f (%zu windows; the rule before %.2f), "
              "others %.2f (%zu; before %.2f)\n", median(slowing), slowing.size(), median(slowing_before), median(others), others.size(),
              median(others_before));
  EXPECT_NEAR(median(slowing), 1.0, 0.1);
  EXPECT_NEAR(median(others), 1.0, 0.1);
}

TEST(Placement, EndSpeedsAreTheRootsGroundSpeedOverTheContextFrames) {
  // A root whose ground speed steps from 1 to 2 m/s at frame 20 (and moves
  // up and down, which does not count).
  ClipData d = MakeBuiltinWalk().Slice(0, 40).Data();
  float x = 0.0f;
  for (size_t f = 0; f < d.root_translation_m.size(); ++f) {
    d.root_translation_m[f] = glm::vec3(x, 0.9f + 0.05f * (f % 2), 0.0f);
    x += (f < 20 ? 1.0f : 2.0f) / d.fps;
  }
  const Clip c = Clip::Create(std::move(d));
  EXPECT_NEAR(MeanRootSpeedMS(c, 0, 10), 1.0f, 1e-4f);
  EXPECT_NEAR(MeanRootSpeedMS(c, 30, 39), 2.0f, 1e-4f);
  EXPECT_NEAR(MeanRootSpeedMS(c, 18, 22), 1.5f, 1e-4f);  // pairs 19, 20 at 1; 21, 22 at 2
  EXPECT_EQ(MeanRootSpeedMS(c, 5, 5), 0.0f);
  // The history's last kPlacementSpeedPairs pairs, the target's first.
  const PlacementSpeeds s = TransitionEndSpeeds(c.Slice(0, 20), 19, c.Slice(20, 20));
  EXPECT_NEAR(s.history_m_s, 1.0f, 1e-4f);
  EXPECT_NEAR(s.target_m_s, 2.0f, 1e-4f);
  // A history shorter than the context: what it has; not before `first`.
  EXPECT_NEAR(TransitionEndSpeeds(c.Slice(0, 3), 2, c.Slice(20, 2)).history_m_s, 1.0f, 1e-4f);
  EXPECT_NEAR(HistoryEndSpeedMS(c, 30), 2.0f, 1e-4f);
  EXPECT_NEAR(HistoryEndSpeedMS(c, 22, 18), 1.5f, 1e-4f);  // 4 pairs from frame 18, not 5
}

TEST(Placement, DefaultStartIsWhereAWalkTurningAtAConstantRateArrives) {
  // Walk the path in small steps at the gait's speed, the heading turning
  // evenly from the history's to the target's: the default placement puts
  // the target's start at its end, for any turn and history heading.
  const glm::vec3 root(0.4f, 0.9f, -1.0f);
  for (float yaw : {0.0f, 2.0f, -1.2f})
    for (float turn : {-180.0f, -135.0f, -60.0f, 0.0f, 30.0f, 90.0f, 170.0f}) {
      SCOPED_TRACE(testing::Message() << "yaw " << yaw << " turn " << turn);
      const int T = 40, n = 20000;
      const float length = GaitSpeedMS(Gait::kWalk) * (T + 1) / 30.0f, t = turn * 3.14159265f / 180.0f;
      glm::vec3 p = root;
      for (int k = 0; k < n; ++k) {
        const float heading = yaw + t * (static_cast<float>(k) + 0.5f) / n;
        p += glm::vec3(std::sin(heading), 0.0f, std::cos(heading)) * (length / n);
      }
      const PlacedStart s = PlacementStart(root, yaw, {turn, DefaultPlacementDistanceM(Gait::kWalk, T, turn)});
      EXPECT_NEAR(s.position.x, p.x, 1e-3f);
      EXPECT_NEAR(s.position.z, p.z, 1e-3f);
    }
}

TEST(Placement, StartLiesAlongTheMeanHeading) {
  const glm::vec3 root(1.0f, 0.9f, 2.0f);
  // Facing +Z, no turn: straight ahead, on the ground.
  PlacedStart s = PlacementStart(root, 0.0f, {0.0f, 2.0f});
  EXPECT_NEAR(s.position.x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.position.z, 4.0f, 1e-6f);
  EXPECT_EQ(s.position.y, 0.0f);
  EXPECT_FLOAT_EQ(s.heading_rad, 0.0f);
  // A 90-degree left turn: the start lies 45 degrees to the left (+X is left of +Z).
  s = PlacementStart(root, 0.0f, {90.0f, 2.0f});
  EXPECT_NEAR(s.position.x, 1.0f + 2.0f * std::sqrt(0.5f), 1e-5f);
  EXPECT_NEAR(s.position.z, 2.0f + 2.0f * std::sqrt(0.5f), 1e-5f);
  EXPECT_NEAR(s.heading_rad, 3.14159265f / 2.0f, 1e-6f);
}

TEST(Placement, ThroughIsTheInverseOfStart) {
  const glm::vec3 root(-0.5f, 0.9f, 3.0f);
  for (float yaw : {0.0f, 1.0f, -2.5f, 3.0f})
    for (float turn : {-170.0f, -90.0f, -10.0f, 0.0f, 45.0f, 120.0f, 179.0f})
      for (float dist : {0.3f, 1.6f, 7.0f}) {
        SCOPED_TRACE(testing::Message() << "yaw " << yaw << " turn " << turn << " dist " << dist);
        const TargetPlacement p = PlacementThrough(root, yaw, PlacementStart(root, yaw, {turn, dist}).position);
        EXPECT_NEAR(p.turn_deg, turn, 2e-3f);
        EXPECT_NEAR(p.distance_m, dist, 1e-4f);
      }
  // Behind the body: the turn is clamped to a half circle either way.
  const TargetPlacement back = PlacementThrough(root, 0.0f, root + glm::vec3(0.001f, 0.0f, -2.0f));
  EXPECT_LE(std::fabs(back.turn_deg), 180.0f);
  EXPECT_GT(std::fabs(back.turn_deg), 179.0f);
}

TEST(Placement, PlaceTargetMovesOnlyTheRoot) {
  const Clip walk = MakeBuiltinWalk();
  const Clip target = walk.Slice(40, 30);
  const PlacedStart at{glm::vec3(3.0f, 0.0f, -1.0f), 2.0f};
  const Clip placed = PlaceTarget(target, at);
  ASSERT_EQ(placed.FrameCount(), target.FrameCount());
  EXPECT_NEAR(placed.RootTranslation(0).x, 3.0f, 1e-5f);
  EXPECT_NEAR(placed.RootTranslation(0).z, -1.0f, 1e-5f);
  EXPECT_NEAR(placed.RootTranslation(0).y, target.RootTranslation(0).y, 1e-6f);  // height kept
  EXPECT_NEAR(RootHeadingRad(placed, 0), 2.0f, 1e-4f);
  for (int f = 0; f < target.FrameCount(); ++f) {
    for (int j = 1; j < target.JointCount(); ++j)
      ASSERT_EQ(std::memcmp(&placed.Rotation(f, j), &target.Rotation(f, j), sizeof(glm::quat)), 0) << f << " " << j;
    // Rigid: distances along the root path are kept.
    EXPECT_NEAR(glm::distance(placed.RootTranslation(f), placed.RootTranslation(0)),
                glm::distance(target.RootTranslation(f), target.RootTranslation(0)), 1e-4f);
  }
  // Placed again somewhere else: the same as placing the original there.
  const PlacedStart there{glm::vec3(-2.0f, 0.0f, 5.0f), -0.7f};
  const Clip twice = PlaceTarget(placed, there), once = PlaceTarget(target, there);
  for (int f = 0; f < target.FrameCount(); f += 5)
    EXPECT_NEAR(glm::distance(twice.RootTranslation(f), once.RootTranslation(f)), 0.0f, 1e-4f);
}

// Why prediction's fast transitions into standing targets have nothing to
// learn from: the shared mocap holds almost no stops from speed. Counts the
// clips (any content) with a frame pair 5 frames apart, 40 apart, going
// from above `from` m/s to below 0.4 m/s (the ends of a T40 transition).
TEST(Placement, TheSharedDataHoldsAlmostNoStopsFromSpeed) {
  AINB_REQUIRE_SHARED_DATA(root);
  DatasetOptions o;
  o.root = root;
  const Dataset data = LoadDataset(o);
  auto stopping = [&](float from) {
    int n = 0;
    for (const DatasetClip& dc : data.clips) {
      const Clip& c = dc.clip;
      bool stops = false;
      for (int f = 5; f + 45 < c.FrameCount() && !stops; ++f)
        stops = MeanRootSpeedMS(c, f - 5, f) > from && MeanRootSpeedMS(c, f + 40, f + 45) < 0.4f;
      n += stops;
    }
    return n;
  };
  const int from_jog = stopping(1.6f), from_walk = stopping(1.0f);
  std::printf("%zu clips; stopping within a T40 transition from above 1.6 m/s: %d, from above 1.0 m/s: %d\n", data.clips.size(),
              from_jog, from_walk);
  EXPECT_LT(from_jog, 5);
  EXPECT_LT(from_walk, 30);
}

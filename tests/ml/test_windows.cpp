// Training windows (ml/windows.h): turn balancing, imposed-turn conditions.
#include <algorithm>
#include <cmath>
#include <map>
#include <random>

#include <gtest/gtest.h>

#include "ml/windows.h"
#include "walk_datasets.h"
#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

using namespace ainb;
using namespace ainb::ml;

namespace {

// Three gait clips: straight, a 60 degree turn and a 150 degree turn.
motion::Dataset TurningWalks() { return test_data::BuiltinWalks({0.0f, 60.0f, 150.0f}, 6.0f, 2.5f, 3.5f); }

std::map<std::pair<int, int>, int> Counts(const std::vector<motion::ClipWindow>& w) {
  std::map<std::pair<int, int>, int> n;
  for (const motion::ClipWindow& x : w) ++n[{x.clip_index, x.first}];
  return n;
}

}  // namespace

TEST(Windows, BalanceTurnsRepeatsRareBinsUpToItsCapAndLeavesTheInputAloneAtOne) {
  const motion::Dataset d = TurningWalks();
  const int t_s = 10, t_b = 40, t_e = 10;
  const std::vector<motion::ClipWindow> w = motion::InbetweenWindows(d, motion::Split::kTrain, t_s, t_b, t_e, 5);
  std::vector<int> before, after;
  const std::vector<motion::ClipWindow> same = BalanceTurns(d, w, t_s, t_b, 1, &before, &after);
  ASSERT_EQ(same.size(), w.size());
  for (size_t i = 0; i < w.size(); ++i) EXPECT_EQ(same[i].clip_index, w[i].clip_index) << "order kept at max_repeat 1";
  ASSERT_EQ(before.size(), 3u);
  EXPECT_EQ(before, after);
  EXPECT_GT(before[0], before[2]);
  EXPECT_GT(before[2], 0) << "the 150 degree walk gives 90-180 windows";

  const std::vector<motion::ClipWindow> balanced = BalanceTurns(d, w, t_s, t_b, 3, &before, &after);
  int largest = 0;
  for (int n : before) largest = std::max(largest, n);
  for (int b = 0; b < 3; ++b) {
    EXPECT_EQ(after[b], std::min(largest, 3 * before[b])) << "bin " << b;
  }
  int total = 0;
  for (int n : after) total += n;
  EXPECT_EQ(static_cast<int>(balanced.size()), total);
  const auto n = Counts(balanced);
  for (const auto& [window, count] : n) EXPECT_LE(count, 3);
  EXPECT_EQ(n.size(), Counts(w).size()) << "every window kept";
  // The card's line gives both counts in bin order, or says it is off.
  EXPECT_EQ(BalanceTurnsText({5, 2, 1}, {5, 4, 2}, 2),
            "windows per heading-change bin (0-45 / 45-90 / 90-180 deg): 5 / 2 / 1, balanced to 5 / 4 / 2 (each window "
            "at most 2x per epoch)");
  EXPECT_EQ(BalanceTurnsText({5, 2, 1}, {5, 2, 1}, 1),
            "windows per heading-change bin (0-45 / 45-90 / 90-180 deg): 5 / 2 / 1 (not balanced)");
}

// Imposed-turn conditions: the start context is a window's, the middle its
// last frame held, the end context a train clip placed as prediction places
// a target (heading changed by the drawn turn, at the default distance).
TEST(Windows, ImposedTurnWindowsPlaceTheEndContextAsPredictionPlacesATarget) {
  const motion::Dataset d = TurningWalks();
  VaeConfig c;
  c.t_s = 5;
  c.t_b = 20;
  c.t_e = 5;
  const int t_s = 5, t_b = 20, L = 30;
  const std::vector<motion::ClipWindow> w = motion::InbetweenWindows(d, motion::Split::kTrain, t_s, t_b, 5, 10);
  ASSERT_FALSE(w.empty());
  const motion::FeatureStats stats = motion::FeatureStats::Compute(d, w, t_s - 1);
  auto turns_of = [&](float max_turn_deg) {
    std::mt19937_64 rng(7);
    const WindowTensor x = BuildImposedTurnWindows(d, w, stats, c, 16, max_turn_deg, rng);
    EXPECT_EQ(x.x.sizes(), (std::vector<int64_t>{16, L, c.feature_dim}));
    EXPECT_TRUE(x.gait.sum(1).eq(1).all().item<bool>());
    std::vector<float> turns;
    for (int i = 0; i < 16; ++i) {
      std::vector<float> f(x.x[i].data_ptr<float>(), x.x[i].data_ptr<float>() + L * c.feature_dim);
      stats.Denormalize(f.data(), L);
      const motion::Clip clip = motion::DecodeFeatures(f.data(), L, motion::CanonicalSkeleton(), 30.0f);
      // The middle holds the last start frame.
      EXPECT_LT(glm::length(clip.RootTranslation(t_s + t_b - 1) - clip.RootTranslation(t_s - 1)), 1e-4f);
      // The end context starts ahead of the start's end, on the ground plane's arc.
      const glm::vec3 gap = clip.RootTranslation(t_s + t_b) - clip.RootTranslation(t_s - 1);
      EXPECT_GT(std::hypot(gap.x, gap.z), 0.1f) << "window " << i;
      turns.push_back(motion::WrapAngle(motion::RootHeadingRad(clip, t_s + t_b) - motion::RootHeadingRad(clip, t_s - 1)) *
                      57.2957795f);
    }
    return turns;
  };
  for (float t : turns_of(0.0f)) EXPECT_NEAR(t, 0.0f, 0.5f);
  const std::vector<float> wide = turns_of(180.0f);
  const auto [lo, hi] = std::minmax_element(wide.begin(), wide.end());
  EXPECT_LT(*lo, -45.0f);
  EXPECT_GT(*hi, 45.0f);
  for (float t : wide) EXPECT_LE(std::fabs(t), 180.0f);
  std::mt19937_64 rng(1);
  EXPECT_FALSE(BuildImposedTurnWindows(d, {}, stats, c, 4, 90.0f, rng).x.defined());
}

TEST(Windows, TurnWarpedWindowsCopyAShareOrEachSeveralTimesWithTurnsBothWaysAndTurnAnew) {
  const motion::Dataset d = TurningWalks();
  const int t_s = 5, t_b = 20;
  const std::vector<motion::ClipWindow> w = motion::InbetweenWindows(d, motion::Split::kTrain, t_s, t_b, 5, 5);
  ASSERT_GE(w.size(), 20u);
  std::mt19937_64 rng(3);
  std::vector<motion::ClipWindow> out, sources;
  const motion::Dataset warped = TurnWarpedWindows(d, w, 0.5, 180.0f, t_s, t_b, rng, out, &sources);
  // Every window of a walk has a foot to turn on, so half of them are copied.
  ASSERT_EQ(out.size(), (w.size() + 1) / 2);
  ASSERT_EQ(warped.clips.size(), out.size());
  ASSERT_EQ(sources.size(), out.size());
  // Each copy is its source's frames with the turn added: the first frame is untouched.
  for (size_t i = 0; i < out.size(); ++i)
    EXPECT_EQ(warped.clips[i].clip.RootTranslation(0), d.clips[sources[i].clip_index].clip.RootTranslation(sources[i].first)) << i;
  // Copying the sources again (as --turn-warp-redraw does each epoch) gives
  // as many copies of the same windows, with other turns.
  std::vector<motion::ClipWindow> again_out, again_sources;
  const motion::Dataset again = TurnWarpedWindows(d, sources, 1.0, 180.0f, t_s, t_b, rng, again_out, &again_sources);
  ASSERT_EQ(again_out.size(), out.size());
  auto key = [](const motion::ClipWindow& cw) { return std::make_pair(cw.clip_index, cw.first); };
  std::vector<std::pair<int, int>> before, after;
  for (size_t i = 0; i < sources.size(); ++i) before.push_back(key(sources[i])), after.push_back(key(again_sources[i]));
  std::sort(before.begin(), before.end());
  std::sort(after.begin(), after.end());
  EXPECT_EQ(before, after);
  int turned_otherwise = 0;
  for (size_t i = 0; i < again_out.size(); ++i)
    for (size_t j = 0; j < out.size(); ++j)
      if (key(again_sources[i]) == key(sources[j]))
        turned_otherwise += std::abs(motion::WrapAngle(motion::RootHeadingRad(again.clips[i].clip, t_s + t_b) -
                                                       motion::RootHeadingRad(warped.clips[j].clip, t_s + t_b))) > 0.01f;
  EXPECT_GE(turned_otherwise, static_cast<int>(out.size()) - 1);
  // Past 1, every window is copied that many times (here twice).
  TurnWarpedWindows(d, w, 2.0, 180.0f, t_s, t_b, rng, again_out, &again_sources);
  ASSERT_EQ(again_out.size(), 2 * w.size());
  std::map<std::pair<int, int>, int> copies;
  for (const motion::ClipWindow& cw : again_sources) ++copies[key(cw)];
  ASSERT_EQ(copies.size(), w.size());
  for (const auto& [window, n] : copies) EXPECT_EQ(n, 2) << window.first << ":" << window.second;
  float lo = 0.0f, hi = 0.0f;
  for (size_t i = 0; i < out.size(); ++i) {
    EXPECT_EQ(out[i].clip_index, static_cast<int>(i));
    EXPECT_EQ(out[i].first, 0);
    EXPECT_EQ(out[i].length, w[0].length);
    EXPECT_EQ(warped.clips[i].gait, motion::Gait::kWalk);
    EXPECT_EQ(warped.clips[i].split, motion::Split::kTrain);
    EXPECT_EQ(warped.clips[i].clip.FrameCount(), w[0].length);
    // The heading change the copy asks for differs from its source's by the added turn.
    const float turn = InbetweenTurnDeg(warped, out[i], t_s, t_b);
    EXPECT_LE(turn, 180.0f);
    const float added = motion::WrapAngle(motion::RootHeadingRad(warped.clips[i].clip, t_s + t_b) -
                                          motion::RootHeadingRad(warped.clips[i].clip, t_s - 1)) * 57.2957795f;
    lo = std::min(lo, added);
    hi = std::max(hi, added);
  }
  EXPECT_LT(lo, -45.0f);
  EXPECT_GT(hi, 45.0f);
  std::mt19937_64 rng2(3);
  EXPECT_TRUE(TurnWarpedWindows(d, w, 0.0, 180.0f, t_s, t_b, rng2, out).clips.empty());
  EXPECT_TRUE(out.empty());
}

// Copies of the turning walks' T20 windows (TurnWarpedWindows), from a
// generator seeded alike.
class WindowCopies : public ::testing::Test {
 protected:
  void SetUp() override { ASSERT_GE(w.size(), 20u); }
  const motion::Dataset d = TurningWalks();
  const int t_s = 5, t_b = 20, t_e = 5;
  const std::vector<motion::ClipWindow> w = motion::InbetweenWindows(d, motion::Split::kTrain, t_s, t_b, t_e, 5);
  std::mt19937_64 rng{4};
  std::vector<motion::ClipWindow> out, sources;
};

TEST_F(WindowCopies, ReTimedCopiesKeepEveryWindowAndCoverMoreOrLessGround) {
  // No turn, re-timed by up to a quarter: 15..25 real frames into 20.
  const motion::Dataset copies = TurnWarpedWindows(d, w, 1.0, 0.0f, t_s, t_b, rng, out, &sources, 0.25f);
  ASSERT_EQ(out.size(), w.size());
  auto ground = [](const motion::Clip& c, int a, int b) {
    const glm::vec3 v = c.RootTranslation(b) - c.RootTranslation(a);
    return std::hypot(v.x, v.z);
  };
  int shorter = 0, longer = 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const motion::Clip& copy = copies.clips[out[i].clip_index].clip;
    const motion::Clip& from = d.clips[sources[i].clip_index].clip;
    ASSERT_EQ(copy.FrameCount(), sources[i].length);
    // The start context is the source's; the end context is real frames
    // 15..25 frames on, so the transition covers that stretch's ground.
    for (int f = 0; f < t_s; ++f) ASSERT_EQ(copy.RootTranslation(f), from.RootTranslation(sources[i].first + f));
    int span = -1;
    for (int s = 15; s <= 25; ++s)
      if (sources[i].first + t_s + s < from.FrameCount() &&
          glm::length(copy.RootTranslation(t_s + t_b) - from.RootTranslation(sources[i].first + t_s + s)) < 1e-5f)
        span = s;
    ASSERT_GE(span, 15) << i;
    const float real = ground(from, sources[i].first + t_s - 1, sources[i].first + t_s + t_b);
    const float made = ground(copy, t_s - 1, t_s + t_b);
    shorter += span < t_b && made < real;
    longer += span > t_b && made > real;
  }
  EXPECT_GT(shorter, 0);
  EXPECT_GT(longer, 0);
  // Without re-timing the same call copies the windows' own frames.
  std::mt19937_64 rng2(4);
  const motion::Dataset plain = TurnWarpedWindows(d, w, 1.0, 0.0f, t_s, t_b, rng2, out, &sources);
  for (size_t i = 0; i < out.size(); ++i)
    ASSERT_NEAR(glm::length(plain.clips[i].clip.RootTranslation(t_s + t_b) -
                            d.clips[sources[i].clip_index].clip.RootTranslation(sources[i].first + t_s + t_b)),
                0.0f, 1e-4f);
}

TEST_F(WindowCopies, StoppingCopiesEndSlowWithAFootDownAndKeepEveryWindow) {
  // No turn, every copy asked to stop.
  const motion::Dataset copies = TurnWarpedWindows(d, w, 1.0, 0.0f, t_s, t_b, rng, out, &sources, 0.0f, 1.0f);
  ASSERT_EQ(out.size(), w.size());
  double start = 0.0, end = 0.0;
  for (size_t i = 0; i < out.size(); ++i) {
    const motion::Clip& copy = copies.clips[out[i].clip_index].clip;
    const motion::Clip from = d.clips[sources[i].clip_index].clip.Slice(sources[i].first, sources[i].length);
    ASSERT_EQ(copy.FrameCount(), from.FrameCount());
    for (int f = 0; f < t_s; ++f) ASSERT_EQ(copy.RootTranslation(f), from.RootTranslation(f));
    start += motion::MeanRootSpeedMS(copy, 0, t_s - 1);
    end += motion::MeanRootSpeedMS(copy, t_s + t_b, t_s + t_b + t_e - 1);
    const std::vector<uint8_t> down = motion::AnalyzeContacts(copy).contact;
    const auto at = down.begin() + (t_s + t_b) * motion::kFootSlotCount;
    EXPECT_TRUE(std::any_of(at, at + motion::kFootSlotCount, [](uint8_t c) { return c != 0; })) << i;
  }
  // The built-in walk always has a foot down, so every copy stops: its end
  // contexts move at a fraction of its start contexts' speed (the walk's
  // root speed swings 0.7-1.7 m/s within a stride, so only on average).
  EXPECT_LT(end, 0.3 * start);
  // A share of 0 draws nothing: the generator is used as without the option.
  std::mt19937_64 a(9), b(9);
  TurnWarpedWindows(d, w, 1.0, 90.0f, t_s, t_b, a, out, &sources, 0.25f, 0.0f);
  TurnWarpedWindows(d, w, 1.0, 90.0f, t_s, t_b, b, out, &sources, 0.25f);
  EXPECT_EQ(a(), b());
}

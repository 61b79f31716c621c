// Training windows (ml/windows.h): turn balancing.
#include <map>

#include <gtest/gtest.h>

#include "ml/windows.h"
#include "motion/builtin_clip.h"
#include "motion/dataset.h"

using namespace ainb;
using namespace ainb::ml;

namespace {

// Three gait clips: straight, a 60 degree turn and a 150 degree turn.
motion::Dataset TurningWalks() {
  motion::Dataset d;
  d.root = "memory";
  const float turns[] = {0.0f, 60.0f, 150.0f};
  for (int i = 0; i < 3; ++i) {
    motion::BuiltinWalkParams p;
    p.duration_s = 6.0f;
    p.turn_deg = turns[i];
    p.turn_start_s = 2.5f;
    p.turn_end_s = 3.5f;
    d.clips.push_back(motion::DatasetClip{"walk_" + std::to_string(i), "dataset-1", "walk", "normal", motion::Gait::kWalk,
                                          motion::Split::kTrain, motion::MakeBuiltinWalk(p)});
  }
  return d;
}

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

// ml/eval_cell.h: a method's units summarised with 95% intervals.
#include <gtest/gtest.h>

#include <cmath>

#include "ml/eval_cell.h"
#include "ml/metrics.h"
#include "motion/builtin_clip.h"
#include "motion/transitions.h"

using namespace ainb::ml;

TEST(EvalCell, SummaryHasValuesIntervalsAndRatios) {
  EvalCell cell;
  for (int c = 0; c < 40; ++c) {
    const int u = cell.AddUnit(c);
    cell.At(u).value[kAde] = 0.1 * (c % 10);
    cell.At(u).npss_emd = c % 2 ? 3.0 : 1.0;
    cell.At(u).npss_power = 2.0;
    cell.At(u).has_npss = true;
    // AF: condition c classifies 1 of 2 right when c is even, 2 of 2 when odd.
    cell.AddFeatures(u, {{static_cast<float>(c), 1.0f}, {static_cast<float>(c) * 0.5f, -1.0f}}, {0, c % 2 ? 0 : 1}, 0);
  }
  const FeatureGaussian ref_g = FeatureGaussian::Fit({{0, 0}, {1, 1}, {2, -1}, {3, 0}});
  const FrechetReference ref(ref_g);
  const nlohmann::json j = cell.Summary(&ref, nullptr, 1);
  EXPECT_EQ(j["conditions"], 40);
  EXPECT_NEAR(j["ade"].get<double>(), 0.45, 1e-9);
  EXPECT_NEAR(j["af"].get<double>(), 60.0 / 80.0, 1e-9);
  EXPECT_NEAR(j["npss"].get<double>(), (20 * 3.0 + 20 * 1.0) / 80.0, 1e-9);  // a ratio of sums
  EXPECT_FALSE(j.contains("sliding_cm_s"));  // never measured
  EXPECT_FALSE(j.contains("fid_te"));
  for (const char* k : {"ade", "af", "npss", "fid_tr"}) {
    ASSERT_TRUE(j["ci95"].contains(k)) << k;
    const double lo = j["ci95"][k][0], hi = j["ci95"][k][1];
    EXPECT_LE(lo, hi) << k;
    EXPECT_LE(lo, j[k].get<double>() + 1e-9) << k;
    EXPECT_GE(hi, j[k].get<double>() - 1e-9) << k;
  }
  // The pooled FID equals the closed form on all rows.
  std::vector<std::vector<float>> rows;
  for (int c = 0; c < 40; ++c) rows.push_back({static_cast<float>(c), 1.0f}), rows.push_back({c * 0.5f, -1.0f});
  EXPECT_NEAR(j["fid_tr"].get<double>(), FrechetDistance(FeatureGaussian::Fit(rows), ref_g), 1e-6);
}

TEST(EvalCell, JoinedFeetSeeAHardCutAtItsSeam) {
  // The built-in walk split into before / after with 20 frames between: the
  // real frames join smoothly; a hard cut (the after's first pose held)
  // jumps at the first seam.
  const ainb::motion::Clip walk = ainb::motion::MakeBuiltinWalk();
  const ainb::motion::Clip before = walk.Slice(0, 5), truth = walk.Slice(5, 20), after = walk.Slice(25, 5);
  const ainb::motion::Clip real = walk.Slice(0, 30);
  const ainb::motion::Clip cut_t = ainb::motion::MakeTransition(ainb::motion::TransitionMethod::kHardCut, before, after, 20);
  const ainb::motion::Clip cut = ainb::motion::ConcatClips({&before, &cut_t, &after});
  const JoinedFeet r = MeasureJoinedFeet(real, 5, 25), c = MeasureJoinedFeet(cut, 5, 25);
  EXPECT_LT(r.seam_pos_cm, 3.0);
  EXPECT_GT(c.seam_pos_cm, 10.0 * std::max(r.seam_pos_cm, 0.5));
  EXPECT_GT(c.seam_vel_cm_s, r.seam_vel_cm_s);
}

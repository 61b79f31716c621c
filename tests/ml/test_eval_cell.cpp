// ml/eval_cell.h: a method's units summarised with 95% intervals.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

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

// Root jitter over the generated frames: the same walk whose root jumps 30
// cm sideways at one transition frame and back at the next jitters more by
// about the jump's share of the 20 frames, while its seams stay as they were.
TEST(EvalCell, JoinedFeetSeeARootThatJumpsWithinTheTransition) {
  const ainb::motion::Clip real = ainb::motion::MakeBuiltinWalk().Slice(0, 30);
  ainb::motion::ClipData d = real.Data();
  d.root_translation_m[15].x += 0.3f;
  const ainb::motion::Clip jumped = ainb::motion::Clip::Create(d);
  const JoinedFeet r = MeasureJoinedFeet(real, 5, 25), j = MeasureJoinedFeet(jumped, 5, 25);
  EXPECT_LT(r.root_jitter_cm, 2.0) << "the real walk (its root bobs and sways)";
  EXPECT_GT(j.root_jitter_cm, r.root_jitter_cm + 1.0) << "real " << r.root_jitter_cm << " cm, jumped " << j.root_jitter_cm;
  EXPECT_NEAR(j.seam_pos_cm, r.seam_pos_cm, 1e-6);
  EvalCell cell;
  cell.SetFeet(cell.AddUnit(0), {r, j});
  EXPECT_NEAR(cell.At(0).value[kRootJitter], 0.5 * (r.root_jitter_cm + j.root_jitter_cm), 1e-9);
}

// A locked row's FID against its raw row's, paired: the same resampled
// conditions for both, so what they share cancels and the interval is far
// narrower than either row's own.
TEST(EvalCell, PairedFidChangeIsZeroForTheSameRowAndTighterThanEitherRowsInterval) {
  std::mt19937 rng(3);
  std::normal_distribution<float> n01(0.0f, 1.0f);
  std::vector<std::vector<float>> ref_rows;
  for (int i = 0; i < 400; ++i) ref_rows.push_back({n01(rng), n01(rng), n01(rng)});
  const FrechetReference ref(FeatureGaussian::Fit(ref_rows));
  // 60 conditions of 4 samples each, far apart (as conditions are: which
  // ones a resample draws moves a FID most); the second row moves every
  // sample by the same small step.
  EvalCell raw, moved, partial;
  for (int c = 0; c < 60; ++c) {
    std::vector<std::vector<float>> f, g;
    const float cx = 3.0f * n01(rng), cy = 2.0f * n01(rng);
    for (int k = 0; k < 4; ++k) {
      f.push_back({cx + 0.2f * n01(rng), cy + 0.2f * n01(rng), n01(rng)});
      g.push_back({f.back()[0] + 0.3f, f.back()[1], f.back()[2]});
    }
    raw.AddFeatures(raw.AddUnit(c), f, {0, 0, 0, 0}, 0);
    moved.AddFeatures(moved.AddUnit(c), g, {0, 0, 0, 0}, 0);
    if (c % 2 == 0) partial.AddFeatures(partial.AddUnit(c), g, {0, 0, 0, 0}, 0);
  }
  const PairedFidChange same = EvalCell::FidChange(raw, raw, ref, 7);
  EXPECT_EQ(same.conditions, 60);
  EXPECT_DOUBLE_EQ(same.change, 0.0);
  EXPECT_NEAR(same.ci.low, 0.0, 1e-9);
  EXPECT_NEAR(same.ci.high, 0.0, 1e-9);
  const nlohmann::json a = raw.Summary(&ref, nullptr, 7), b = moved.Summary(&ref, nullptr, 7);
  const PairedFidChange c = EvalCell::FidChange(raw, moved, ref, 7);
  EXPECT_NEAR(c.base, a["fid_tr"].get<double>(), 1e-9);
  EXPECT_NEAR(c.change, b["fid_tr"].get<double>() - a["fid_tr"].get<double>(), 1e-9);
  EXPECT_LE(c.ci.low, c.change);
  EXPECT_GE(c.ci.high, c.change);
  const double own = std::min(a["ci95"]["fid_tr"][1].get<double>() - a["ci95"]["fid_tr"][0].get<double>(),
                              b["ci95"]["fid_tr"][1].get<double>() - b["ci95"]["fid_tr"][0].get<double>());
  EXPECT_LT(c.ci.high - c.ci.low, 0.5 * own) << "paired [" << c.ci.low << ", " << c.ci.high << "] vs a row's own width " << own;
  // Only the conditions both rows hold are compared.
  EXPECT_EQ(EvalCell::FidChange(raw, partial, ref, 7).conditions, 30);
  // Too few feature rows: nothing claimed.
  EvalCell tiny;
  tiny.AddFeatures(tiny.AddUnit(0), {{0, 0, 0}}, {0}, 0);
  EXPECT_TRUE(std::isnan(EvalCell::FidChange(raw, tiny, ref, 7).change));
}

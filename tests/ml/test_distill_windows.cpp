// Self-distilled training windows (ml/distill_windows.h): the model's own
// transitions into prediction-like conditions, through the foot lock.
#include <cmath>
#include <random>

#include <gtest/gtest.h>

#include "ml/distill_windows.h"
#include "ml/eval_cell.h"
#include "ml/windows.h"
#include "motion/builtin_clip.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/foot_lock.h"
#include "motion/kinematics.h"
#include "motion/transitions.h"
#include "test_support.h"
#include "tiny_models.h"
#include "walk_datasets.h"

using namespace ainb;
using namespace ainb::ml;

namespace {

motion::Dataset Walks() { return test_data::BuiltinWalks({0.0f, 40.0f}, 5.0f); }

}  // namespace

TEST(DistillWindows, CopiesAreTheModelsTransitionsIntoTheDrawnConditionsThroughTheLock) {
  const std::string dir = test_models::MakeTinyModels(ainb::test::ScratchDir("distill"));
  const std::unique_ptr<TransitionModel> model = TransitionModel::Load(dir + "/vae.safetensors");
  const int t_s = model->ContextFrames(), t_b = model->TransitionFrames(), t_e = t_s;
  const motion::Dataset d = Walks();
  const std::vector<motion::ClipWindow> w = motion::InbetweenWindows(d, motion::Split::kTrain, t_s, t_b, t_e, 10);
  ASSERT_FALSE(w.empty());
  std::mt19937_64 rng(5), replay(5);
  std::vector<motion::ClipWindow> out;
  LockDistillStats stats;
  const int count = 6;
  const motion::Dataset copies = LockDistilledWindows(d, w, *model, t_s, t_b, t_e, count, 180.0f, rng, out, &stats);
  ASSERT_EQ(copies.clips.size(), static_cast<size_t>(count));
  ASSERT_EQ(out.size(), static_cast<size_t>(count));
  EXPECT_EQ(stats.windows, count);
  const ImposedTurnDraw draw(d, w, t_s, t_b, t_e, 180.0f);
  double raw = 0.0, locked = 0.0;
  for (int i = 0; i < count; ++i) {
    SCOPED_TRACE(i);
    // The same draws: the condition, then the transition's seed; the copy
    // is that transition, joins corrected, through the lock with both
    // contexts fixed.
    const ImposedTurnCondition k = draw.Next(replay);
    const uint64_t seed = replay();
    const motion::Clip made = model->Generate(k.history, {k.target}, k.gait, seed, false, true).transitions[0];
    const motion::Clip end = k.target.Slice(0, t_e);
    const motion::Clip whole = motion::ConcatClips({&k.history, &made, &end});
    const motion::Clip expected = motion::LockFeet(whole, t_s, {}, motion::FootLockParams{}, t_s + t_b).clip;
    raw += MeasureJoinedFeet(whole, t_s, t_s + t_b).sliding_cm_s / count;
    locked += MeasureJoinedFeet(expected, t_s, t_s + t_b).sliding_cm_s / count;
    const motion::Clip& c = copies.clips[out[i].clip_index].clip;
    EXPECT_EQ(out[i].first, 0);
    ASSERT_EQ(c.FrameCount(), t_s + t_b + t_e);
    EXPECT_EQ(copies.clips[i].gait, k.gait);
    EXPECT_EQ(copies.clips[i].split, motion::Split::kTrain);
    for (int f = 0; f < c.FrameCount(); ++f) {
      EXPECT_LT(glm::length(c.RootTranslation(f) - expected.RootTranslation(f)), 1e-5f) << "frame " << f;
      for (int j = 0; j < c.JointCount(); ++j)
        EXPECT_GT(std::fabs(glm::dot(c.Rotation(f, j), expected.Rotation(f, j))), 1.0f - 1e-5f) << "frame " << f;
    }
    // Both contexts are the condition's, untouched by the lock.
    for (int f = 0; f < t_s; ++f) {
      EXPECT_LT(glm::length(c.RootTranslation(f) - k.history.RootTranslation(f)), 1e-5f);
      for (int j = 0; j < c.JointCount(); ++j) EXPECT_GT(std::fabs(glm::dot(c.Rotation(f, j), k.history.Rotation(f, j))), 1.0f - 1e-5f);
    }
    for (int f = 0; f < t_e; ++f) {
      EXPECT_LT(glm::length(c.RootTranslation(t_s + t_b + f) - k.target.RootTranslation(f)), 1e-5f);
      for (int j = 0; j < c.JointCount(); ++j)
        EXPECT_GT(std::fabs(glm::dot(c.Rotation(t_s + t_b + f, j), k.target.Rotation(f, j))), 1.0f - 1e-5f);
    }
  }
  // The report's figures are the evaluation's measure of those clips.
  EXPECT_NEAR(stats.raw_sliding_cm_s, raw, 1e-6);
  EXPECT_NEAR(stats.locked_sliding_cm_s, locked, 1e-6);
  EXPECT_GE(stats.unreachable_share, 0.0);
  EXPECT_LE(stats.unreachable_share, 1.0);
  // Nothing to draw from, nothing made; a model of other frame counts is refused.
  std::mt19937_64 rng2(1);
  EXPECT_TRUE(LockDistilledWindows(d, {}, *model, t_s, t_b, t_e, 4, 90.0f, rng2, out).clips.empty());
  EXPECT_TRUE(out.empty());
  EXPECT_THROW(LockDistilledWindows(d, w, *model, t_s, t_b + 1, t_e, 4, 90.0f, rng2, out), motion::Error);
}

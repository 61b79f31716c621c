// The two-stage predictor on tiny models, and the shipped models end to end.
#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/nn.h"
#include "ml/safetensors.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "test_support.h"

using namespace ainb;
using namespace ainb::ml;

// ---- Two-stage predictor on tiny random models (the pipeline, not quality) ----
#include "ml/predictor.h"
#include "motion/builtin_clip.h"
#include "motion/kinematics.h"
#include "motion/placement.h"
#include "motion/rotation.h"
#include "motion/contacts.h"
#include "motion/contact_heights.h"
#include <cstdio>

#include "tiny_models.h"

TEST(Predictor, PipelineShapesPlacementDeterminismAndErrors) {
  const std::string dir = test_models::MakeTinyModels(test::ScratchDir("tiny_models"));
  auto p = Predictor::Load(dir + "/mdm.safetensors", dir + "/vae.safetensors");
  EXPECT_EQ(p->Actions().size(), 3u);
  EXPECT_EQ(p->TransitionFrames(), 10);
  const motion::Clip history = motion::MakeBuiltinWalk().Slice(100, 10);
  PredictOptions o;
  o.samples = 3;
  o.diffusion_steps = 10;
  o.seed = 5;
  o.turn_deg = 90.0f;
  o.distance_m = 2.0f;
  int target_steps = 0, transition_calls = 0;
  o.progress = [&](const std::string& stage, int, int) {
    (stage == "target" ? target_steps : transition_calls)++;
    return true;
  };
  const Prediction a = p->Predict(history, "kick", motion::Gait::kWalk, o);
  ASSERT_EQ(a.samples.size(), 3u);
  EXPECT_EQ(target_steps, 10);
  EXPECT_EQ(transition_calls, 2);
  const PredictedSample& s = a.samples[0];
  EXPECT_EQ(s.clip.FrameCount(), 10 + 10 + 16);
  ASSERT_EQ(s.segments.size(), 3u);
  EXPECT_EQ(s.segments[1].first, 10);
  EXPECT_EQ(s.segments[2].first, 20);
  // The history is kept as it was.
  EXPECT_EQ(s.clip.RootTranslation(5), history.RootTranslation(5));
  // The target starts 2 m away with its heading turned by 90 degrees.
  const glm::vec3 d = s.clip.RootTranslation(20) - history.RootTranslation(9);
  EXPECT_NEAR(std::sqrt(d.x * d.x + d.z * d.z), 2.0f, 0.02f);
  EXPECT_NEAR(motion::WrapAngle(motion::RootHeadingRad(s.clip, 20) - motion::RootHeadingRad(history, 9)), 1.5708f, 0.05f);
  {
    // The default distance: each sample's from the history's end speed and
    // its own target's start speed (motion::DefaultPlacementDistanceM).
    PredictOptions od = o;
    od.distance_m = NAN;
    const Prediction def = p->Predict(history, "kick", motion::Gait::kWalk, od);
    for (const PredictedSample& t : def.samples) {
      ASSERT_TRUE(t.target_as_made.has_value());
      const float want = motion::DefaultPlacementDistanceM(motion::Gait::kWalk, 10, 90.0f,
                                                           motion::TransitionEndSpeeds(history, 9, *t.target_as_made));
      EXPECT_NEAR(t.distance_m, want, 1e-5f);
      const glm::vec3 dd = t.clip.RootTranslation(20) - history.RootTranslation(9);
      EXPECT_NEAR(std::sqrt(dd.x * dd.x + dd.z * dd.z), want, 0.02f);
    }
  }
  // Reproducible from the seed, different with another.
  const Prediction b = p->Predict(history, "kick", motion::Gait::kWalk, o);
  EXPECT_EQ(b.samples[2].clip.RootTranslation(30), a.samples[2].clip.RootTranslation(30));
  EXPECT_EQ(b.samples[1].clip.Rotation(15, 4), a.samples[1].clip.Rotation(15, 4));
  o.seed = 6;
  EXPECT_NE(p->Predict(history, "kick", motion::Gait::kWalk, o).samples[0].clip.Rotation(15, 4), a.samples[0].clip.Rotation(15, 4));
  // Chains continue each sample.
  const Prediction c = p->PredictChain(history, {{"kick", motion::Gait::kWalk}, {"bow", motion::Gait::kStep}}, o);
  EXPECT_EQ(c.samples[0].clip.FrameCount(), 10 + 2 * (10 + 16));
  EXPECT_EQ(c.samples[0].segments.size(), 5u);
  // Continue: one more stage after a sample keeps its segments.
  PredictOptions o2 = o;
  o2.samples = 2;
  const Prediction more = p->Continue(c.samples[0], "walk", motion::Gait::kJog, o2);
  ASSERT_EQ(more.samples.size(), 2u);
  EXPECT_EQ(more.samples[1].segments.size(), 7u);
  EXPECT_EQ(more.samples[1].clip.FrameCount(), 10 + 3 * (10 + 16));
  EXPECT_EQ(more.samples[1].clip.RootTranslation(40), c.samples[0].clip.RootTranslation(40));
  // Retransition: same target and history, a new transition.
  const PredictedSample r = p->Retransition(a.samples[0], motion::Gait::kRun, 99, o);
  ASSERT_EQ(r.clip.FrameCount(), a.samples[0].clip.FrameCount());
  EXPECT_EQ(r.clip.RootTranslation(25), a.samples[0].clip.RootTranslation(25));  // target frame
  EXPECT_EQ(r.clip.RootTranslation(3), a.samples[0].clip.RootTranslation(3));    // history frame
  EXPECT_NE(r.clip.Rotation(15, 4), a.samples[0].clip.Rotation(15, 4));          // transition frame
  EXPECT_EQ(r.segments.size(), 3u);
  const PredictedSample r2 = p->Retransition(c.samples[0], motion::Gait::kWalk, 7, o);  // the last stage of a chain
  EXPECT_EQ(r2.segments.size(), 5u);
  EXPECT_EQ(r2.clip.RootTranslation(30), c.samples[0].clip.RootTranslation(30));
  // Errors: unknown action lists the vocabulary; short history; cancel.
  try {
    p->Predict(history, "fly", motion::Gait::kWalk, o);
    FAIL();
  } catch (const motion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("bow, kick, walk"), std::string::npos);
  }
  EXPECT_THROW(p->Predict(history.Slice(0, 3), "kick", motion::Gait::kWalk, o), motion::Error);
  o.progress = [](const std::string&, int k, int) { return k < 2; };
  EXPECT_THROW(p->Predict(history, "kick", motion::Gait::kWalk, o), PredictionCancelled);
  EXPECT_THROW(Predictor::Load(dir + "/missing.safetensors", dir + "/vae.safetensors"), motion::Error);
  EXPECT_THROW(Predictor::Load(dir + "/vae.safetensors", dir + "/vae.safetensors"), motion::Error);
}

// The studio's live move: a target placed anew is the one a prediction at
// that placement makes, bit for bit; all samples' transitions regenerate in
// one batch (deterministic), or sample by sample for a chain.
TEST(Predictor, TargetsPlacedAnewAndTransitionsInOneBatch) {
  auto p = test_models::LoadTinyPredictor(test::ScratchDir("tiny_models_place"));
  const motion::Clip history = motion::MakeBuiltinWalk().Slice(100, 10);
  PredictOptions o;
  o.samples = 3;
  o.diffusion_steps = 5;
  o.seed = 3;
  o.turn_deg = 0.0f;
  o.distance_m = 1.5f;
  const Prediction straight = p->Predict(history, "kick", motion::Gait::kWalk, o);
  o.turn_deg = 60.0f;
  o.distance_m = 2.5f;
  const Prediction turned = p->Predict(history, "kick", motion::Gait::kWalk, o);
  ASSERT_TRUE(straight.samples[0].target_as_made.has_value());
  std::vector<PredictedSample> moved;
  for (const PredictedSample& s : straight.samples) moved.push_back(WithTargetPlaced(s, {60.0f, 2.5f}));
  for (int i = 0; i < 3; ++i) {
    const PredictedSegment tg = moved[i].segments[2];
    for (int f = tg.first; f < tg.first + tg.count; ++f) {
      ASSERT_EQ(moved[i].clip.RootTranslation(f), turned.samples[i].clip.RootTranslation(f)) << i << " " << f;
      for (int j = 0; j < moved[i].clip.JointCount(); ++j)
        ASSERT_EQ(moved[i].clip.Rotation(f, j), turned.samples[i].clip.Rotation(f, j)) << i << " " << f << " " << j;
    }
    EXPECT_FLOAT_EQ(moved[i].turn_deg, 60.0f);
    EXPECT_FLOAT_EQ(moved[i].distance_m, 2.5f);
  }
  // The settings as a prediction reads them: no distance = the automatic
  // one at the new turn, no turn = the sample's own.
  o.distance_m = NAN;
  const Prediction turned_auto = p->Predict(history, "kick", motion::Gait::kWalk, o);
  for (int i = 0; i < 3; ++i) {
    const motion::TargetPlacement at = PlacementFor(straight.samples[i], 60.0f, NAN, motion::Gait::kWalk);
    EXPECT_FLOAT_EQ(at.turn_deg, 60.0f);
    EXPECT_EQ(at.distance_m, turned_auto.samples[i].distance_m) << i;
    const PredictedSample m = WithTargetPlaced(straight.samples[i], at);
    const int f = m.segments[2].first + 7;
    EXPECT_EQ(m.clip.RootTranslation(f), turned_auto.samples[i].clip.RootTranslation(f)) << i;
  }
  EXPECT_EQ(PlacementFor(straight.samples[1], NAN, 2.0f, motion::Gait::kWalk).turn_deg, straight.samples[1].turn_deg);
  EXPECT_THROW(PlacementFor(PredictedSample{history}, 0.0f, NAN, motion::Gait::kWalk), motion::Error);
  o.distance_m = 2.5f;
  EXPECT_TRUE(SharedHistory(moved));
  const std::vector<PredictedSample> a = p->RetransitionAll(moved, motion::Gait::kWalk, 11, o);
  const std::vector<PredictedSample> b = p->RetransitionAll(moved, motion::Gait::kWalk, 11, o);
  ASSERT_EQ(a.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(a[i].clip.FrameCount(), moved[i].clip.FrameCount());
    EXPECT_EQ(a[i].segments.size(), 3u);
    EXPECT_EQ(a[i].clip.RootTranslation(25), moved[i].clip.RootTranslation(25));  // the target is kept
    EXPECT_EQ(a[i].clip.Rotation(14, 3), b[i].clip.Rotation(14, 3));              // deterministic
    EXPECT_TRUE(a[i].target_as_made.has_value());
  }
  EXPECT_NE(a[0].clip.Rotation(14, 3), a[1].clip.Rotation(14, 3));  // each sample its own transition
  EXPECT_NE(p->RetransitionAll(moved, motion::Gait::kWalk, 12, o)[0].clip.Rotation(14, 3), a[0].clip.Rotation(14, 3));
  // A chain's samples have different histories: sample by sample, as Retransition.
  o.turn_deg = 0.0f;
  const Prediction chain = p->PredictChain(history, {{"kick", motion::Gait::kWalk}, {"bow", motion::Gait::kWalk}}, o);
  EXPECT_FALSE(SharedHistory(chain.samples));
  const std::vector<PredictedSample> c = p->RetransitionAll(chain.samples, motion::Gait::kWalk, 20, o);
  EXPECT_EQ(c[1].clip.Rotation(40, 3), p->Retransition(chain.samples[1], motion::Gait::kWalk, 21, o).clip.Rotation(40, 3));
  // Cancelled between samples (sample by sample) or before the batch.
  o.progress = [](const std::string&, int, int) { return false; };
  EXPECT_THROW(p->RetransitionAll(moved, motion::Gait::kWalk, 11, o), PredictionCancelled);
  EXPECT_THROW(p->RetransitionAll(chain.samples, motion::Gait::kWalk, 11, o), PredictionCancelled);
  EXPECT_THROW(WithTargetPlaced(PredictedSample{history}, {0.0f, 1.0f}), motion::Error);
}

// Stage 2 alone (PredictTo): the MDM's own targets given back are placed
// and transitioned into bit for bit as Predict did, drawn turns included;
// unusable targets are refused by number.
TEST(Predictor, PredictToPlacesGivenTargetsAsPredictPlacesTheModels) {
  auto p = test_models::LoadTinyPredictor(test::ScratchDir("tiny_models_to"));
  const motion::Clip history = motion::MakeBuiltinWalk().Slice(100, 10);
  PredictOptions o;
  o.samples = 3;
  o.diffusion_steps = 5;
  o.seed = 8;
  for (float turn : {NAN, 120.0f}) {
    o.turn_deg = turn;
    const Prediction made = p->Predict(history, "bow", motion::Gait::kStep, o);
    std::vector<motion::Clip> targets;
    for (const PredictedSample& s : made.samples) targets.push_back(*s.target_as_made);
    const Prediction again = p->PredictTo(history, targets, motion::Gait::kStep, o);
    ASSERT_EQ(again.samples.size(), 3u);
    for (int i = 0; i < 3; ++i) {
      const motion::Clip &a = made.samples[i].clip, &b = again.samples[i].clip;
      ASSERT_EQ(a.FrameCount(), b.FrameCount());
      EXPECT_EQ(again.samples[i].turn_deg, made.samples[i].turn_deg);
      EXPECT_EQ(again.samples[i].distance_m, made.samples[i].distance_m);
      for (int f = 0; f < a.FrameCount(); ++f) {
        ASSERT_EQ(a.RootTranslation(f), b.RootTranslation(f)) << i << " " << f;
        for (int j = 0; j < a.JointCount(); ++j) ASSERT_EQ(a.Rotation(f, j), b.Rotation(f, j)) << i << " " << f << " " << j;
      }
    }
  }
  EXPECT_THROW(p->PredictTo(history, {}, motion::Gait::kWalk, o), motion::Error);
  try {
    p->PredictTo(history, {history, history.Slice(0, 2)}, motion::Gait::kWalk, o);
    FAIL();
  } catch (const motion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("target 2"), std::string::npos) << e.what();
  }
  EXPECT_THROW(p->PredictTo(history.Slice(0, 2), {history}, motion::Gait::kWalk, o), motion::Error);
}

// ---- The shipped models (assets/models) ----
#include <filesystem>

namespace {
std::string ShippedDir() { return std::string(AINB_SOURCE_DIR) + "/assets/models"; }

// Largest per-frame joint displacement inside frames [a, b) of a clip.
float MaxJointStep(const std::vector<glm::vec3>& pos, int a, int b) {
  float m = 0.0f;
  for (int f = a + 1; f < b; ++f)
    for (int j = 0; j < 24; ++j) m = std::max(m, glm::length(pos[f * 24 + j] - pos[(f - 1) * 24 + j]));
  return m;
}
}  // namespace

// Seam bounds of the built-in walk's prediction (see below). The measure
// (deviation from constant velocity, root + feet) is large in real walking
// too: the built-in walk itself shows up to 10.6 cm and 214 cm/s at a frame
// (Join.SeamsContinuePoseAndRootAtTheirOwnVelocity); the shipped models'
// predictions measure 0.7-2.4 cm and 47-264 cm/s (session 22; the T40
// weights before them 0.7-2.1 cm and 42-250 cm/s, the most at the history
// join, where the velocity change is mostly the walk's own; a hard cut
// jumps tens of cm).
constexpr double kSeamPosBoundCm = 10.0, kSeamVelBoundCmS = 300.0;

TEST(ShippedModels, PredictionsAreContinuousAtBothJoins) {
  const std::string dir = ShippedDir();
  ASSERT_TRUE(std::filesystem::exists(dir + "/mdm.safetensors")) << "shipped MDM missing: train it (assets/models/*.md)";
  ASSERT_TRUE(std::filesystem::exists(dir + "/ainb_vae_t40.safetensors")) << "shipped AinB-VAE missing";
  auto p = Predictor::Load(dir + "/mdm.safetensors", dir + "/ainb_vae_t40.safetensors");
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const motion::Clip history = walk.Slice(walk.FrameCount() - 10, 10);
  PredictOptions o;
  o.samples = 4;
  o.seed = 1;
  const Prediction pred = p->Predict(history, "walk", motion::Gait::kWalk, o);
  for (const PredictedSample& s : pred.samples) {
    const auto pos = motion::GlobalPositions(s.clip);
    const int h = s.segments[1].first, t = s.segments[2].first;
    // The joins move joints no more than the motion itself does per frame
    // (its largest step inside the history, the transition and the target).
    const float own = std::max({MaxJointStep(pos, 0, h), MaxJointStep(pos, h, t), MaxJointStep(pos, t, s.clip.FrameCount())});
    float join_h = 0.0f, join_t = 0.0f;
    for (int j = 0; j < 24; ++j) {
      join_h = std::max(join_h, glm::length(pos[h * 24 + j] - pos[(h - 1) * 24 + j]));
      join_t = std::max(join_t, glm::length(pos[t * 24 + j] - pos[(t - 1) * 24 + j]));
    }
    EXPECT_LE(join_h, own) << "history -> transition join jumps " << join_h << " m (own max step " << own << ")";
    EXPECT_LE(join_t, own) << "transition -> target join jumps " << join_t << " m (own max step " << own << ")";
    // Root and feet continue across each join (motion::MeasureSeam: the
    // deviation from constant velocity, and the velocity change), within
    // what real walking shows at a frame; a join that jumps breaks them.
    for (const int k : {h, t}) {
      const motion::SeamJump jump = motion::MeasureSeam(motion::Span<const glm::vec3>(pos), s.clip.FrameCount(), s.clip.Fps(), k);
      std::printf("seam at %d: %.2f cm, %.1f cm/s\n", k, jump.pos_cm, jump.vel_cm_s);
      EXPECT_LT(jump.pos_cm, kSeamPosBoundCm) << "join at frame " << k;
      EXPECT_LT(jump.vel_cm_s, kSeamVelBoundCmS) << "join at frame " << k;
    }
  }
}

TEST(ShippedModels, TargetsStandOnTheFloorTheHistoryStandsOn) {
  // The models learned root heights for the shared mocap's legs; the
  // built-in walk's are 3% longer. Carried by its skeleton as made, the
  // targets' planted toes stood 3.5 cm below the history's; with the root
  // scaled by the leg ratio (motion::LegScaleFromSharedMocap) they stand
  // within 1.5 cm of them.
  const std::string dir = ShippedDir();
  ASSERT_TRUE(std::filesystem::exists(dir + "/mdm.safetensors")) << "shipped MDM missing: train it (assets/models/*.md)";
  auto p = Predictor::Load(dir + "/mdm.safetensors", dir + "/ainb_vae_t40.safetensors");
  const motion::Clip walk = motion::MakeBuiltinWalk();
  ASSERT_GT(motion::LegScaleFromSharedMocap(walk.GetSkeleton()), 1.02f);
  const motion::Clip history = walk.Slice(walk.FrameCount() - 10, 10);
  const auto planted = [](const motion::Clip& c) {
    const std::vector<glm::vec3> pos = motion::GlobalPositions(c);
    return motion::EstimatePlantedHeights(motion::Span<const glm::vec3>(pos), c.FrameCount()).toe_m;
  };
  const float history_toe = planted(walk);
  PredictOptions o;
  o.samples = 4;
  o.seed = 7;
  o.diffusion_steps = 10;
  const Prediction pred = p->Predict(history, "walk", motion::Gait::kWalk, o);
  for (const PredictedSample& s : pred.samples) {
    const PredictedSegment& target = s.segments[2];
    const float toe = planted(s.clip.Slice(target.first, target.count));
    std::printf("target planted toe %.3f m, history's %.3f m\n", toe, history_toe);
    EXPECT_NEAR(toe, history_toe, 0.015f) << "the target's planted toes stand " << 100.0f * (toe - history_toe)
                                          << " cm from the history's";
  }
}

TEST(ShippedModels, WalkTargetsTravelAtWalkingSpeed) {
  // The shipped MDM holds the root as per-frame displacements (its card,
  // session 16): the predictor integrates them. Read as positions, a walk's
  // root would stay within a few centimetres of where the target starts.
  const std::string dir = ShippedDir();
  ASSERT_TRUE(std::filesystem::exists(dir + "/mdm.safetensors")) << "shipped MDM missing: train it (assets/models/*.md)";
  auto p = Predictor::Load(dir + "/mdm.safetensors", dir + "/ainb_vae_t40.safetensors");
  const motion::Clip walk = motion::MakeBuiltinWalk();
  PredictOptions o;
  o.samples = 4;
  o.seed = 1;
  o.diffusion_steps = 10;
  const Prediction pred = p->Predict(walk.Slice(walk.FrameCount() - 10, 10), "walk", motion::Gait::kWalk, o);
  for (const PredictedSample& s : pred.samples) {
    const PredictedSegment& target = s.segments[2];
    float path_m = 0.0f;
    for (int f = target.first + 1; f < target.first + target.count; ++f) {
      const glm::vec3 d = s.clip.RootTranslation(f) - s.clip.RootTranslation(f - 1);
      path_m += std::hypot(d.x, d.z);
    }
    const float speed = path_m * s.clip.Fps() / static_cast<float>(target.count - 1);
    std::printf("walk target: root %.2f m/s\n", speed);
    EXPECT_GT(speed, 0.5f) << "a walking target's root should travel (real walks: about 1.2 m/s)";
    EXPECT_LT(speed, 2.5f);
  }
}

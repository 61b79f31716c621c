// The stance root (ml::StanceRoot) and the AinB-VAE's switch for it.
#include <cstdio>
#include <filesystem>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/model_loader.h"
#include "ml/safetensors.h"
#include "ml/stance_root.h"
#include "ml/torch_fk.h"
#include "ml/train_vae.h"
#include "motion/builtin_clip.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/kinematics.h"
#include "motion/skeleton.h"
#include "test_support.h"
#include "tiny_models.h"

using namespace ainb;
using namespace ainb::ml;

namespace {

constexpr int kFrames = 41;  // the last start frame + 40 transition frames
constexpr int64_t kRootX = motion::kFeatureDim - 3, kRootZ = motion::kFeatureDim - 1;

// A window of the built-in walk, canonicalised on its first frame: (1, kFrames, F).
torch::Tensor WalkWindow() {
  std::vector<float> f = motion::EncodeWindow(motion::MakeBuiltinWalk(), 10, kFrames, 0);
  return torch::from_blob(f.data(), {1, kFrames, motion::kFeatureDim}).clone();
}

// The foot slots' global positions (1, T, 4, 3).
torch::Tensor Feet(const torch::Tensor& frames) {
  std::vector<int64_t> joints;
  for (int s = 0; s < motion::kFootSlotCount; ++s) joints.push_back(motion::FootSlotJoint(s));
  return FeaturePositions(frames, motion::CanonicalSkeleton()).index_select(2, torch::tensor(joints));
}

// Logits (+-20) of the height/speed rule's contacts (motion::AnalyzeContacts)
// on WalkWindow's transition frames 1..kFrames-1.
torch::Tensor RuleLogits() {
  const motion::ContactAnalysis a = motion::AnalyzeContacts(motion::Canonicalize(motion::MakeBuiltinWalk().Slice(10, kFrames), 0));
  torch::Tensor planted = torch::zeros({1, kFrames - 1, motion::kFootSlotCount});
  for (int t = 1; t < kFrames; ++t)
    for (int s = 0; s < motion::kFootSlotCount; ++s) planted[0][t - 1][s] = a.contact[static_cast<size_t>(t) * motion::kFootSlotCount + s];
  return planted * 40.0 - 20.0;
}

// Mean horizontal speed (m/s) of the slots over the steps where `logits`
// call them planted.
double PlantedSpeed(const torch::Tensor& frames, const torch::Tensor& logits) {
  const torch::Tensor xz = Feet(frames).index_select(-1, torch::tensor(std::vector<int64_t>{0, 2}));
  const torch::Tensor speed = (xz.narrow(1, 1, kFrames - 1) - xz.narrow(1, 0, kFrames - 1)).norm(2, -1) * 30.0;
  const torch::Tensor planted = logits > 0;
  return (speed * planted).sum().item<double>() / std::max<int64_t>(1, planted.sum().item<int64_t>());
}

// The window with its transition root X/Z replaced by a straight line at a
// constant speed from the first frame to the last: legs that do not match
// the root's path, as a decoder makes them.
torch::Tensor StraightRoot(const torch::Tensor& window) {
  torch::Tensor w = window.clone();
  for (int64_t k : {kRootX, kRootZ}) {
    const torch::Tensor a = window.select(2, k).select(1, 0), b = window.select(2, k).select(1, kFrames - 1);
    const torch::Tensor u = torch::arange(kFrames, torch::kFloat) / static_cast<double>(kFrames - 1);
    w.select(2, k).copy_(a.unsqueeze(1) + (b - a).unsqueeze(1) * u.unsqueeze(0));
  }
  return w;
}

}  // namespace

// Planted feet that slide under a decoded root stay (nearly) put under the
// stance root, and the root meets the decoded last frame.
TEST(StanceRoot, KeepsThePlantedFeetOfARealWalkStill) {
  const torch::Tensor real = WalkWindow();
  const torch::Tensor logits = RuleLogits();
  ASSERT_GT((logits > 0).sum().item<int64_t>(), 40) << "the walk plants its feet";
  const torch::Tensor decoded = StraightRoot(real);
  const torch::Tensor out = StanceRoot(decoded.narrow(1, 1, kFrames - 1), decoded.narrow(1, 0, 1), logits);
  const torch::Tensor framed = torch::cat({decoded.narrow(1, 0, 1), out}, 1);
  const double before = PlantedSpeed(decoded, logits), after = PlantedSpeed(framed, logits), real_speed = PlantedSpeed(real, logits);
  EXPECT_GT(before, 0.05) << "the straight root slides the real feet";
  EXPECT_LT(after, 0.5 * before) << "before " << before << " m/s, real " << real_speed;
  EXPECT_LT(after, real_speed + 0.05);
  std::printf("planted feet: %.3f m/s under the straight root, %.3f under the stance root, %.3f real\n", before, after, real_speed);
  // The last frame's root is the decoded one, the height and every rotation untouched.
  EXPECT_TRUE(torch::allclose(out.select(1, kFrames - 2).narrow(-1, kRootX, 3),
                              decoded.select(1, kFrames - 1).narrow(-1, kRootX, 3), 1e-5, 1e-5));
  const torch::Tensor middle = decoded.narrow(1, 1, kFrames - 1);
  EXPECT_TRUE(out.narrow(-1, 0, kRootX).equal(middle.narrow(-1, 0, kRootX)));
  EXPECT_TRUE(out.select(-1, kRootX + 1).equal(middle.select(-1, kRootX + 1)));
}

TEST(StanceRoot, WithNoFootPlantedTheDecodedRootStays) {
  const torch::Tensor decoded = StraightRoot(WalkWindow());
  const torch::Tensor off = torch::full({1, kFrames - 1, motion::kFootSlotCount}, -30.0f);
  const torch::Tensor out = StanceRoot(decoded.narrow(1, 1, kFrames - 1), decoded.narrow(1, 0, 1), off);
  EXPECT_TRUE(torch::allclose(out, decoded.narrow(1, 1, kFrames - 1), 1e-5, 1e-5));
}

// The path is the legs': the root's gradient reaches the rotations.
TEST(StanceRoot, TheRootIsDifferentiableInTheRotations) {
  const torch::Tensor real = WalkWindow();
  torch::Tensor frames = real.narrow(1, 1, kFrames - 1).clone().requires_grad_(true);
  StanceRoot(frames, real.narrow(1, 0, 1), RuleLogits()).select(-1, kRootZ).sum().backward();
  EXPECT_GT(frames.grad().narrow(-1, 0, kRootX).abs().sum().item<double>(), 0.0);
}

TEST(StanceRoot, RejectsBadShapes) {
  const torch::Tensor real = WalkWindow();
  const torch::Tensor logits = RuleLogits();
  EXPECT_THROW(StanceRoot(real.narrow(1, 1, 5), real.narrow(1, 0, 1), logits), motion::Error);
  EXPECT_THROW(StanceRoot(real.narrow(1, 1, kFrames - 1), real.narrow(1, 0, 2), logits), motion::Error);
  EXPECT_THROW(StanceRoot(real.narrow(1, 1, kFrames - 1).narrow(-1, 0, 12), real.narrow(1, 0, 1), logits), motion::Error);
}

TEST(StanceRoot, ConfigRoundTripsAndNeedsAContactHead) {
  VaeConfig c;
  c.contact_head = true;
  c.stance_root = true;
  EXPECT_TRUE(VaeConfig::FromJson(c.ToJson(), "x").stance_root);
  c.stance_root = false;
  EXPECT_FALSE(VaeConfig::FromJson(c.ToJson(), "x").stance_root);
  c.stance_root = true;
  c.contact_head = false;
  EXPECT_THROW(VaeConfig::FromJson(c.ToJson(), "x"), motion::Error);
}

// The residual floor lives in the file's config; files without it (before
// session 33) decode with the default, and impossible values are refused.
TEST(StanceRoot, ResidualFloorRoundTripsDefaultsAndRefusesImpossibleValues) {
  VaeConfig c;
  c.contact_head = c.stance_root = true;
  c.stance_residual_floor = 0.02;
  c.stance_residual_smoothing = 3;
  const VaeConfig back = VaeConfig::FromJson(c.ToJson(), "x");
  EXPECT_DOUBLE_EQ(back.stance_residual_floor, 0.02);
  EXPECT_EQ(back.stance_residual_smoothing, 3);
  const std::string old =
      R"({"feature_dim":147,"t_s":5,"t_b":40,"t_e":5,"dim":128,"heads":4,"layers":2,"ffn":256,"latent":64,"period":30,)"
      R"("gaits":4,"dropout":0.1,"decoder":"owm_cross","orientation_extractors":true,"root_residual":true,"contact_head":true,"stance_root":true})";
  const VaeConfig defaults = VaeConfig::FromJson(old, "old.safetensors");
  EXPECT_DOUBLE_EQ(defaults.stance_residual_floor, VaeConfig{}.stance_residual_floor);
  EXPECT_EQ(defaults.stance_residual_smoothing, VaeConfig{}.stance_residual_smoothing);
  c.stance_residual_floor = -0.1;
  EXPECT_THROW(VaeConfig::FromJson(c.ToJson(), "x"), motion::Error);
  c.stance_residual_floor = 0.1;
  for (int64_t bad : {int64_t{-1}, kMaxStanceResidualSmoothing + 1}) {
    c.stance_residual_smoothing = bad;
    EXPECT_THROW(VaeConfig::FromJson(c.ToJson(), "x"), motion::Error) << "smoothing " << bad;
  }
  const torch::Tensor real = WalkWindow();
  EXPECT_THROW(StanceRoot(real.narrow(1, 1, kFrames - 1), real.narrow(1, 0, 1), RuleLogits(), {-0.1, 0}), motion::Error);
  EXPECT_THROW(StanceRoot(real.narrow(1, 1, kFrames - 1), real.narrow(1, 0, 1), RuleLogits(), {0.1, -1}), motion::Error);
}

// With a flight (frames where no foot is down), a lower floor puts more of
// the end residual there and less under the planted feet; floor 0 still
// meets the decoded last frame, with a flight or without one.
TEST(StanceRoot, ALowerResidualFloorMovesTheResidualIntoTheFlight) {
  const torch::Tensor logits = RuleLogits();
  torch::Tensor decoded = StraightRoot(WalkWindow());
  // An end 30 cm beyond where the legs take the root.
  decoded.select(2, kRootZ).narrow(1, 1, kFrames - 1) += torch::linspace(0.3 / (kFrames - 1), 0.3, kFrames - 1).unsqueeze(0);
  const torch::Tensor start = decoded.narrow(1, 0, 1), middle = decoded.narrow(1, 1, kFrames - 1);
  const torch::Tensor flight = torch::cat({logits.narrow(1, 0, 30), torch::full({1, 10, 4}, -20.0f)}, 1);
  for (const torch::Tensor& l : {logits, flight}) {
    const torch::Tensor out = StanceRoot(middle, start, l, {0.0, 0});
    EXPECT_FALSE(out.isnan().any().item<bool>());
    EXPECT_TRUE(torch::allclose(out.select(1, kFrames - 2).narrow(-1, kRootX, 3), decoded.select(1, kFrames - 1).narrow(-1, kRootX, 3),
                                1e-4, 1e-4));
  }
  double speed[2];
  const double floors[2] = {0.1, 0.0};
  for (int i = 0; i < 2; ++i)
    speed[i] = PlantedSpeed(torch::cat({start, StanceRoot(middle, start, flight, {floors[i], 0})}, 1), flight);
  EXPECT_LT(speed[1], 0.8 * speed[0]) << "floor 0.1: " << speed[0] << " m/s, 0: " << speed[1];
}

// With floor 0 a residual lands where the head is least sure, one frame
// here: a jump of the root there; smoothing spreads it over its neighbours.
TEST(StanceRoot, SmoothingSpreadsAResidualThatWouldJump) {
  torch::Tensor decoded = StraightRoot(WalkWindow());
  decoded.select(2, kRootZ).narrow(1, 1, kFrames - 1) += torch::linspace(0.3 / (kFrames - 1), 0.3, kFrames - 1).unsqueeze(0);
  const torch::Tensor start = decoded.narrow(1, 0, 1), middle = decoded.narrow(1, 1, kFrames - 1);
  torch::Tensor logits = torch::full({1, kFrames - 1, motion::kFootSlotCount}, 20.0f);
  logits.select(1, 20).fill_(-20.0f);  // one frame with no foot down
  double jump[2];
  for (int r = 0; r < 2; ++r) {
    const torch::Tensor out = StanceRoot(middle, start, logits, {0.0, r * 3});
    const torch::Tensor z = torch::cat({start, out}, 1).select(-1, kRootZ);
    const torch::Tensor step = (z.narrow(1, 1, kFrames - 1) - z.narrow(1, 0, kFrames - 1)).abs();
    jump[r] = step.max().item<double>();
    EXPECT_TRUE(torch::allclose(out.select(1, kFrames - 2).narrow(-1, kRootX, 3), decoded.select(1, kFrames - 1).narrow(-1, kRootX, 3),
                                1e-4, 1e-4));
  }
  EXPECT_GT(jump[0], 0.2) << "floor 0 without smoothing: the residual in one frame";
  EXPECT_LT(jump[1], 0.4 * jump[0]) << "largest root step " << jump[0] << " m unsmoothed, " << jump[1] << " m over 7 frames";
}

// A model with the switch decodes only once it knows the features' units.
TEST(StanceRoot, TheVaeNeedsItsFeatureStatistics) {
  VaeConfig c = test_models::TinyVaeConfig(VaeDecoder::kOwmCrossAttention, true, true);
  c.feature_dim = motion::kFeatureDim;  // the stance root's FK needs the real features
  c.stance_root = true;
  torch::manual_seed(1);
  AinbVae vae(c);
  vae->eval();
  torch::NoGradGuard ng;
  const torch::Tensor start = torch::randn({2, c.t_s, c.feature_dim}), end = torch::randn({2, c.t_e, c.feature_dim});
  const torch::Tensor gait = torch::zeros({2, c.gaits}), noise = torch::zeros({2, c.latent});
  EXPECT_THROW(vae->SampleWithContacts(start, end, gait, noise), motion::Error);
  motion::FeatureStats stats;
  stats.mean.assign(static_cast<size_t>(c.feature_dim), 0.0f);
  stats.std.assign(static_cast<size_t>(c.feature_dim), 1.0f);
  vae->SetFeatureStats(stats);
  const VaeDecoded d = vae->SampleWithContacts(start, end, gait, noise);
  EXPECT_EQ(d.frames.sizes(), (std::vector<int64_t>{2, c.t_b, c.feature_dim}));
  // The same weights without the switch differ only in the root's X/Z.
  VaeConfig plain = c;
  plain.stance_root = false;
  AinbVae without(plain);
  without->eval();
  const auto a = vae->named_parameters(), b = without->named_parameters();
  for (const auto& p : a) b[p.key()].copy_(p.value());
  const torch::Tensor e = without->SampleWithContacts(start, end, gait, noise).frames;
  EXPECT_TRUE(d.frames.narrow(-1, 0, c.feature_dim - 3).equal(e.narrow(-1, 0, c.feature_dim - 3)));
  EXPECT_TRUE(d.frames.select(-1, c.feature_dim - 2).equal(e.select(-1, c.feature_dim - 2)));
  EXPECT_FALSE(torch::allclose(d.frames, e));
}

// `ainb train vae --settings-only`: the shipped weights with other stance
// settings, every tensor and the rest of the metadata as they were.
TEST(StanceRoot, SettingsOnlyRewritesTheSettingsAndNothingElse) {
  const std::string shipped = std::string(AINB_SOURCE_DIR) + "/assets/models/ainb_vae_t40.safetensors";
  const std::string dir = ainb::test::ScratchDir("settings_only");
  VaeTrainOptions o;
  o.init = shipped;
  o.out = dir + "/x.safetensors";
  o.command_line = "ainb train vae --settings-only";
  EXPECT_THROW(SetVaeDecodeSettings(o), motion::Error) << "nothing to set";
  o.stance_residual_floor = 0.05;
  o.stance_residual_smoothing = 3;
  SetVaeDecodeSettings(o);
  const ModelFile<VaeConfig> before = ReadModel<VaeConfig>(shipped), after = ReadModel<VaeConfig>(o.out);
  EXPECT_DOUBLE_EQ(after.config.stance_residual_floor, 0.05);
  EXPECT_EQ(after.config.stance_residual_smoothing, 3);
  EXPECT_EQ(TensorFingerprint(after.file), TensorFingerprint(before.file));
  for (const auto& [key, value] : before.file.metadata) {
    if (key == "config" || key == "settings_command") continue;
    EXPECT_EQ(after.file.metadata.at(key), value) << key;
  }
  EXPECT_EQ(after.file.metadata.at("settings_command"), o.command_line);
  VaeConfig back = after.config;
  back.stance_residual_floor = before.config.stance_residual_floor;
  back.stance_residual_smoothing = before.config.stance_residual_smoothing;
  EXPECT_EQ(back.ToJson(), before.config.ToJson()) << "only the stance settings changed";
  // A model without a stance root has no such settings.
  SafetensorsFile without = before.file;
  VaeConfig c = before.config;
  c.stance_root = false;
  without.metadata["config"] = c.ToJson();
  WriteSafetensors(dir + "/plain.safetensors", without);
  o.init = dir + "/plain.safetensors";
  o.out = dir + "/never.safetensors";
  EXPECT_THROW(SetVaeDecodeSettings(o), motion::Error);
  EXPECT_FALSE(std::filesystem::exists(o.out));
}

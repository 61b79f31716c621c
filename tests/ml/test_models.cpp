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

namespace {
VaeConfig Tiny(VaeDecoder decoder = VaeDecoder::kOwmCrossAttention, bool ofe = true) {
  VaeConfig c;
  c.feature_dim = 12;
  c.t_s = 3;
  c.t_b = 8;
  c.t_e = 3;
  c.dim = 32;
  c.heads = 4;
  c.layers = 1;
  c.ffn = 64;
  c.latent = 8;
  c.period = 4;
  c.dropout = 0.0;
  c.decoder = decoder;
  c.orientation_extractors = ofe;
  return c;
}
}  // namespace

TEST(Nn, PeriodicPositionalEncodingRepeats) {
  const torch::Tensor pe = PeriodicPositionalEncoding(20, 16, 5);
  ASSERT_EQ(pe.size(0), 20);
  EXPECT_TRUE(torch::allclose(pe[2], pe[7]));
  EXPECT_TRUE(torch::allclose(pe[3], pe[18]));
  EXPECT_FALSE(torch::allclose(pe[1], pe[2]));
  EXPECT_NEAR(pe[0][1].item<float>(), 1.0f, 1e-6f);  // cos(0)
}

TEST(Nn, PeriodicCausalBiasIsCausalAndPeriodic) {
  const int64_t H = 4, T = 9, P = 3;
  const torch::Tensor b = PeriodicCausalBias(H, T, P);
  const auto slopes = AlibiSlopes(H);
  EXPECT_NEAR(slopes[0], std::pow(2.0, -2.0), 1e-12);
  for (int64_t h = 0; h < H; ++h)
    for (int64_t i = 0; i < T; ++i)
      for (int64_t j = 0; j < T; ++j) {
        const float v = b[h][i][j].item<float>();
        if (j > i) {
          EXPECT_TRUE(std::isinf(v) && v < 0) << "future frames are masked";
        } else {
          EXPECT_FLOAT_EQ(v, static_cast<float>(-slopes[h] * ((i - j) / P))) << "constant within a period";
        }
      }
  // The same bias for i - j = 0, 1, 2; one step more for 3.
  EXPECT_EQ(b[0][5][5].item<float>(), b[0][5][3].item<float>());
  EXPECT_LT(b[0][5][2].item<float>(), b[0][5][3].item<float>());
  const torch::Tensor with_token = PeriodicCausalBias(H, T, P, true);
  EXPECT_EQ(with_token.size(1), T + 1);
  EXPECT_TRUE(torch::all(with_token[1][T] == 0).item<bool>()) << "the summary token sees every frame";
}

TEST(Nn, GaussianKlMatchesTheClosedForm) {
  const torch::Tensor mq = torch::tensor({0.5f, -1.0f}), lq = torch::tensor({std::log(0.25f), 0.0f});
  const torch::Tensor mp = torch::tensor({0.0f, 0.0f}), lp = torch::tensor({0.0f, std::log(4.0f)});
  // Per dim: 0.5 * (log(sp^2/sq^2) + (sq^2 + (mq-mp)^2)/sp^2 - 1)
  const double d0 = 0.5 * (std::log(1.0 / 0.25) + (0.25 + 0.25) / 1.0 - 1.0);
  const double d1 = 0.5 * (std::log(4.0 / 1.0) + (1.0 + 1.0) / 4.0 - 1.0);
  EXPECT_NEAR(GaussianKl(mq, lq, mp, lp).item<double>(), d0 + d1, 1e-5);
  EXPECT_NEAR(GaussianKl(mq, lq, mq, lq).item<double>(), 0.0, 1e-6);
}

TEST(Vae, ShapesForEveryVariant) {
  torch::manual_seed(0);
  for (const VaeConfig& c : {Tiny(), Tiny(VaeDecoder::kSelfAttention), Tiny(VaeDecoder::kOwmCrossAttention, false)}) {
    AinbVae m(c);
    const torch::Tensor s = torch::randn({5, c.t_s, c.feature_dim}), e = torch::randn({5, c.t_e, c.feature_dim});
    const torch::Tensor y = torch::randn({5, c.t_b, c.feature_dim});
    const torch::Tensor g = torch::eye(4).index_select(0, torch::tensor({0, 1, 2, 3, 0}, torch::kLong));
    const VaeOutput out = m->Forward(s, e, y, g);
    EXPECT_EQ(out.transition.sizes(), y.sizes()) << c.VariantName();
    EXPECT_EQ(out.mu.sizes(), (std::vector<int64_t>{5, c.latent}));
    EXPECT_EQ(m->Sample(s, e, g, torch::randn({5, c.latent})).sizes(), y.sizes());
  }
}

TEST(Vae, OverfitsATinyBatch) {
  torch::manual_seed(1);
  const VaeConfig c = Tiny();
  AinbVae m(c);
  const torch::Tensor x = torch::randn({4, c.t_s + c.t_b + c.t_e, c.feature_dim});
  const torch::Tensor g = torch::eye(4);
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(3e-3));
  double first = 0, last = 0;
  for (int step = 0; step < 500; ++step) {
    const VaeOutput out = m->Forward(x.narrow(1, 0, c.t_s), x.narrow(1, c.t_s + c.t_b, c.t_e), x.narrow(1, c.t_s, c.t_b), g);
    const VaeLoss l = ComputeVaeLoss(out, x.narrow(1, c.t_s, c.t_b), 100.0, 0.001);
    opt.zero_grad();
    l.total.backward();
    opt.step();
    if (step == 0) first = l.mse.item<double>();
    last = l.mse.item<double>();
  }
  EXPECT_LT(last, 0.05 * first) << "first " << first << " last " << last;
  EXPECT_LT(last, 0.05);
}

TEST(Vae, SaveLoadGivesIdenticalOutputs) {
  torch::manual_seed(2);
  const VaeConfig c = Tiny();
  AinbVae a(c), b(c);
  a->eval();
  b->eval();
  const std::string dir = test::ScratchDir("vae_io");
  WriteSafetensors(dir + "/m.safetensors", ModuleToSafetensors(*a, false));
  LoadModuleTensors(*b, ReadSafetensors(dir + "/m.safetensors"), "m.safetensors");
  const torch::Tensor s = torch::randn({2, c.t_s, c.feature_dim}), e = torch::randn({2, c.t_e, c.feature_dim});
  const torch::Tensor g = torch::eye(4).narrow(0, 0, 2), z = torch::randn({2, c.latent});
  torch::NoGradGuard ng;
  EXPECT_TRUE(torch::equal(a->Sample(s, e, g, z), b->Sample(s, e, g, z)));
  // A model of another shape is refused with the tensor's name.
  VaeConfig other = c;
  other.dim = 16;
  other.ffn = 32;
  AinbVae wrong(other);
  try {
    LoadModuleTensors(*wrong, ReadSafetensors(dir + "/m.safetensors"), "m.safetensors");
    FAIL();
  } catch (const motion::Error& err) {
    EXPECT_NE(std::string(err.what()).find("the model needs"), std::string::npos);
  }
}

TEST(Safetensors, RoundTripHalfAndErrors) {
  const std::string dir = test::ScratchDir("safetensors");
  SafetensorsFile f;
  f.tensors["a"] = {{2, 3}, {1, 2, 3, 4, 5, -6.5f}, false};
  f.tensors["b"] = {{3}, {0.1f, 1000.0f, -2.25f}, true};
  f.metadata["note"] = "hello";
  WriteSafetensors(dir + "/x.safetensors", f);
  const SafetensorsFile g = ReadSafetensors(dir + "/x.safetensors");
  EXPECT_EQ(g.tensors.at("a").data, f.tensors.at("a").data);
  EXPECT_NEAR(g.tensors.at("b").data[0], 0.1f, 1e-4f);
  EXPECT_EQ(g.tensors.at("b").data[1], 1000.0f);
  EXPECT_EQ(g.tensors.at("b").data[2], -2.25f);
  EXPECT_EQ(g.metadata.at("note"), "hello");
  const std::string bytes = motion::ReadFileBytes(dir + "/x.safetensors");
  EXPECT_THROW(ParseSafetensors(bytes.substr(0, bytes.size() - 4), "cut"), motion::Error);
  EXPECT_THROW(ParseSafetensors("xx", "short"), motion::Error);
  std::string bad = bytes;
  bad.replace(bad.find("F32"), 3, "I64");
  EXPECT_THROW(ParseSafetensors(bad, "dtype"), motion::Error);
  EXPECT_THROW(ReadSafetensors(dir + "/missing.safetensors"), motion::Error);
  // Found by fuzz_safetensors: a data offset too large for an integer (JSON
  // parses it as 1.7e60) was converted to uint64 (undefined behaviour).
  try {
    ParseSafetensors(motion::ReadFileBytes(std::string(AINB_SOURCE_DIR) + "/tests/fuzz/regressions/safetensors_offset_1e60.safetensors"), "fuzz");
    ADD_FAILURE() << "a 1e60 data offset was accepted";
  } catch (const motion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not an integer in range"), std::string::npos) << e.what();
  }
}

// ---- MDM ----
#include "ml/mdm.h"

namespace {
MdmConfig TinyMdm() {
  MdmConfig c;
  c.feature_dim = 10;
  c.frames = 12;
  c.dim = 32;
  c.heads = 4;
  c.layers = 2;
  c.ffn = 64;
  c.diffusion_steps = 100;
  c.dropout = 0.0;
  c.actions = {"walk", "kick", "bow"};
  return c;
}
}  // namespace

TEST(Diffusion, CosineScheduleMatchesItsClosedForm) {
  const DiffusionSchedule s = DiffusionSchedule::Cosine(1000);
  ASSERT_EQ(s.alpha_bar.size(), 1000u);
  const double pi = 3.14159265358979323846, off = 0.008;
  auto f = [&](double t) { return std::pow(std::cos((t / 1000.0 + off) / (1 + off) * pi / 2), 2.0); };
  for (int t : {0, 10, 250, 500, 900}) EXPECT_NEAR(s.alpha_bar[t], f(t + 1) / f(0), 1e-9) << t;
  for (size_t t = 1; t < s.alpha_bar.size(); ++t) ASSERT_LT(s.alpha_bar[t], s.alpha_bar[t - 1]);
  EXPECT_LE(*std::max_element(s.betas.begin(), s.betas.end()), 0.999);
  // q(x_t | x0) with known noise.
  const torch::Tensor x0 = torch::ones({1, 2, 3}), noise = torch::full({1, 2, 3}, 2.0);
  const torch::Tensor xt = s.QSample(x0, torch::tensor({500}, torch::kLong), noise);
  EXPECT_NEAR(xt[0][0][0].item<double>(), std::sqrt(s.alpha_bar[500]) + 2.0 * std::sqrt(1 - s.alpha_bar[500]), 1e-5);
}

TEST(Diffusion, RespacedStepsAreEvenAndEndAtZero) {
  const DiffusionSchedule s = DiffusionSchedule::Cosine(1000);
  const auto r = s.Respaced(50);
  ASSERT_EQ(r.size(), 50u);
  EXPECT_EQ(r.front(), 999);
  EXPECT_EQ(r.back(), 0);
  for (size_t i = 1; i < r.size(); ++i) EXPECT_NEAR(r[i - 1] - r[i], 999.0 / 49.0, 1.0);
  EXPECT_EQ(s.Respaced(1000).size(), 1000u);
  EXPECT_EQ(s.Respaced(5000).size(), 1000u);
}

TEST(Diffusion, DdimAndDdpmLandOnAPerfectPrediction) {
  // With an exact x0 estimate, DDIM recovers the true noise, and the DDPM
  // posterior mean equals sqrt(ab_prev) x0 + sqrt(1-beta)(1-ab_prev)/sqrt(1-ab) eps.
  const DiffusionSchedule s = DiffusionSchedule::Cosine(100);
  const torch::Tensor x0 = torch::randn({2, 4});
  const torch::Tensor noise = torch::randn({2, 4});
  const int64_t t = 60;
  const double ab = s.alpha_bar[t], ab_prev = s.alpha_bar[t - 1], beta = s.betas[t];
  const torch::Tensor xt = std::sqrt(ab) * x0 + std::sqrt(1 - ab) * noise;
  // DDIM to t-1: x_{t-1} = sqrt(ab_prev) x0 + sqrt(1 - ab_prev) eps.
  const torch::Tensor eps = (xt - std::sqrt(ab) * x0) / std::sqrt(1 - ab);
  EXPECT_TRUE(torch::allclose(eps, noise, 1e-4, 1e-5));
  // DDPM posterior mean coefficients sum the closed form of Ho et al.
  const double c0 = std::sqrt(ab_prev) * beta / (1 - ab), ct = std::sqrt(1 - beta) * (1 - ab_prev) / (1 - ab);
  const torch::Tensor mean = c0 * x0 + ct * xt;
  const torch::Tensor expected = std::sqrt(ab_prev) * x0 + std::sqrt(1 - ab_prev) * noise * (std::sqrt(1 - beta) * std::sqrt(1 - ab) * (1 - ab_prev) / ((1 - ab) * std::sqrt(1 - ab_prev)));
  EXPECT_TRUE(torch::allclose(mean, expected, 1e-4, 1e-5));
}

TEST(Mdm, OverfitsOneMotionPerActionAndSamplesDeterministically) {
  torch::manual_seed(3);
  const MdmConfig c = TinyMdm();
  MdmDenoiser m(c);
  const DiffusionSchedule s = DiffusionSchedule::Cosine(c.diffusion_steps);
  const torch::Tensor x0 = torch::randn({3, c.frames, c.feature_dim});
  const torch::Tensor a = torch::tensor({0, 1, 2}, torch::kLong);
  torch::optim::Adam opt(m->parameters(), torch::optim::AdamOptions(2e-3));
  double first = 0, last = 0;
  for (int step = 0; step < 400; ++step) {
    const torch::Tensor t = torch::randint(0, c.diffusion_steps, {3}, torch::kLong);
    const torch::Tensor loss = torch::mse_loss(m->forward(s.QSample(x0, t, torch::randn_like(x0)), t, a), x0);
    opt.zero_grad();
    loss.backward();
    opt.step();
    if (step == 0) first = loss.item<double>();
    last = loss.item<double>();
  }
  EXPECT_LT(last, 0.1 * first);
  MdmSampleOptions o;
  o.steps = 20;
  o.seed = 7;
  int calls = 0;
  o.progress = [&](int k, int n) {
    EXPECT_EQ(n, 20);
    calls = k;
    return true;
  };
  const torch::Tensor a1 = SampleMdm(m, s, {1, 2}, o), a2 = SampleMdm(m, s, {1, 2}, o);
  EXPECT_EQ(calls, 20);
  EXPECT_TRUE(torch::equal(a1, a2)) << "a seed gives the same samples";
  // The sampled motion for action 1 approaches the memorised one.
  EXPECT_LT(torch::mse_loss(a1[0], x0[1]).item<double>(), 0.3);
  o.seed = 8;
  EXPECT_FALSE(torch::equal(SampleMdm(m, s, {1, 2}, o), a1));
  o.steps = c.diffusion_steps;  // full DDPM runs too
  o.progress = nullptr;
  EXPECT_EQ(SampleMdm(m, s, {0}, o).sizes(), (std::vector<int64_t>{1, c.frames, c.feature_dim}));
  // Cancel stops within a step.
  o.steps = 20;
  o.progress = [](int k, int) { return k < 3; };
  EXPECT_THROW(SampleMdm(m, s, {0}, o), std::runtime_error);
}

// Classifier-free guidance: scale 1 is plain conditional sampling, scale 0
// is sampling with the null action, and a model without a null action
// refuses any other scale.
TEST(Mdm, GuidanceScalesInterpolateBetweenNullAndActionPredictions) {
  torch::manual_seed(5);
  MdmConfig c = TinyMdm();
  c.null_action = true;
  MdmDenoiser m(c);
  const DiffusionSchedule s = DiffusionSchedule::Cosine(c.diffusion_steps);
  const int64_t null_row = static_cast<int64_t>(c.actions.size());
  EXPECT_EQ(m->action_embedding->weight.size(0), null_row + 1);
  MdmSampleOptions o;
  o.steps = 10;
  o.seed = 3;
  const torch::Tensor plain = SampleMdm(m, s, {1, 2}, o);
  const torch::Tensor null_plain = SampleMdm(m, s, {null_row, null_row}, o);
  o.guidance = 0.0;
  EXPECT_TRUE(torch::allclose(SampleMdm(m, s, {1, 2}, o), null_plain, 1e-4, 1e-4)) << "scale 0 = the null action";
  o.guidance = 3.0;
  double flops = 0.0;
  o.flops = &flops;
  const torch::Tensor guided = SampleMdm(m, s, {1, 2}, o);
  EXPECT_DOUBLE_EQ(flops, 10 * MdmForwardFlops(c, 4)) << "guided steps run action and null rows together";
  EXPECT_FALSE(torch::allclose(guided, plain, 1e-3, 1e-3));
  // One step from pure noise: the DDIM update is linear in x0, so the
  // guided sample is the extrapolation of the two single-pass samples.
  o.flops = nullptr;
  o.steps = 1;
  o.guidance = 1.0;
  const torch::Tensor one_cond = SampleMdm(m, s, {1}, o), one_null = SampleMdm(m, s, {null_row}, o);
  o.guidance = 3.0;
  EXPECT_TRUE(torch::allclose(SampleMdm(m, s, {1}, o), one_null + 3.0 * (one_cond - one_null), 1e-4, 1e-4));
  EXPECT_DOUBLE_EQ(DefaultGuidance(c), kDefaultGuidance);
  // Round trip of the flag through the config.
  EXPECT_TRUE(MdmConfig::FromJson(c.ToJson(), "cfg").null_action);
  c.null_action = false;
  EXPECT_FALSE(MdmConfig::FromJson(c.ToJson(), "cfg").null_action);
  EXPECT_DOUBLE_EQ(DefaultGuidance(c), 1.0);
  MdmDenoiser unguided(c);
  o.guidance = 2.0;
  EXPECT_THROW(SampleMdm(unguided, s, {1}, o), motion::Error);
}

// ---- Two-stage predictor on tiny random models (the pipeline, not quality) ----
#include "ml/predictor.h"
#include "motion/builtin_clip.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"
#include "motion/contacts.h"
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
// predictions measure 0.7-6.8 cm and 42-201 cm/s.
constexpr double kSeamPosBoundCm = 10.0, kSeamVelBoundCmS = 260.0;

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

// ---- Diversity sampler ----
#include "ml/sampler.h"

TEST(Sampler, RaisesTheMinimumPairwiseDistanceOverPriorSampling) {
  torch::manual_seed(21);
  const VaeConfig vc = Tiny();
  AinbVae vae(vc);
  vae->eval();
  for (auto& p : vae->parameters()) p.set_requires_grad(false);
  SamplerConfig sc;
  sc.samples = 5;
  sc.hidden = 64;
  sc.min_distance_scale = 2.0;
  DiversitySampler sampler(sc, vc);
  // Fixed conditions.
  const torch::Tensor start = torch::randn({6, vc.t_s, vc.feature_dim}), end = torch::randn({6, vc.t_e, vc.feature_dim});
  const torch::Tensor gait = torch::eye(4).index_select(0, torch::tensor({0, 1, 2, 3, 0, 1}, torch::kLong));
  auto min_dist = [&](bool use_sampler) {
    torch::NoGradGuard ng;
    torch::manual_seed(99);
    const torch::Tensor cond = vae->Condition(start, end, gait);
    const int64_t B = 6, L = sc.samples;
    auto rep = [&](const torch::Tensor& t) { return t.repeat_interleave(L, 0); };
    torch::Tensor z;
    if (use_sampler) {
      z = sampler(cond, torch::randn({B, vc.latent})).reshape({B * L, -1});
    } else {
      const auto [mu, logvar] = vae->Prior(cond);
      z = rep(mu) + torch::randn({B * L, vc.latent}) * rep((0.5 * logvar).exp());
    }
    const torch::Tensor y = vae->Decode(z, rep(cond), rep(start), rep(end)).view({B, L, -1});
    return MinPairwiseDistance(y).mean().item<double>();
  };
  const double random = min_dist(false);
  torch::optim::Adam opt(sampler->parameters(), torch::optim::AdamOptions(0.01));
  for (int step = 0; step < 150; ++step) {
    const SamplerLoss l = ComputeSamplerLoss(vae, sampler, start, end, gait, torch::randn({6, vc.latent}), 200.0, 1.0);
    opt.zero_grad();
    l.total.backward();
    opt.step();
  }
  const double learned = min_dist(true);
  EXPECT_GT(learned, random) << "sampler " << learned << " vs prior draws " << random;
  // The distance helper on a hand case: three points on a line.
  const torch::Tensor pts = torch::tensor({0.0f, 1.0f, 3.0f}).view({1, 3, 1});
  EXPECT_NEAR(MinPairwiseDistance(pts).item<double>(), 1.0, 1e-6);
}

#include "ml/transition_model.h"

// A sampler records the VAE it was trained for (tensor fingerprint): loaded
// beside another VAE it is refused with the fix, not used with wrong latents.
TEST(Sampler, IsRefusedBesideAnotherVae) {
  torch::manual_seed(5);
  const VaeConfig vc = Tiny();
  AinbVae a(vc), b(vc);
  SamplerConfig sc;
  sc.samples = 3;
  sc.hidden = 16;
  DiversitySampler sampler(sc, vc);
  const std::string dir = test::ScratchDir("sampler_pair");
  auto save_vae = [&](AinbVae& m, const std::string& path) {
    SafetensorsFile f = ModuleToSafetensors(*m, false);
    f.metadata = {{"model", "ainb_vae"}, {"config", vc.ToJson()}, {"feature_stats", motion::FeatureStats{
        std::vector<float>(motion::kFeatureDim, 0.0f), std::vector<float>(motion::kFeatureDim, 1.0f)}.ToJson()}};
    WriteSafetensors(path, f);
    return f;
  };
  const SafetensorsFile fa = save_vae(a, dir + "/a.safetensors");
  save_vae(b, dir + "/b.safetensors");
  SafetensorsFile sf = ModuleToSafetensors(*sampler, false);
  sf.metadata = {{"model", "ainb_sampler"}, {"config", sc.ToJson()}, {"vae_fingerprint", TensorFingerprint(fa)}};
  WriteSafetensors(dir + "/s.safetensors", sf);
  EXPECT_NE(TensorFingerprint(fa), TensorFingerprint(ReadSafetensors(dir + "/b.safetensors")));
  EXPECT_EQ(TensorFingerprint(fa), TensorFingerprint(ReadSafetensors(dir + "/a.safetensors")));
  EXPECT_NO_THROW(TransitionModel::Load(dir + "/a.safetensors", dir + "/s.safetensors"));
  try {
    TransitionModel::Load(dir + "/b.safetensors", dir + "/s.safetensors");
    FAIL() << "a sampler for another VAE loaded";
  } catch (const motion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("trained for another AinB-VAE"), std::string::npos) << e.what();
  }
}

#include "ml/torch_fk.h"
#include "motion/dataset.h"

TEST(TorchFk, FeaturePositionsMatchTheClipsForwardKinematics) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const int first = 20, length = 12, reference = 4;
  std::vector<float> f = motion::EncodeWindow(walk, first, length, reference);
  const torch::Tensor x = torch::from_blob(f.data(), {1, length, motion::kFeatureDim}).clone();
  const torch::Tensor p = FeaturePositions(x, walk.GetSkeleton());
  ASSERT_EQ(p.sizes(), (std::vector<int64_t>{1, length, motion::kCanonicalJointCount, 3}));
  // The same window canonicalised on its reference frame, by motion's FK.
  const motion::Clip canon = motion::Canonicalize(walk.Slice(first, length), reference);
  const std::vector<glm::vec3> expected = motion::GlobalPositions(canon);
  float worst = 0.0f;
  for (int t = 0; t < length; ++t)
    for (int j = 0; j < motion::kCanonicalJointCount; ++j) {
      const glm::vec3 e = expected[static_cast<size_t>(t) * motion::kCanonicalJointCount + j];
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(p[0][t][j][k].item<float>() - e[k]));
    }
  EXPECT_LT(worst, 1e-4f);
  EXPECT_THROW(FeaturePositions(torch::zeros({2, 10}), walk.GetSkeleton()), motion::Error);
}

TEST(TorchFk, FootContactLossIsTheFootSpeedWhereTheRealFootIsPlanted) {
  // Real: every joint still on the floor. Predicted: the same, sliding
  // along x at 0.3 m/s (0.01 m per frame at 30 fps).
  const int T = 6, J = motion::kCanonicalJointCount;
  torch::Tensor real = torch::zeros({1, T, J, 3});
  torch::Tensor predicted = real.clone();
  for (int t = 0; t < T; ++t) predicted[0][t].select(-1, 0).fill_(0.01f * t);
  EXPECT_NEAR(FootContactLoss(predicted, real, 30.0f).item<float>(), 0.3f * 20 / 21, 1e-4f);  // 20 contact steps, +1 in the denominator
  EXPECT_NEAR(FootContactLoss(real, real, 30.0f).item<float>(), 0.0f, 1e-4f);
  // Real feet in the air: no contact, no loss, however the prediction slides.
  torch::Tensor lifted = real.clone();
  lifted.select(-1, 1).fill_(0.5f);
  EXPECT_NEAR(FootContactLoss(predicted, lifted, 30.0f).item<float>(), 0.0f, 1e-6f);
  // Differentiable in the prediction.
  predicted.requires_grad_(true);
  FootContactLoss(predicted, real, 30.0f).backward();
  EXPECT_GT(predicted.grad().abs().sum().item<float>(), 0.0f);
}

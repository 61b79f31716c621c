// The network blocks, the AinB-VAE and its diversity sampler on tiny models.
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
#include "tiny_models.h"

using namespace ainb;
using namespace ainb::ml;

namespace {
VaeConfig Tiny(VaeDecoder decoder = VaeDecoder::kOwmCrossAttention, bool ofe = true) {
  return test_models::TinyVaeConfig(decoder, ofe);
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

// DLow-style diversity sampler for AinB-VAE: one noise eps is mapped to L
// latents z_l = a_l(c) * eps + b_l(c) (diagonal a_l) from the condition
// features c, with the VAE frozen. ml-internal (torch).
#pragma once

#include <torch/torch.h>

#include "ml/ainb_vae.h"

namespace ainb::ml {

struct SamplerConfig {
  int64_t samples = 10;  // L
  int64_t hidden = 256;
  double min_distance_scale = 20.0;  // sigma of exp(-d_min / sigma), normalised-feature units
  std::string ToJson() const;
  static SamplerConfig FromJson(const std::string& json, const std::string& what);
};

struct DiversitySamplerImpl : torch::nn::Module {
  DiversitySamplerImpl(const SamplerConfig& s, const VaeConfig& vae);
  // condition (B, 3*dim), eps (B, latent) -> z (B, L, latent), plus the
  // per-sample Gaussians (b: mean, log_a: log std) for the KL term.
  torch::Tensor forward(const torch::Tensor& condition, const torch::Tensor& eps, torch::Tensor* mean = nullptr,
                        torch::Tensor* log_std = nullptr);
  SamplerConfig config;
  int64_t latent;
  Mlp net{nullptr};
};
TORCH_MODULE(DiversitySampler);

// Minimum pairwise L2 distance among the L samples of each condition:
// x (B, L, ...) -> (B).
torch::Tensor MinPairwiseDistance(const torch::Tensor& x);

struct SamplerLoss {
  torch::Tensor total, diversity, kl, min_distance;
};
// w_div * mean(exp(-d_min / sigma)) + w_kl * mean_b sum_l KL(N(b_l, a_l^2) || prior).
SamplerLoss ComputeSamplerLoss(AinbVae& vae, DiversitySampler& sampler, const torch::Tensor& start, const torch::Tensor& end,
                               const torch::Tensor& gait, const torch::Tensor& eps, double w_div, double w_kl);

}  // namespace ainb::ml

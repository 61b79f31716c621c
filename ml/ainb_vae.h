// AinB-VAE (Gu, Zhang & Kuriyama): action-conditioned in-betweening CVAE
// with an orientation-warping module. ml-internal (torch).
#pragma once

#include <torch/torch.h>

#include "ml/contact_head.h"
#include "ml/nn.h"
#include "ml/vae_config.h"
#include "motion/dataset.h"

namespace ainb::ml {

// Encodes a short context (start or end frames) into one feature through a
// learnable token prepended to the frames.
struct ContextEncoderImpl : torch::nn::Module {
  ContextEncoderImpl(const VaeConfig& c, bool causal_periodic_bias);
  // frames: (B, T, feature_dim) -> (B, dim)
  torch::Tensor forward(const torch::Tensor& frames);
  VaeConfig config;
  bool causal;
  torch::nn::Linear input{nullptr};
  torch::Tensor token;
  torch::nn::ModuleList blocks;
  torch::nn::LayerNorm out_norm{nullptr};
};
TORCH_MODULE(ContextEncoder);

struct VaeOutput {
  torch::Tensor transition;          // (B, T_b, feature_dim), normalised features
  torch::Tensor contact_logits;      // (B, T_b, 4) with config.contact_head, else undefined
  torch::Tensor mu, logvar;          // posterior (training) or prior (sampling)
  torch::Tensor prior_mu, prior_logvar;
};

// Decoded frames and, with a contact head, their foot-contact logits.
struct VaeDecoded {
  torch::Tensor frames;          // (B, T_b, feature_dim), normalised
  torch::Tensor contact_logits;  // (B, T_b, 4), motion::FootJointSlot order; undefined without a head
};

struct AinbVaeImpl : torch::nn::Module {
  explicit AinbVaeImpl(const VaeConfig& c);
  // The normalisation of the features (the model file's); needed only to
  // decode with config.stance_root (metres for its FK). Not module state:
  // never saved with the tensors.
  void SetFeatureStats(const motion::FeatureStats& stats);

  // Condition features of (start, end, gait): (B, 3*dim) = [F^s, F^e, F^a].
  torch::Tensor Condition(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& gait_one_hot);
  // The learnable prior's (mu, logvar) from the condition.
  std::pair<torch::Tensor, torch::Tensor> Prior(const torch::Tensor& condition);
  // Decodes T_b frames from z (B, latent) given the condition and contexts.
  torch::Tensor Decode(const torch::Tensor& z, const torch::Tensor& condition, const torch::Tensor& start,
                       const torch::Tensor& end);
  VaeDecoded DecodeWithContacts(const torch::Tensor& z, const torch::Tensor& condition, const torch::Tensor& start,
                                const torch::Tensor& end);
  // Training pass: posterior from the true transition, reparameterised z.
  VaeOutput Forward(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& transition,
                    const torch::Tensor& gait_one_hot);
  // Sampling: z from the learnable prior with the given noise (B, latent).
  torch::Tensor Sample(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& gait_one_hot,
                       const torch::Tensor& noise);
  VaeDecoded SampleWithContacts(const torch::Tensor& start, const torch::Tensor& end, const torch::Tensor& gait_one_hot,
                                const torch::Tensor& noise);

  VaeConfig config;
  ContextEncoder start_encoder{nullptr}, end_encoder{nullptr}, inbetween_encoder{nullptr};
  Mlp action_encoder{nullptr}, posterior{nullptr}, prior{nullptr};
  Mlp ofe_start{nullptr}, ofe_end{nullptr}, offset_regressor{nullptr};
  torch::nn::Linear z_token{nullptr}, condition_query{nullptr}, output{nullptr};
  torch::nn::Linear contact_head{nullptr};  // with config.contact_head
  torch::nn::ModuleList decoder;
  torch::nn::LayerNorm out_norm{nullptr};
  torch::Tensor query_pe;  // buffer (T_b, dim)
  torch::Tensor feature_mean, feature_std;  // (feature_dim), CPU, from SetFeatureStats
};
TORCH_MODULE(AinbVae);

// The loss of the paper: w_mse * MSE + w_kl * KL(posterior || prior).
// root_weight > 1 weights the 3 root-translation features (the last three)
// up in the MSE: with 144 rotation features they otherwise barely count, and
// the transition then misses where the end context stands.
struct VaeLoss {
  torch::Tensor total, mse, kl;
};
VaeLoss ComputeVaeLoss(const VaeOutput& out, const torch::Tensor& target, double w_mse, double w_kl,
                       double root_weight = 1.0);

}  // namespace ainb::ml

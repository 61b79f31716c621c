// Action-conditioned motion diffusion model (MDM, Tevet et al. 2023): a
// Transformer-encoder denoiser predicting the clean motion x0 from
// (x_t, t, action), a cosine noise schedule, full DDPM and respaced DDIM
// sampling. ml-internal (torch).
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "ml/nn.h"
#include "motion/dataset.h"

namespace ainb::ml {

struct MdmConfig {
  int64_t feature_dim = 147;
  int64_t frames = 60;
  int64_t dim = 128, heads = 4, layers = 4, ffn = 256;
  int64_t diffusion_steps = 1000;
  double dropout = 0.1;
  std::vector<std::string> actions;  // the future-action vocabulary, index = embedding row
  // Classifier-free guidance: one more embedding row (index actions.size())
  // for "no action", trained by dropping labels; false in older weights.
  bool null_action = false;
  // A contact head: 4 foot-contact logits per frame of the x0 estimate
  // (ml/contact_head.h); false in older weights.
  bool contact_head = false;
  // How the features hold the root's horizontal translation
  // (motion/dataset.h); kPosition in older weights.
  motion::RootEncoding root = motion::RootEncoding::kPosition;

  std::string ToJson() const;
  static MdmConfig FromJson(const std::string& json, const std::string& what);
};

// Cosine schedule (Nichol & Dhariwal 2021): alpha_bar(t) = f(t)/f(0),
// f(t) = cos^2(((t/T) + s)/(1 + s) * pi/2), s = 0.008, betas clipped at 0.999.
// Index t = 0 .. T-1 is the t+1-th noising step.
struct DiffusionSchedule {
  int64_t steps = 0;
  std::vector<double> betas, alpha_bar;  // per step
  static DiffusionSchedule Cosine(int64_t steps);
  // x_t = sqrt(alpha_bar_t) x0 + sqrt(1 - alpha_bar_t) noise, t: (B) long.
  torch::Tensor QSample(const torch::Tensor& x0, const torch::Tensor& t, const torch::Tensor& noise) const;
  // Evenly spaced timesteps, descending, count in [1, steps]; count == steps is every step.
  std::vector<int64_t> Respaced(int64_t count) const;
};

// The denoiser's estimate of the clean motion and, with a contact head,
// its foot-contact logits.
struct MdmEstimate {
  torch::Tensor x0;              // (B, frames, feature_dim), normalised
  torch::Tensor contact_logits;  // (B, frames, 4), motion::FootJointSlot order; undefined without a head
};

struct MdmDenoiserImpl : torch::nn::Module {
  explicit MdmDenoiserImpl(const MdmConfig& c);
  // x_t (B, frames, feature_dim), t (B) long, action (B) long -> x0 estimate.
  torch::Tensor forward(const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor& action);
  MdmEstimate Estimate(const torch::Tensor& x_t, const torch::Tensor& t, const torch::Tensor& action);
  MdmConfig config;
  torch::nn::Linear input{nullptr}, output{nullptr};
  torch::nn::Linear contact_head{nullptr};  // with config.contact_head
  Mlp time_mlp{nullptr};
  torch::nn::Embedding action_embedding{nullptr};
  torch::nn::ModuleList blocks;
  torch::nn::LayerNorm out_norm{nullptr};
  torch::Tensor frame_pe;  // buffer (frames + 1, dim)
};
TORCH_MODULE(MdmDenoiser);

// Sinusoidal embedding of diffusion timesteps (B) -> (B, dim).
torch::Tensor TimestepEmbedding(const torch::Tensor& t, int64_t dim);

struct MdmSampleOptions {
  int64_t steps = 50;   // == schedule steps: full DDPM (stochastic); fewer: DDIM on respaced steps
  // DDIM's noise on respaced steps, [0, 1] (Song et al. 2021, eq. 16):
  // 0 = deterministic DDIM; 1 = each step draws with the DDPM posterior's
  // variance between the two respaced steps (ancestral sampling). Ignored
  // by the full chain, which is DDPM.
  double eta = 0.0;
  uint64_t seed = 0;
  // Classifier-free guidance scale s: x0 = x0(no action) + s (x0(action) -
  // x0(no action)). 1 = plain conditional sampling (one pass per step);
  // other values need a model with null_action (else std::invalid_argument)
  // and cost a second batch row per sample.
  double guidance = 1.0;
  // Called after each denoising step (k of n); return false to cancel.
  std::function<bool(int, int)> progress;
  // Achieved denoiser FLOP count is added here when non-null (for the bench).
  double* flops = nullptr;
  // Non-null with a contact head: receives the last denoising step's
  // contact logits (B, frames, 4) (guided: the conditional rows').
  torch::Tensor* contact_logits = nullptr;
};

// The standard deviation of the noise a DDIM step from alpha_bar `ab` to
// `ab_prev` (> ab; 1 = the last step) adds at noise level eta:
// eta * sqrt((1 - ab_prev) / (1 - ab) * (1 - ab / ab_prev)). At eta = 1
// between adjacent steps it is the DDPM posterior's.
double DdimNoiseStd(double ab, double ab_prev, double eta);

// Samples one motion per action (B = actions.size()), normalised features.
// Throws motion::Cancelled when progress returns false.
torch::Tensor SampleMdm(MdmDenoiser& model, const DiffusionSchedule& schedule, const std::vector<int64_t>& actions,
                        const MdmSampleOptions& options);

// The guidance scale a prediction uses when none is given: kDefaultGuidance
// for models trained with a null action, 1 otherwise.
constexpr double kDefaultGuidance = 1.5;
double DefaultGuidance(const MdmConfig& c);

// FLOPs of one denoiser forward pass for a batch (matrix products only).
double MdmForwardFlops(const MdmConfig& c, int64_t batch);

}  // namespace ainb::ml

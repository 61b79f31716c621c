// Training windows as tensors. ml-internal (torch).
#pragma once

#include <vector>

#include <torch/torch.h>

#include "ml/vae_config.h"
#include "motion/dataset.h"

namespace ainb::ml {

// In-betweening windows (T_s + T_b + T_e frames of gait clips) as the VAE
// and the sampler see them.
struct WindowTensor {
  torch::Tensor x;     // (N, T_s + T_b + T_e, feature_dim), normalised
  torch::Tensor gait;  // (N, gaits) one-hot
};

// Canonicalised on the last start frame only: the end keeps its heading
// relative to the start (the orientation change the model must learn).
WindowTensor BuildInbetweenWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                   const motion::FeatureStats& stats, const VaeConfig& c);

}  // namespace ainb::ml

// Training windows as tensors. ml-internal (torch).
#pragma once

#include <vector>

#include "motion/join.h"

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

// Inference input of a transition model: the history's last t_s frames,
// t_b copies of its last frame (placeholders) and the target's first t_e
// frames, canonicalised on the last start frame and normalised. Appends
// (t_s + t_b + t_e) * kFeatureDim floats to `out`.
void AppendTransitionWindow(const motion::Clip& history, const motion::Clip& target, int t_s, int t_b, int t_e,
                            const motion::FeatureStats& stats, std::vector<float>& out);

// A model's normalised transition features (t_b frames, the canonical frame
// of the history's last frame) back in the world: denormalised, decoded on
// the history's skeleton, placed after the history; with correct_join the
// join mismatch with the history and the target is spread over it
// (motion::JoinTransition). `gaps` (may be null) receives the raw mismatch.
motion::Clip TransitionToWorld(std::vector<float> features, int t_b, const motion::Clip& history, const motion::Clip& target,
                               const motion::FeatureStats& stats, bool correct_join, motion::JoinGaps* gaps);

}  // namespace ainb::ml

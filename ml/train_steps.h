// The losses of one training step of the VAE and the MDM, apart from their
// loops and their modules (the model is a function). Every tensor they make
// is on their input's device, so they train on any --device.
// ml-internal (torch).
#pragma once

#include <functional>

#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/mdm.h"
#include "ml/train_mdm.h"
#include "ml/train_vae.h"

namespace ainb::ml {

// Normalised features back to units: x * std + mean (both on x's device).
struct FeatureScale {
  torch::Tensor mean, std;
};

struct VaeStepLoss {
  torch::Tensor total, mse, kl;
  torch::Tensor foot;  // defined with o.w_foot > 0
  torch::Tensor pos;   // defined with o.w_pos > 0
  torch::Tensor contact;  // defined with a contact head and labels
};
// x: (B, T_s + T_b + T_e, features) normalised windows, g: (B, gaits);
// contacts: the rule's contacts of the transition frames (B, T_b, 4), or
// undefined (no contact term). With o.only_contact_head the total is the
// contact term alone.
// o supplies the weights (w_mse, w_kl, w_root, w_foot, w_pos) and the config.
// The model: (start, end, transition, gait) -> VaeOutput (AinbVaeImpl::Forward).
using VaeForward = std::function<VaeOutput(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&, const torch::Tensor&)>;
VaeStepLoss VaeTrainingLoss(const VaeForward& model, const VaeTrainOptions& o, const FeatureScale& scale,
                            const torch::Tensor& x, const torch::Tensor& g, const torch::Tensor& contacts = {});

// The imposed-turn term of a step: the transitions `model` decodes from its
// learnable prior with `noise` (B, latent; the latents detached, so the
// term trains the decoder and the condition encoders, never the prior) for
// the normalised conditions x
// (B, T_s + T_b + T_e, features; middles are placeholders) and gaits g,
// framed by the last start frame and the first end frame, through
// ml::StanceFootLoss (Walk and Step windows grounded).
torch::Tensor ImposedTurnLoss(AinbVaeImpl& model, const VaeConfig& c, const FeatureScale& scale, const torch::Tensor& x,
                              const torch::Tensor& g, const torch::Tensor& noise);

struct MdmStepLoss {
  torch::Tensor total, mse;
  torch::Tensor vel;   // defined with o.w_vel > 0
  torch::Tensor foot;  // defined with o.w_foot > 0
  torch::Tensor contact;  // defined with a contact head and labels
};
// x0: (B, frames, features) normalised, a: (B) action labels; a random
// diffusion step and noise per window; drop_labels applies the
// classifier-free dropout (training only).
// contacts: the rule's contacts of x0's frames (B, frames, 4) or undefined.
// The denoiser: (x_t, t, action) -> estimate (MdmDenoiserImpl::Estimate); c its config.
using MdmDenoise = std::function<MdmEstimate(const torch::Tensor&, const torch::Tensor&, const torch::Tensor&)>;
MdmStepLoss MdmTrainingLoss(const MdmDenoise& model, const MdmConfig& c, const DiffusionSchedule& schedule,
                            const MdmTrainOptions& o, const FeatureScale& scale, const torch::Tensor& x0, torch::Tensor a,
                            bool drop_labels, const torch::Tensor& contacts = {});

}  // namespace ainb::ml

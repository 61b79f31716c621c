// The stance root (VaeConfig::stance_root): the decoded root's horizontal
// path replaced by the one the planted feet imply, so a foot the model's
// own contact head calls planted does not slide by construction. A
// departure from the paper (its decoder outputs the root directly); the
// README's "Departures" says so. ml-internal (torch).
#pragma once

#include <torch/torch.h>

#include "ml/vae_config.h"

namespace ainb::ml {

// StanceRoot's settings; a model file's config holds them (VaeConfig, whose
// defaults these are).
struct StanceRootParams {
  // How much of the end residual every frame takes beyond its share of
  // unplanted time, >= 0: 0 puts all of it into the frames where the
  // contact head is least sure a foot is down (a run's flight, a walk's
  // weight shifts), where a root step slides the fewest planted feet; where
  // every frame is equally sure, it spreads evenly whatever the floor.
  double residual_floor = VaeConfig{}.stance_residual_floor;
  // Half-width (frames, >= 0) of the centred moving average the per-frame
  // shares go through (edges repeated; 0 = none): a residual concentrated
  // in a frame or two would be a jump of the root.
  int64_t residual_smoothing = VaeConfig{}.stance_residual_smoothing;
};
inline StanceRootParams StanceRootParamsOf(const VaeConfig& c) { return {c.stance_residual_floor, c.stance_residual_smoothing}; }

// frames: (B, T, kFeatureDim) decoded transition frames, denormalised,
// root X/Z as positions in metres (motion::RootEncoding::kPosition);
// last_start: (B, 1, kFeatureDim) the last start-context frame, the same
// units; contact_logits: (B, T, 4) the model's foot contacts of those
// frames (motion::FootJointSlot order; used detached, as weights only).
// Per frame t, the root's horizontal step is a blend, by the most certain
// contact's probability a(t), of the decoded step and the step that keeps
// the planted joints still (minus their root-relative displacement,
// contact-weighted, from FK on the canonical skeleton). What that path
// misses of the decoded last frame's root is added back as a ramp,
// weighted by (1 - a(t)) + params.residual_floor (smoothed over
// params.residual_smoothing frames either side), so the last frame's root
// is the decoded one and the seam into the end context is unchanged.
// Returns frames with root X/Z replaced (Y, rotations untouched);
// differentiable in frames (rotations and root).
torch::Tensor StanceRoot(const torch::Tensor& frames, const torch::Tensor& last_start, const torch::Tensor& contact_logits,
                         const StanceRootParams& params = {});

}  // namespace ainb::ml

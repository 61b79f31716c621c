// Forward kinematics on feature tensors, differentiable, for geometric
// losses (foot contact). ml-internal: includes torch.
#pragma once

#include <torch/torch.h>

#include "motion/dataset.h"
#include "motion/skeleton.h"

namespace ainb::ml {

// (..., kFeatureDim) features, denormalised (6D local rotations of the 24
// canonical joints, root translation in metres, the layout of
// motion::EncodeWindow) -> (..., 24, 3) global joint positions in metres, on
// `skeleton`'s rest offsets (canonical topology, parents before children).
torch::Tensor FeaturePositions(const torch::Tensor& features, const motion::Skeleton& skeleton);

// Denormalised (..., frames, kFeatureDim) features of `root` encoding ->
// the same with the root X/Z as positions (motion::RootVelocitiesToPositions,
// differentiable); kPosition returns `features` itself.
torch::Tensor RootAsPositions(const torch::Tensor& features, motion::RootEncoding root);

// MDM's foot-contact term with the contacts of the real motion: the mean
// horizontal speed (m/s) of the predicted ankles and toes over the
// velocity steps where the real foot joint is in contact (below the
// contact heights of motion::ContactParams and slower than its speed
// threshold). Positions (B, T, 24, 3), T >= 2, the same frames for both.
torch::Tensor FootContactLoss(const torch::Tensor& predicted_positions, const torch::Tensor& real_positions, float fps);

}  // namespace ainb::ml

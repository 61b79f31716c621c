#include "ml/stance_root.h"

#include <algorithm>
#include <string>

#include "ml/torch_fk.h"
#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/skeleton.h"

namespace ainb::ml {

torch::Tensor StanceRoot(const torch::Tensor& frames, const torch::Tensor& last_start, const torch::Tensor& contact_logits,
                         const StanceRootParams& params) {
  const int64_t F = motion::kFeatureDim;
  if (frames.dim() != 3 || frames.size(-1) != F || last_start.dim() != 3 || last_start.size(1) != 1 ||
      last_start.size(0) != frames.size(0) || last_start.size(-1) != F || contact_logits.dim() != 3 ||
      contact_logits.size(0) != frames.size(0) || contact_logits.size(1) != frames.size(1) ||
      contact_logits.size(2) != motion::kFootSlotCount)
    throw motion::Error("stance root: needs (B, T, " + std::to_string(F) + ") frames, (B, 1, " + std::to_string(F) +
                        ") last start frame and (B, T, 4) contact logits");
  if (!(params.residual_floor >= 0.0) || params.residual_smoothing < 0)
    throw motion::Error("stance root: needs a residual floor >= 0 and a smoothing >= 0");
  const int64_t T = frames.size(1);
  const auto long_options = torch::TensorOptions().dtype(torch::kLong).device(frames.device());
  std::vector<int64_t> slots;
  for (int s = 0; s < motion::kFootSlotCount; ++s) slots.push_back(motion::FootSlotJoint(s));
  const torch::Tensor feet_index = torch::tensor(slots, long_options);
  const torch::Tensor xz = torch::tensor(std::vector<int64_t>{0, 2}, long_options);

  const torch::Tensor all = torch::cat({last_start, frames}, 1);  // (B, T + 1, F)
  const torch::Tensor feet = FeaturePositions(all, motion::CanonicalSkeleton()).index_select(2, feet_index);  // (B, T+1, 4, 3)
  const torch::Tensor root_xz = all.narrow(-1, F - 3, 3).index_select(-1, xz);  // (B, T + 1, 2)
  const torch::Tensor relative = feet.index_select(-1, xz) - root_xz.unsqueeze(2);  // (B, T + 1, 4, 2)
  const torch::Tensor moved = relative.narrow(1, 1, T) - relative.narrow(1, 0, T);  // (B, T, 4, 2)
  const torch::Tensor c = torch::sigmoid(contact_logits.detach().to(frames.dtype()));  // (B, T, 4)
  const torch::Tensor stance_step = -(c.unsqueeze(-1) * moved).sum(2) / c.sum(-1, true).clamp_min(1e-6);  // (B, T, 2)
  const torch::Tensor a = std::get<0>(c.max(-1, true));  // (B, T, 1)
  const torch::Tensor decoded_step = root_xz.narrow(1, 1, T) - root_xz.narrow(1, 0, T);
  torch::Tensor path = root_xz.narrow(1, 0, 1) + (a * stance_step + (1.0 - a) * decoded_step).cumsum(1);  // (B, T, 2)
  const torch::Tensor residual = root_xz.narrow(1, T, 1) - path.narrow(1, T - 1, 1);  // (B, 1, 2)
  torch::Tensor share = (1.0 - a) + std::max(params.residual_floor, 1e-6);  // (B, T, 1); 0: still a ramp where every frame is planted
  if (params.residual_smoothing > 0) {
    namespace nnf = torch::nn::functional;
    const int64_t r = params.residual_smoothing;
    const torch::Tensor padded = nnf::pad(share.transpose(1, 2), nnf::PadFuncOptions({r, r}).mode(torch::kReplicate));  // (B, 1, T + 2r)
    share = nnf::avg_pool1d(padded, nnf::AvgPool1dFuncOptions(2 * r + 1).stride(1)).transpose(1, 2);
  }
  path = path + residual * (share.cumsum(1) / share.sum(1, true));
  const torch::Tensor root = torch::stack({path.select(-1, 0), frames.select(-1, F - 2), path.select(-1, 1)}, -1);
  return torch::cat({frames.narrow(-1, 0, F - 3), root}, -1);
}

}  // namespace ainb::ml

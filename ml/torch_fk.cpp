#include "ml/torch_fk.h"

#include <array>

#include "motion/contacts.h"
#include "motion/dataset.h"
#include "motion/error.h"

namespace ainb::ml {
namespace {
// Gram-Schmidt, as motion::QuatFromRot6D: (..., 6) -> the rotation's
// columns c0, c1, c2, each (..., 3).
std::array<torch::Tensor, 3> Rot6DColumns(const torch::Tensor& six) {
  namespace F = torch::nn::functional;
  const torch::Tensor c0 = F::normalize(six.narrow(-1, 0, 3), F::NormalizeFuncOptions().dim(-1).eps(1e-8));
  const torch::Tensor b = six.narrow(-1, 3, 3);
  const torch::Tensor c1 = F::normalize(b - (c0 * b).sum(-1, true) * c0, F::NormalizeFuncOptions().dim(-1).eps(1e-8));
  return {c0, c1, torch::cross(c0, c1, -1)};
}
}  // namespace

torch::Tensor RootAsPositions(const torch::Tensor& features, motion::RootEncoding root) {
  if (root == motion::RootEncoding::kPosition) return features;
  const int64_t D = motion::kFeatureDim;
  torch::Tensor dx = features.narrow(-1, D - 3, 1), dz = features.narrow(-1, D - 1, 1);
  if (root == motion::RootEncoding::kHeadingVelocity) {
    // Each frame's displacement back from its own heading (motion::DecodeRoot):
    // the root's forward column c2 on the ground gives (sin, cos) of it.
    const torch::Tensor forward = Rot6DColumns(features.narrow(-1, 0, 6))[2];
    const torch::Tensor fx = forward.narrow(-1, 0, 1), fz = forward.narrow(-1, 2, 1);
    const torch::Tensor ground = (fx * fx + fz * fz).sqrt();
    const torch::Tensor flat = ground < 1e-6;  // heading 0, as motion::HeadingOfRotation
    const torch::Tensor sin = torch::where(flat, torch::zeros_like(fx), fx / ground.clamp_min(1e-6));
    const torch::Tensor cos = torch::where(flat, torch::ones_like(fz), fz / ground.clamp_min(1e-6));
    const torch::Tensor x_along = cos * dx + sin * dz;
    dz = -sin * dx + cos * dz;
    dx = x_along;
  }
  const torch::Tensor x = dx.cumsum(-2), z = dz.cumsum(-2);
  return torch::cat({features.narrow(-1, 0, D - 3), x, features.narrow(-1, D - 2, 1), z}, -1);
}

torch::Tensor FeaturePositions(const torch::Tensor& features, const motion::Skeleton& skeleton) {
  const int64_t J = motion::kCanonicalJointCount;
  if (features.size(-1) != motion::kFeatureDim || skeleton.JointCount() != J)
    throw motion::Error("FK: needs " + std::to_string(motion::kFeatureDim) + " features per frame on the canonical skeleton");
  std::vector<int64_t> lead(features.sizes().begin(), features.sizes().end() - 1);
  std::vector<int64_t> rot_shape = lead;
  rot_shape.insert(rot_shape.end(), {J, 6});
  const torch::Tensor six = features.narrow(-1, 0, 6 * J).reshape(rot_shape);
  const std::array<torch::Tensor, 3> c = Rot6DColumns(six);
  const torch::Tensor local = torch::stack({c[0], c[1], c[2]}, -1);  // (..., J, 3, 3), columns
  const torch::Tensor root = features.narrow(-1, 6 * J, 3);
  std::vector<float> offset_values;
  for (const glm::vec3& o : skeleton.rest_offsets_m) offset_values.insert(offset_values.end(), {o.x, o.y, o.z});
  const torch::Tensor offsets = torch::tensor(offset_values, features.options()).view({J, 3});
  std::vector<torch::Tensor> global_rot(J), pos(J);
  for (int64_t j = 0; j < J; ++j) {
    const torch::Tensor r = local.select(-3, j);
    const int p = skeleton.parents[j];
    if (p < 0) {
      global_rot[j] = r;
      pos[j] = root;
      continue;
    }
    pos[j] = pos[p] + torch::matmul(global_rot[p], offsets[j]);
    global_rot[j] = torch::matmul(global_rot[p], r);
  }
  return torch::stack(pos, -2);
}

namespace {

// The four foot joints the contact rule measures (ankles, then toes), their
// contact heights, and per velocity step their horizontal speed (m/s) and
// the higher of the step's two heights above the floor.
struct FootSteps {
  torch::Tensor limit;   // (4) contact heights, m
  torch::Tensor y;       // (B, T, 4) heights above the floor, m
  torch::Tensor step_y;  // (B, T-1, 4)
  torch::Tensor speed;   // (B, T-1, 4)
};
FootSteps MeasureFootSteps(const torch::Tensor& positions, float fps) {
  const motion::ContactParams c;
  const std::vector<int64_t> joints = {motion::kLeftAnkle, motion::kRightAnkle, motion::kLeftFoot, motion::kRightFoot};
  const std::vector<double> heights = {c.ankle_height_threshold_m, c.ankle_height_threshold_m, c.toe_height_threshold_m,
                                       c.toe_height_threshold_m};
  const torch::Tensor idx = torch::tensor(joints, torch::TensorOptions(torch::kLong).device(positions.device()));
  const torch::Tensor p = positions.index_select(-2, idx);  // (B, T, 4, 3)
  const int64_t T = p.size(1);
  FootSteps m;
  m.limit = torch::tensor(heights, positions.options());
  m.y = p.select(-1, 1) - c.floor_height_m;
  m.step_y = torch::maximum(m.y.narrow(1, 0, T - 1), m.y.narrow(1, 1, T - 1));
  const torch::Tensor v = (p.narrow(1, 1, T - 1) - p.narrow(1, 0, T - 1)) * fps;
  m.speed = (v.select(-1, 0).pow(2) + v.select(-1, 2).pow(2) + 1e-10).sqrt();
  return m;
}

}  // namespace

torch::Tensor PositionL1(const torch::Tensor& predicted_positions, const torch::Tensor& real_positions) {
  return (predicted_positions - real_positions).abs().mean();
}

torch::Tensor FootContactLoss(const torch::Tensor& predicted, const torch::Tensor& real, float fps) {
  const motion::ContactParams c;
  const FootSteps r = MeasureFootSteps(real, fps);
  const torch::Tensor in_contact =
      ((r.step_y < r.limit) & (r.speed < c.contact_speed_threshold_m_s)).to(real.scalar_type()).detach();
  return (MeasureFootSteps(predicted, fps).speed * in_contact).sum() / (in_contact.sum() + 1.0);
}

torch::Tensor StanceFootLoss(const torch::Tensor& positions, const torch::Tensor& grounded, float fps) {
  const motion::ContactParams c;
  if (positions.dim() != 4 || positions.size(1) < 2 || grounded.dim() != 1 || grounded.size(0) != positions.size(0))
    throw motion::Error("StanceFootLoss: needs (B, T >= 2, joints, 3) positions and (B) grounded flags");
  constexpr double kGateWidthM = 0.01;
  // Metres of hovering weigh as much as this many m/s of sliding.
  constexpr double kFloorWeight = 10.0;
  const FootSteps m = MeasureFootSteps(positions, fps);
  const torch::Tensor down = torch::sigmoid((m.limit - m.step_y) / kGateWidthM);
  const torch::Tensor planted = (down * m.speed).sum(-1).mean();
  const torch::Tensor lower_toe = torch::minimum(m.y.select(-1, 2), m.y.select(-1, 3));  // (B, T)
  const torch::Tensor hover = torch::relu(lower_toe - c.toe_height_threshold_m).mean(1);
  return planted + kFloorWeight * (grounded.to(positions.scalar_type()) * hover).mean();
}

}  // namespace ainb::ml

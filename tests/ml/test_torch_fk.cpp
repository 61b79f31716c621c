// Forward kinematics in torch and the foot-contact loss built on it.
#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/nn.h"
#include "ml/safetensors.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "test_support.h"

using namespace ainb;
using namespace ainb::ml;

#include "ml/torch_fk.h"
#include "motion/builtin_clip.h"
#include "motion/kinematics.h"
#include "motion/dataset.h"

TEST(TorchFk, FeaturePositionsMatchTheClipsForwardKinematics) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const int first = 20, length = 12, reference = 4;
  std::vector<float> f = motion::EncodeWindow(walk, first, length, reference);
  const torch::Tensor x = torch::from_blob(f.data(), {1, length, motion::kFeatureDim}).clone();
  const torch::Tensor p = FeaturePositions(x, walk.GetSkeleton());
  ASSERT_EQ(p.sizes(), (std::vector<int64_t>{1, length, motion::kCanonicalJointCount, 3}));
  // The same window canonicalised on its reference frame, by motion's FK.
  const motion::Clip canon = motion::Canonicalize(walk.Slice(first, length), reference);
  const std::vector<glm::vec3> expected = motion::GlobalPositions(canon);
  float worst = 0.0f;
  for (int t = 0; t < length; ++t)
    for (int j = 0; j < motion::kCanonicalJointCount; ++j) {
      const glm::vec3 e = expected[static_cast<size_t>(t) * motion::kCanonicalJointCount + j];
      for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(p[0][t][j][k].item<float>() - e[k]));
    }
  EXPECT_LT(worst, 1e-4f);
  EXPECT_THROW(FeaturePositions(torch::zeros({2, 10}), walk.GetSkeleton()), motion::Error);
}

// The torch integration of velocity-encoded roots is motion's, and
// positions pass through unchanged.
TEST(TorchFk, RootAsPositionsIntegratesVelocityFeaturesAsMotionDoes) {
  const motion::Clip walk = motion::MakeBuiltinWalk();
  const int length = 16;
  std::vector<float> pos = motion::EncodeWindow(walk, 30, length, 0), vel = pos;
  motion::RootPositionsToVelocities(vel.data(), length);
  const torch::Tensor p = torch::from_blob(pos.data(), {1, length, motion::kFeatureDim}).clone();
  const torch::Tensor v = torch::from_blob(vel.data(), {1, length, motion::kFeatureDim}).clone();
  EXPECT_TRUE(torch::allclose(RootAsPositions(v, motion::RootEncoding::kVelocity), p, 1e-5, 1e-5));
  EXPECT_TRUE(RootAsPositions(p, motion::RootEncoding::kPosition).equal(p));
  EXPECT_FALSE(torch::allclose(v, p, 1e-3, 1e-3)) << "the walk's root moves, so the encodings differ";
}

TEST(TorchFk, FootContactLossIsTheFootSpeedWhereTheRealFootIsPlanted) {
  // Real: every joint still on the floor. Predicted: the same, sliding
  // along x at 0.3 m/s (0.01 m per frame at 30 fps).
  const int T = 6, J = motion::kCanonicalJointCount;
  torch::Tensor real = torch::zeros({1, T, J, 3});
  torch::Tensor predicted = real.clone();
  for (int t = 0; t < T; ++t) predicted[0][t].select(-1, 0).fill_(0.01f * t);
  EXPECT_NEAR(FootContactLoss(predicted, real, 30.0f).item<float>(), 0.3f * 20 / 21, 1e-4f);  // 20 contact steps, +1 in the denominator
  EXPECT_NEAR(FootContactLoss(real, real, 30.0f).item<float>(), 0.0f, 1e-4f);
  // Real feet in the air: no contact, no loss, however the prediction slides.
  torch::Tensor lifted = real.clone();
  lifted.select(-1, 1).fill_(0.5f);
  EXPECT_NEAR(FootContactLoss(predicted, lifted, 30.0f).item<float>(), 0.0f, 1e-6f);
  // Differentiable in the prediction.
  predicted.requires_grad_(true);
  FootContactLoss(predicted, real, 30.0f).backward();
  EXPECT_GT(predicted.grad().abs().sum().item<float>(), 0.0f);
}

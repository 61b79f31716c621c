// Evaluation metrics, one module (each unit-tested against a hand-computed
// case). Positions are world-frame joint positions in metres; clips compared
// with each other share frame counts and the window's frame. Torch-free
// header.
#pragma once

#include <string>
#include <vector>

#include "motion/clip.h"

namespace ainb::ml {

// A Gaussian fitted to feature rows (mean and the mean-centred covariance,
// divided by n - 1; n >= 2).
struct FeatureGaussian {
  int dim = 0;
  std::vector<double> mean;  // dim
  std::vector<double> cov;   // dim x dim, row-major
  static FeatureGaussian Fit(const std::vector<std::vector<float>>& rows);
};

// Fréchet distance |mu1 - mu2|^2 + tr(S1 + S2 - 2 (S1^1/2 S2 S1^1/2)^1/2),
// with symmetric eigendecompositions (double) for the matrix square roots,
// negative eigenvalues of round-off clamped to 0. Throws on mismatched dims.
double FrechetDistance(const FeatureGaussian& a, const FeatureGaussian& b);

// The per-frame joint vectors (frames x 72) of a clip.
std::vector<float> JointVectors(const motion::Clip& clip);

// DLow's ADE: the minimum over samples of the mean over frames of the L2
// norm of the per-frame joint-vector difference to the truth (metres).
double AverageDisplacementError(const std::vector<const motion::Clip*>& samples, const motion::Clip& truth);
// DLow's APD: the mean over sample pairs of the L2 distance between their
// whole flattened joint sequences (metres); 0 for fewer than 2 samples.
double AveragePairwiseDistance(const std::vector<const motion::Clip*>& samples);

// Heading-change bins of the evaluation (degrees of |change|):
// "turn0_45", "turn45_90", "turn90_180".
const std::vector<std::string>& HeadingBinNames();
int HeadingBin(float heading_change_deg);  // 0, 1, 2

}  // namespace ainb::ml

#include "ml/metrics.h"

#include <cmath>

#include <torch/torch.h>

#include "motion/error.h"
#include "motion/kinematics.h"

namespace ainb::ml {

FeatureGaussian FeatureGaussian::Fit(const std::vector<std::vector<float>>& rows) {
  if (rows.size() < 2) throw motion::Error("FID: need at least 2 feature rows to fit a Gaussian");
  FeatureGaussian g;
  g.dim = static_cast<int>(rows[0].size());
  const int n = static_cast<int>(rows.size()), d = g.dim;
  g.mean.assign(d, 0.0);
  for (const auto& r : rows) {
    if (static_cast<int>(r.size()) != d) throw motion::Error("FID: feature rows differ in length");
    for (int i = 0; i < d; ++i) g.mean[i] += r[i];
  }
  for (double& m : g.mean) m /= n;
  g.cov.assign(static_cast<size_t>(d) * d, 0.0);
  for (const auto& r : rows)
    for (int i = 0; i < d; ++i) {
      const double a = r[i] - g.mean[i];
      for (int j = i; j < d; ++j) g.cov[i * d + j] += a * (r[j] - g.mean[j]);
    }
  for (int i = 0; i < d; ++i)
    for (int j = i; j < d; ++j) g.cov[j * d + i] = g.cov[i * d + j] /= (n - 1);
  return g;
}

double FrechetDistance(const FeatureGaussian& a, const FeatureGaussian& b) {
  if (a.dim != b.dim || a.dim == 0) throw motion::Error("FID: feature dimensions differ");
  const int d = a.dim;
  auto opts = torch::TensorOptions().dtype(torch::kFloat64);
  const torch::Tensor s1 = torch::from_blob(const_cast<double*>(a.cov.data()), {d, d}, opts).clone();
  const torch::Tensor s2 = torch::from_blob(const_cast<double*>(b.cov.data()), {d, d}, opts).clone();
  const torch::Tensor m1 = torch::from_blob(const_cast<double*>(a.mean.data()), {d}, opts).clone();
  const torch::Tensor m2 = torch::from_blob(const_cast<double*>(b.mean.data()), {d}, opts).clone();
  // sqrt(S1) from its eigendecomposition, then the eigenvalues of the
  // symmetric sqrt(S1) S2 sqrt(S1): tr(sqrt(S1 S2)) = sum of their roots.
  const auto [w1, v1] = torch::linalg::eigh(0.5 * (s1 + s1.t()), "L");
  const torch::Tensor r1 = v1.matmul(torch::diag(w1.clamp_min(0.0).sqrt())).matmul(v1.t());
  torch::Tensor m = r1.matmul(s2).matmul(r1);
  m = 0.5 * (m + m.t());
  const torch::Tensor w = torch::linalg::eigvalsh(m, "L");
  const double tr_sqrt = w.clamp_min(0.0).sqrt().sum().item<double>();
  const double mean_term = (m1 - m2).pow(2).sum().item<double>();
  return std::max(0.0, mean_term + s1.trace().item<double>() + s2.trace().item<double>() - 2.0 * tr_sqrt);
}

std::vector<float> JointVectors(const motion::Clip& clip) { return motion::FlattenPoints(motion::GlobalPositions(clip)); }

double AverageDisplacementError(const std::vector<const motion::Clip*>& samples, const motion::Clip& truth) {
  if (samples.empty()) throw motion::Error("ADE: no samples");
  const std::vector<float> t = JointVectors(truth);
  const size_t per_frame = static_cast<size_t>(truth.JointCount()) * 3;
  double best = INFINITY;
  for (const motion::Clip* s : samples) {
    if (s->FrameCount() != truth.FrameCount()) throw motion::Error("ADE: a sample's length differs from the truth's");
    const std::vector<float> v = JointVectors(*s);
    double sum = 0.0;
    for (int f = 0; f < truth.FrameCount(); ++f) {
      double sq = 0.0;
      for (size_t k = 0; k < per_frame; ++k) {
        const double e = v[f * per_frame + k] - t[f * per_frame + k];
        sq += e * e;
      }
      sum += std::sqrt(sq);
    }
    best = std::min(best, sum / truth.FrameCount());
  }
  return best;
}

double AveragePairwiseDistance(const std::vector<const motion::Clip*>& samples) {
  if (samples.size() < 2) return 0.0;
  std::vector<std::vector<float>> v;
  for (const motion::Clip* s : samples) v.push_back(JointVectors(*s));
  double sum = 0.0;
  int pairs = 0;
  for (size_t i = 0; i < v.size(); ++i)
    for (size_t j = i + 1; j < v.size(); ++j) {
      if (v[i].size() != v[j].size()) throw motion::Error("APD: samples differ in length");
      double sq = 0.0;
      for (size_t k = 0; k < v[i].size(); ++k) sq += (v[i][k] - v[j][k]) * static_cast<double>(v[i][k] - v[j][k]);
      sum += std::sqrt(sq);
      ++pairs;
    }
  return sum / pairs;
}

const std::vector<std::string>& HeadingBinNames() {
  static const std::vector<std::string> n = {"turn0_45", "turn45_90", "turn90_180"};
  return n;
}

int HeadingBin(float deg) {
  const float a = std::fabs(deg);
  return a < 45.0f ? 0 : a < 90.0f ? 1 : 2;
}

}  // namespace ainb::ml

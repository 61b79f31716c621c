#include "ml/windows.h"

namespace ainb::ml {

WindowTensor BuildInbetweenWindows(const motion::Dataset& d, const std::vector<motion::ClipWindow>& windows,
                                   const motion::FeatureStats& stats, const VaeConfig& c) {
  const int64_t L = c.t_s + c.t_b + c.t_e, N = static_cast<int64_t>(windows.size());
  WindowTensor w;
  w.x = torch::empty({N, L, c.feature_dim});
  w.gait = torch::zeros({N, c.gaits});
  float* out = w.x.data_ptr<float>();
  for (int64_t i = 0; i < N; ++i) {
    const motion::ClipWindow& cw = windows[i];
    const motion::DatasetClip& clip = d.clips[cw.clip_index];
    std::vector<float> f = motion::EncodeWindow(clip.clip, cw.first, cw.length, static_cast<int>(c.t_s - 1));
    stats.Normalize(f.data(), cw.length);
    std::copy(f.begin(), f.end(), out + i * L * c.feature_dim);
    w.gait[i][static_cast<int>(*clip.gait)] = 1.0f;
  }
  return w;
}

}  // namespace ainb::ml

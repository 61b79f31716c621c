// Speed figures of the models for `ainb bench` (torch-free header).
#pragma once

#include <array>
#include <functional>
#include <map>
#include <string>
#include <vector>

namespace ainb::ml {

struct ModelBenchOptions {
  std::string model_dir;   // "" = DefaultModelDir()
  int repeats = 5;
  std::function<bool(const std::string&)> want;  // which keys to measure
  std::string glb_path;    // where predict_end_to_end writes its .glb
};

// The batch sizes of the MDM sampling figures and their keys
// (mdm_50steps_<n>samples_ms: 50 DDIM steps, guided, n samples).
inline constexpr std::array<int, 5> kMdmBenchSamples = {1, 10, 16, 32, 64};
std::string MdmBenchKey(int samples);

// key -> one value per repeat. Keys: vae_decode_10_ms (10 transitions
// decoded, T_b = 40), the MdmBenchKey()s, mdm_1000steps_1sample_ms,
// train_mdm_steps_per_s (training steps of batch 64 per second),
// predict_end_to_end_ms (models loaded from disk, 10 samples, kDefaultDiffusionSteps,
// .glb written), denoiser_gflops (achieved during the 50-step sampling),
// machine_gemm_gflops (a 1024^3 float matrix product), retransition_10_ms
// (the studio's live target move: 10 targets placed anew, their transitions
// regenerated with the sampler and foot-locked).
std::map<std::string, std::vector<double>> BenchModels(const ModelBenchOptions& options);

}  // namespace ainb::ml

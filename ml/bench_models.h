// Speed figures of the models for `ainb bench` (torch-free header).
#pragma once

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

// key -> one value per repeat. Keys: vae_decode_10_ms (10 transitions
// decoded, T_b = 40), mdm_50steps_10samples_ms, mdm_1000steps_1sample_ms,
// predict_end_to_end_ms (models loaded from disk, 10 samples, 50 steps,
// .glb written), denoiser_gflops (achieved during the 50-step sampling),
// machine_gemm_gflops (a 1024^3 float matrix product).
std::map<std::string, std::vector<double>> BenchModels(const ModelBenchOptions& options);

}  // namespace ainb::ml

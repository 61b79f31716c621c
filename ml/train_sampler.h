// Training the diversity sampler on a frozen AinB-VAE. Torch-free header.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace ainb::ml {

struct SamplerTrainOptions {
  std::string data_dir, vae_path, out;
  int samples = 10;        // L
  int epochs = 30;         // the paper's
  int batch = 32;
  double lr = 0.01;        // the paper's
  double w_div = 200.0, w_kl = 1.0;  // the paper's
  double sigma = 20.0;     // scale of exp(-d_min / sigma), normalised-feature units (d_min ~ 3-10 here)
  int threads = 0;
  uint64_t seed = 1;
  int stride = 10;
  double max_minutes = 0.0;
  int64_t max_steps = 0;             // > 0: stop after this many steps (OUT.ckpt continues it)
  double checkpoint_minutes = 10.0;  // OUT.ckpt every so often (and at each epoch end)
  bool resume = false;               // continue from OUT.ckpt when it exists
  int max_windows = 0;
  bool mirror = true;              // add left-right mirrored copies of the train clips (motion/mirror.h)
  std::string command_line;
  std::function<void(const std::string&)> progress;
};

struct SamplerTrainReport {
  int epochs_done = 0;
  int64_t steps = 0;
  double seconds = 0.0, final_loss = 0.0;
  double test_min_distance_sampler = 0.0, test_min_distance_random = 0.0;  // mean over test conditions
};

SamplerTrainReport TrainSampler(const SamplerTrainOptions& options);

}  // namespace ainb::ml

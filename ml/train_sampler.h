// Training the diversity sampler on a frozen AinB-VAE. Torch-free header.
#pragma once

#include "ml/train_options.h"
#include <cstdint>
#include <functional>
#include <string>

namespace ainb::ml {

struct SamplerTrainOptions : CheckpointedTrainOptions {  // the shared fields: ml/train_options.h
  SamplerTrainOptions() { epochs = 30; batch = 32; lr = 0.01; }
  std::string vae_path;
  int samples = 10;        // L
  double w_div = 200.0, w_kl = 1.0;  // the paper's
  double sigma = 20.0;     // scale of exp(-d_min / sigma), normalised-feature units (d_min ~ 3-10 here)
  bool mirror = true;              // add left-right mirrored copies of the train clips (motion/mirror.h)
};

struct SamplerTrainReport {
  int epochs_done = 0;
  int64_t steps = 0;
  double seconds = 0.0, final_loss = 0.0;
  double val_min_distance_sampler = 0.0, val_min_distance_random = 0.0;  // mean over validation conditions
};

SamplerTrainReport TrainSampler(const SamplerTrainOptions& options);

}  // namespace ainb::ml

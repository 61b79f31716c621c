// Training the action-conditioned MDM. Torch-free header.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace ainb::ml {

struct MdmTrainOptions {
  std::string data_dir;   // "" = motion::DefaultDataRoot()
  std::string out;        // weights (.safetensors); card OUT.md beside it
  int frames = 60;        // window length at 30 fps
  int64_t dim = 128, heads = 4, layers = 4, ffn = 256;
  int epochs = 10;
  int batch = 64;
  double lr = 2e-4;
  int threads = 0;
  uint64_t seed = 1;
  int stride = 10;
  double max_minutes = 0.0;
  double checkpoint_minutes = 10.0;  // OUT.ckpt every so often (and at each epoch end)
  bool resume = false;               // continue from OUT.ckpt when it exists
  int max_windows = 0;
  std::string command_line;
  std::function<void(const std::string&)> progress;
};

struct MdmTrainReport {
  int epochs_done = 0;
  int64_t steps = 0;
  int windows = 0;
  double seconds = 0.0, final_loss = 0.0, test_loss = 0.0;
};

MdmTrainReport TrainMdm(const MdmTrainOptions& options);

}  // namespace ainb::ml

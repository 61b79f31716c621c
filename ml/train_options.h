// The options every training command shares (`ainb train vae|mdm|sampler|
// recognizer|wat|rmi`), once: each command's options derive from these and
// set their own defaults in their constructors. Torch-free.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

namespace ainb::ml {

struct TrainRunOptions {
  std::string data_dir;      // "" = motion::DefaultDataRoot(); or a file `ainb train --export-windows` wrote
  std::string out;           // weights (.safetensors); a model card OUT.md is written beside it
  int epochs = 10;
  int batch = 64;
  double lr = 1e-3;
  int threads = 0;           // 0 = all cores
  uint64_t seed = 1;
  int stride = 10;           // frames between training windows
  double max_minutes = 0.0;  // > 0: stop after this long
  int max_windows = 0;       // > 0: at most this many training windows (tests)
  std::string command_line;  // recorded in the model card
  std::function<void(const std::string&)> progress;
};

// The commands that write exact-resume checkpoints (vae, mdm, sampler).
struct CheckpointedTrainOptions : TrainRunOptions {
  double checkpoint_minutes = 10.0;  // OUT.ckpt every so often (and at each epoch end)
  bool resume = false;               // continue from OUT.ckpt when it exists
  int64_t max_steps = 0;             // > 0: stop after this many steps (OUT.ckpt continues it)
};

}  // namespace ainb::ml

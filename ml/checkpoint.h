// Module parameters <-> safetensors. ml-internal (torch).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <torch/torch.h>

#include "ml/safetensors.h"

namespace ainb::ml {

// Every parameter and buffer of `module` by its dotted name.
SafetensorsFile ModuleToSafetensors(torch::nn::Module& module, bool half);
// Copies tensors into `module`; every parameter and buffer must be present
// with the right shape (throws motion::Error naming `what` and the tensor).
// Tensors under the submodule `optional` ("" = none) may be absent: they
// keep their values (a contact head added to trained weights starts fresh).
void LoadModuleTensors(torch::nn::Module& module, const SafetensorsFile& file, const std::string& what,
                       const std::string& optional = "");

// Where a training run stands, so a resumed run continues exactly where an
// uninterrupted one would be.
struct TrainingPosition {
  int epoch = 0;             // 0-based epoch to continue (all before it are done)
  int64_t step = 0;          // next step within that epoch (0: at its start)
  std::string epoch_rng;     // the run's std::mt19937_64 state (text) before that epoch's set-up
  std::vector<double> sums;  // sums of the epoch's step losses so far (total first, then the named terms)
};

// Training checkpoints at a path (OUT.ckpt), written atomically: the
// module's tensors (F32), the Adam/AdamW moments and step counts, torch's
// default CPU generator and the TrainingPosition. A run resumed from it
// repeats the uninterrupted run's arithmetic exactly (same thread count),
// provided every random draw inside steps comes from torch's default
// generator and every draw in an epoch's set-up from the run's mt19937_64.
class TrainingCheckpoint {
 public:
  // optimizer must be torch::optim::Adam or AdamW (std::invalid_argument
  // otherwise); both must outlive this object. every_minutes: Due() after
  // that long since the last save (0: after every step).
  TrainingCheckpoint(torch::nn::Module& module, torch::optim::Optimizer& optimizer, std::string path,
                     double every_minutes, bool resume);
  // When resuming and the file exists: restores module, optimizer and torch
  // generator and returns the position; nullopt otherwise. Throws
  // motion::Error naming the file when it does not fit the model.
  std::optional<TrainingPosition> Load();
  bool Due() const;
  void Save(const TrainingPosition& at);
  const std::string& Path() const { return path_; }

 private:
  torch::nn::Module& module_;
  torch::optim::Optimizer& optimizer_;
  std::string path_;
  double every_s_;
  bool resume_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace ainb::ml

// Module parameters <-> safetensors. ml-internal (torch).
#pragma once

#include <chrono>
#include <functional>
#include <map>
#include <string>

#include <torch/torch.h>

#include "ml/safetensors.h"

namespace ainb::ml {

// Every parameter and buffer of `module` by its dotted name.
SafetensorsFile ModuleToSafetensors(torch::nn::Module& module, bool half);
// Copies tensors into `module`; every parameter and buffer must be present
// with the right shape (throws motion::Error naming `what` and the tensor).
void LoadModuleTensors(torch::nn::Module& module, const SafetensorsFile& file, const std::string& what);

// Periodic training checkpoints at a path (OUT.ckpt): the module's tensors
// (F32) and "epochs_done", written atomically. Adam moments and generator
// state are not stored: a resumed run continues from the weights, not the
// exact sequence of an uninterrupted one.
class Checkpointer {
 public:
  Checkpointer(torch::nn::Module& module, std::string path, double every_minutes)
      : module_(module), path_(std::move(path)), every_s_(every_minutes * 60.0) {}
  // Loads the checkpoint when present; returns the epochs it had done (0
  // when there is none). Throws motion::Error when it does not fit.
  int Resume();
  // Resume() when asked (0 otherwise), logging where it continues from.
  int ResumeIf(bool resume, const std::function<void(const std::string&)>& log);
  // Saves when every_minutes have passed since the last save.
  void MaybeSave(int epochs_done);
  void Save(int epochs_done);
  const std::string& Path() const { return path_; }

 private:
  torch::nn::Module& module_;
  std::string path_;
  double every_s_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

}  // namespace ainb::ml

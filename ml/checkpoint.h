// Module parameters <-> safetensors. ml-internal (torch).
#pragma once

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

}  // namespace ainb::ml

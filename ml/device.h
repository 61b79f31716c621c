// The torch::Device of a --device name. ml-internal (torch).
#pragma once

#include <string>

#include <torch/torch.h>

namespace ainb::ml {

// CheckDevice(name), then the device it names.
torch::Device TorchDevice(const std::string& name);

// "N CPU threads" or "cuda:0 (NVIDIA H100 ...)": where a run's time was
// spent, for the model cards.
std::string DeviceDescription(const torch::Device& device);

}  // namespace ainb::ml

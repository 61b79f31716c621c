#include "ml/runtime.h"

#include <algorithm>
#include <chrono>
#include <thread>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <torch/torch.h>

#include "ml/device.h"
#include "motion/error.h"

namespace ainb::ml {

bool ConfigureAllocator() {
#if defined(__GLIBC__)
  static const bool applied = mallopt(M_MMAP_THRESHOLD, kAllocatorMmapThresholdBytes) == 1 &&
                              mallopt(M_TRIM_THRESHOLD, kAllocatorTrimThresholdBytes) == 1;
  return applied;
#else
  return false;
#endif
}

int SetThreads(int n) {
  ConfigureAllocator();
  if (n < 0 || n > kMaxThreads)
    throw motion::Error("--threads must be 0 (all cores) to " + std::to_string(kMaxThreads) + " (got " + std::to_string(n) + ")");
  if (n <= 0) n = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  at::set_num_threads(n);
  return at::get_num_threads();
}

int Threads() { return at::get_num_threads(); }

bool BuiltWithCuda() { return at::hasCUDA(); }

void CheckDevice(const std::string& name) {
  const std::string what = "--device " + name + ": ";
  if (name == "cpu") return;
  int index = 0;
  if (name == "cuda") {
    index = 0;
  } else if (name.rfind("cuda:", 0) == 0 && name.size() > 5 && name.size() <= 7 &&
             name.find_first_not_of("0123456789", 5) == std::string::npos) {
    index = std::stoi(name.substr(5));
  } else {
    throw motion::Error(what + "unknown device (use cpu, cuda or cuda:N)");
  }
  if (!BuiltWithCuda())
    throw motion::Error(what + "this ainb's LibTorch " + std::string(TORCH_VERSION) +
                        " was built without CUDA (build against a CUDA LibTorch: scripts/train_gpu.sh)");
  const int count = static_cast<int>(torch::cuda::device_count());
  if (count == 0) throw motion::Error(what + "no CUDA GPU is visible (driver missing or CUDA_VISIBLE_DEVICES empty)");
  if (index >= count) throw motion::Error(what + "there are only " + std::to_string(count) + " CUDA GPU(s), cuda:0 to cuda:" + std::to_string(count - 1));
}

torch::Device TorchDevice(const std::string& name) {
  CheckDevice(name);
  return torch::Device(name);
}

std::string DeviceDescription(const torch::Device& device) {
  if (device.is_cpu()) return std::to_string(Threads()) + " CPU threads";
  return device.str();
}

double MeasureGemmGflops(int n, int repeats) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(0);
  const torch::Tensor a = torch::randn({n, n});
  const torch::Tensor b = torch::randn({n, n});
  torch::Tensor c = torch::mm(a, b);  // warm-up
  double best = 1e30;
  for (int r = 0; r < std::max(repeats, 1); ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    c = torch::mm(a, b);
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    best = std::min(best, s);
  }
  return 2.0 * n * n * static_cast<double>(n) / best / 1e9;
}

}  // namespace ainb::ml

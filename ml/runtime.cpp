#include "ml/runtime.h"

#include <algorithm>
#include <chrono>
#include <thread>

#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include <torch/torch.h>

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

// LibTorch runtime settings, behind a torch-free header so app/ and
// renderer/ never include torch.
#pragma once

namespace ainb::ml {

// Sets LibTorch's intra-op thread count; n <= 0 means one per hardware
// thread. (LibTorch starts with 1 thread on Debian's build.) Returns the
// count in force afterwards.
// n must be in [0, kMaxThreads] (more threads than that only slow the
// small matrices here down and exhaust memory); otherwise throws
// motion::Error.
constexpr int kMaxThreads = 64;
int SetThreads(int n);
// LibTorch's current intra-op thread count.
int Threads();
// Achieved GFLOP/s of an n x n float32 matrix product on the CPU, best of
// `repeats` runs (a yardstick for model throughput figures).
double MeasureGemmGflops(int n, int repeats);

}  // namespace ainb::ml

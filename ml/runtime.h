// LibTorch runtime settings, behind a torch-free header so app/ and
// renderer/ never include torch.
#pragma once

#include <string>

namespace ainb::ml {

// Sets LibTorch's intra-op thread count; n <= 0 means one per hardware
// thread. (LibTorch starts with 1 thread on Debian's build.) Returns the
// count in force afterwards.
// n must be in [0, kMaxThreads] (more threads than that only slow the
// small matrices here down and exhaust memory); otherwise throws
// motion::Error.
// Also applies ConfigureAllocator().
constexpr int kMaxThreads = 64;
int SetThreads(int n);

// Keeps freed tensor memory in the process heap instead of giving it back
// to the system after every tensor (glibc's default: blocks over its
// adaptive mmap threshold are unmapped on free and trimmed from the heap
// top, so the next same-sized tensor page-faults its way in again). With a
// batch of 12 samples or more a denoiser step's activations crossed that
// line and a third of the sampling time went to page faults and zeroing
// fresh pages. Sets the mmap threshold to kAllocatorMmapThresholdBytes and
// the trim threshold to kAllocatorTrimThresholdBytes; idempotent; a no-op
// off glibc. Returns whether the settings were applied.
constexpr int kAllocatorMmapThresholdBytes = 32 << 20;   // glibc's maximum on 64-bit
constexpr int kAllocatorTrimThresholdBytes = 512 << 20;  // heap kept at most this far past its use
bool ConfigureAllocator();
// Where models train: "cpu" (the default), "cuda" or "cuda:N".
constexpr const char* kDefaultDevice = "cpu";
// Checks that `name` is a device this build's LibTorch can use now; throws
// motion::Error with one line naming the option and the reason otherwise
// (unknown name, a LibTorch built without CUDA, no GPU visible, index past
// the GPUs there are).
void CheckDevice(const std::string& name);
// Whether this build's LibTorch was compiled with CUDA.
bool BuiltWithCuda();
// LibTorch's current intra-op thread count.
int Threads();
// Which GEMM the models' products use (ml/kernels.h): "oneDNN", "BLAS" or
// "LibTorch" (neither found at build time).
std::string GemmBackend();
// Achieved GFLOP/s of an n x n float32 matrix product on the CPU, best of
// `repeats` runs (a yardstick for model throughput figures).
double MeasureGemmGflops(int n, int repeats);

}  // namespace ainb::ml

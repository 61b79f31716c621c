// Fast CPU kernels for the transformer blocks: matrix products on the best
// GEMM in the process, batched over strided 4-D views, and inference split
// over the rows of a batch. ml-internal: includes torch (never include from
// app/ or renderer/). What each fixes was measured on the 2-core CI machine
// (AMD EPYC, AVX-512) with Debian 12's LibTorch 1.13 and OpenBLAS 0.3.21:
//
// - GEMM: LibTorch multiplies float matrices with the system BLAS; Debian's
//   OpenBLAS 0.3.21 does not recognise this CPU's AVX-512 and runs its
//   Haswell (AVX2) kernels: ~90 GFLOP/s per core on the denoiser's
//   projections (1220 x 128 x 384). oneDNN, which LibTorch links too,
//   generates its kernels for the CPU it runs on: ~195 GFLOP/s on the same
//   products. Products here go to dnnl_sgemm when the build found oneDNN
//   (AINB_HAVE_DNNL), else to the BLAS sgemm_.
// - Batched products: LibTorch 1.13's CPU bmm multiplies the matrices of a
//   batch one after another (each too small for BLAS to thread), so
//   attention ran on one core however many threads were set, and every head
//   split or merge (view + transpose) cost a copy first. Here each matrix is
//   one GEMM on the operand's own strides (a head is a column block of the
//   fused QKV projection, read in place), the calls run in an OpenMP
//   parallel loop (ml/ is compiled with -fopenmp, so at::parallel_for
//   really forks; in a file without it the same template silently runs
//   serially), and the result can be written straight into the
//   (batch, time, heads, dim) layout the output projection reads.
// - Rows: forking every operator of a small transformer over 2 threads
//   gains only 1.40x (each operator forks and joins; BLAS threads small
//   products poorly); running each half of the batch through the whole
//   model on its own thread, every operator serial inside, gains 1.90x
//   (denoiser forward at 20 rows: 22.5 ms on 1 thread, 16.1 op-parallel,
//   11.8 split).
#pragma once

#include <functional>

#include <torch/torch.h>

namespace ainb::ml {

// alpha * a · b for tensors a (B, H, M, K) and b (B, H, K, N) (float32 CPU
// tensors on the GEMM here; other devices and types on torch::matmul)
// with any batch strides, each matrix stored row- or column-major (one of
// its two inner strides 1; others are made contiguous first). Returns
// (B, H, M, N); with heads_inner the storage is (B, M, H, N), so
// result.permute({0, 2, 1, 3}) is contiguous. Differentiable (its backward
// is two more batched products).
torch::Tensor BatchedMatmul(const torch::Tensor& a, const torch::Tensor& b, double alpha = 1.0, bool heads_inner = false);

// x · weight^T + bias over the last dimension of x (..., in), weight
// (out, in), bias (out) or undefined: torch::linear on the kernel's GEMM.
// Differentiable.
torch::Tensor Linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias);

// fn(begin, count) for Threads() contiguous row ranges of [0, rows) at
// once, one per thread (fewer when rows is smaller), each with the caller's
// thread-local torch state (grad mode, inference mode); their results,
// batch-first, concatenated along dim 0. For inference, where rows are
// independent: every row's result equals fn(0, rows)'s to float rounding.
// Exceptions from fn propagate.
torch::Tensor ParallelRows(int64_t rows, const std::function<torch::Tensor(int64_t begin, int64_t count)>& fn);

// The number of distinct threads an at::parallel_for over n items uses in
// this translation unit (the mechanism above; a test guards it).
int ParallelForThreadsUsed(int64_t n);

}  // namespace ainb::ml

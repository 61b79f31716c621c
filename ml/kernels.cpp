#include "ml/kernels.h"

#include <string>

#include <algorithm>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

#include <ATen/Parallel.h>
#include <ATen/ThreadLocalState.h>

#include "ml/runtime.h"

#if defined(AINB_HAVE_DNNL)
// oneDNN's public C API (dnnl.h; the header package isn't needed for one
// declaration). Row-major, 64-bit sizes; returns dnnl_success (0).
extern "C" int dnnl_sgemm(char transa, char transb, int64_t m, int64_t n, int64_t k, float alpha, const float* a,
                          int64_t lda, const float* b, int64_t ldb, float beta, float* c, int64_t ldc);
#elif !defined(AINB_GEMM_VIA_TORCH)
// The BLAS LibTorch itself links (column-major, 32-bit sizes).
extern "C" void sgemm_(const char* transa, const char* transb, const int* m, const int* n, const int* k,
                       const float* alpha, const float* a, const int* lda, const float* b, const int* ldb,
                       const float* beta, float* c, const int* ldc);
#endif

namespace ainb::ml {
namespace {

// One operand matrix (rows x cols) of a batch: row-major with leading
// dimension ld, or stored transposed (column-major, ld its column stride).
struct Operand {
  const float* data = nullptr;
  int64_t batch_stride0 = 0, batch_stride1 = 0;
  bool transposed = false;
  int64_t ld = 1;
};

bool RowMajor(const torch::Tensor& x) { return x.stride(3) == 1 && x.stride(2) >= std::max<int64_t>(x.size(3), 1); }
bool ColMajor(const torch::Tensor& x) { return x.stride(2) == 1 && x.stride(3) >= std::max<int64_t>(x.size(2), 1); }

// `x` (…, rows, cols) as the GEMM accepts it, else a contiguous copy.
torch::Tensor Usable(const torch::Tensor& x) { return RowMajor(x) || ColMajor(x) ? x : x.contiguous(); }

Operand Describe(const torch::Tensor& x) {
  Operand o;
  o.data = x.data_ptr<float>();
  o.batch_stride0 = x.stride(0);
  o.batch_stride1 = x.stride(1);
  o.transposed = !RowMajor(x);
  o.ld = o.transposed ? std::max<int64_t>(x.stride(3), 1) : std::max<int64_t>(x.stride(2), 1);
  return o;
}

// Row-major C (M x N, leading dimension ldc) = alpha * op(A) · op(B).
void Gemm(bool ta, bool tb, int64_t M, int64_t N, int64_t K, float alpha, const float* A, int64_t lda, const float* B,
          int64_t ldb, float* C, int64_t ldc) {
#if defined(AINB_HAVE_DNNL)
  const int status = dnnl_sgemm(ta ? 'T' : 'N', tb ? 'T' : 'N', M, N, K, alpha, A, lda, B, ldb, 0.0f, C, ldc);
  TORCH_CHECK(status == 0, "dnnl_sgemm failed (status ", status, ")");
#elif defined(AINB_GEMM_VIA_TORCH)
  // Neither oneDNN nor a BLAS found at build time (a PyTorch wheel's
  // LibTorch bundles its own): LibTorch's product on views of the operands.
  const auto f32 = torch::TensorOptions().dtype(torch::kFloat32);
  auto view = [&](const float* p, int64_t rows, int64_t cols, bool t, int64_t ld) {
    return t ? torch::from_blob(const_cast<float*>(p), {rows, cols}, {1, ld}, f32)
             : torch::from_blob(const_cast<float*>(p), {rows, cols}, {ld, 1}, f32);
  };
  torch::Tensor c = torch::from_blob(C, {M, N}, {ldc, 1}, f32);
  at::mm_out(c, view(A, M, K, ta, lda), view(B, K, N, tb, ldb));
  if (alpha != 1.0f) c.mul_(alpha);
#else
  // Column-major C^T = op(B)^T · op(A)^T.
  TORCH_CHECK(std::max({M, N, K, lda, ldb, ldc}) < (int64_t{1} << 31), "matrix too large for BLAS");
  const char tbc = tb ? 'T' : 'N', tac = ta ? 'T' : 'N';
  const int m = static_cast<int>(N), n = static_cast<int>(M), k = static_cast<int>(K);
  const int l1 = static_cast<int>(ldb), l2 = static_cast<int>(lda), l3 = static_cast<int>(ldc);
  const float zero = 0.0f;
  sgemm_(&tbc, &tac, &m, &n, &k, &alpha, B, &l1, A, &l2, &zero, C, &l3);
#endif
}

// c = alpha * a · b for every batch item, in parallel.
void Run(const torch::Tensor& a_in, const torch::Tensor& b_in, torch::Tensor& c, double alpha) {
  const torch::Tensor a = Usable(a_in), b = Usable(b_in);
  const Operand A = Describe(a), B = Describe(b);
  const int64_t n0 = a.size(0), n1 = a.size(1), M = a.size(2), K = a.size(3), N = b.size(3);
  float* cd = c.data_ptr<float>();
  const int64_t cs0 = c.stride(0), cs1 = c.stride(1), ldc = std::max<int64_t>(c.stride(2), N);
  const float al = static_cast<float>(alpha);
  // About 50k multiply-adds per task keeps the fork cost low.
  const int64_t grain = std::max<int64_t>(1, 50000 / std::max<int64_t>(M * N * K, 1));
  at::parallel_for(0, n0 * n1, grain, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) {
      const int64_t i0 = i / n1, i1 = i % n1;
      Gemm(A.transposed, B.transposed, M, N, K, al, A.data + i0 * A.batch_stride0 + i1 * A.batch_stride1, A.ld,
           B.data + i0 * B.batch_stride0 + i1 * B.batch_stride1, B.ld, cd + i0 * cs0 + i1 * cs1, ldc);
    }
  });
}

torch::Tensor Forward(const torch::Tensor& a, const torch::Tensor& b, double alpha, bool heads_inner) {
  TORCH_CHECK(a.dim() == 4 && b.dim() == 4, "BatchedMatmul needs 4-D tensors");
  TORCH_CHECK(a.size(0) == b.size(0) && a.size(1) == b.size(1) && a.size(3) == b.size(2), "BatchedMatmul: shapes differ");
  TORCH_CHECK(a.scalar_type() == torch::kFloat32 && b.scalar_type() == torch::kFloat32 && a.device().is_cpu() &&
                  b.device().is_cpu(),
              "BatchedMatmul: float32 CPU tensors only");
  const int64_t n0 = a.size(0), n1 = a.size(1), M = a.size(2), N = b.size(3);
  torch::Tensor c = heads_inner ? torch::empty({n0, M, n1, N}, a.options()).permute({0, 2, 1, 3})
                                : torch::empty({n0, n1, M, N}, a.options());
  if (c.numel() == 0) return c;
  if (a.size(3) == 0) return c.zero_();
  Run(a, b, c, alpha);
  return c;
}

struct BatchedMatmulFunction : torch::autograd::Function<BatchedMatmulFunction> {
  static torch::Tensor forward(torch::autograd::AutogradContext* ctx, const torch::Tensor& a, const torch::Tensor& b,
                               double alpha, bool heads_inner) {
    ctx->save_for_backward({a, b});
    ctx->saved_data["alpha"] = alpha;
    return Forward(a, b, alpha, heads_inner);
  }
  static torch::autograd::tensor_list backward(torch::autograd::AutogradContext* ctx, torch::autograd::tensor_list g) {
    const auto saved = ctx->get_saved_variables();
    const double alpha = ctx->saved_data["alpha"].toDouble();
    const torch::Tensor& go = g[0];
    torch::Tensor ga, gb;
    if (ctx->needs_input_grad(0)) ga = Forward(go, saved[1].transpose(-2, -1), alpha, false);
    if (ctx->needs_input_grad(1)) gb = Forward(saved[0].transpose(-2, -1), go, alpha, false);
    return {ga, gb, torch::Tensor(), torch::Tensor()};
  }
};

}  // namespace

torch::Tensor BatchedMatmul(const torch::Tensor& a, const torch::Tensor& b, double alpha, bool heads_inner) {
  if (!a.device().is_cpu() || a.scalar_type() != torch::kFloat32) {
    // Other devices and types (a GPU, autocast's bf16): LibTorch's own
    // batched product, written in the same layout.
    torch::Tensor c = alpha == 1.0 ? torch::matmul(a, b) : torch::matmul(a, b).mul(alpha);
    return heads_inner ? c.transpose(1, 2).contiguous().transpose(1, 2) : c;
  }
  if (torch::GradMode::is_enabled() && (a.requires_grad() || b.requires_grad()))
    return BatchedMatmulFunction::apply(a, b, alpha, heads_inner);
  return Forward(a, b, alpha, heads_inner);
}

torch::Tensor Linear(const torch::Tensor& x, const torch::Tensor& weight, const torch::Tensor& bias) {
  if (!x.device().is_cpu() || x.scalar_type() != torch::kFloat32) return torch::linear(x, weight, bias);
  const int64_t in = x.size(-1), out = weight.size(0);
  std::vector<int64_t> shape = x.sizes().vec();
  shape.back() = out;
  const torch::Tensor flat = x.reshape({1, 1, -1, in});
  torch::Tensor y = BatchedMatmul(flat, weight.t().unsqueeze(0).unsqueeze(0)).view(shape);
  if (!bias.defined()) return y;
  return y.requires_grad() ? y + bias : y.add_(bias);
}

torch::Tensor ParallelRows(int64_t rows, const std::function<torch::Tensor(int64_t, int64_t)>& fn) {
  const int64_t parts = std::min<int64_t>(std::max(at::get_num_threads(), 1), rows);
  if (parts <= 1 || at::in_parallel_region()) return fn(0, rows);
  std::vector<torch::Tensor> out(static_cast<size_t>(parts));
  const at::ThreadLocalState state;
  at::parallel_for(0, parts, 1, [&](int64_t begin, int64_t end) {
    const at::ThreadLocalStateGuard guard(state);
    for (int64_t p = begin; p < end; ++p) {
      const int64_t first = rows * p / parts, last = rows * (p + 1) / parts;
      out[static_cast<size_t>(p)] = fn(first, last - first);
    }
  });
  return torch::cat(out, 0);
}

std::string GemmBackend() {
#if defined(AINB_HAVE_DNNL)
  return "oneDNN";
#elif defined(AINB_GEMM_VIA_TORCH)
  return "LibTorch";
#else
  return "BLAS";
#endif
}

int ParallelForThreadsUsed(int64_t n) {
  std::set<std::thread::id> ids;
  std::mutex m;
  at::parallel_for(0, n, 1, [&](int64_t, int64_t) {
    std::lock_guard<std::mutex> lock(m);
    ids.insert(std::this_thread::get_id());
  });
  return static_cast<int>(ids.size());
}

}  // namespace ainb::ml

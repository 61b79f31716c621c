// ml/kernels: the products against LibTorch's own, their gradients, the
// parallel mechanisms (OpenMP really forking in ml/, rows split over the
// threads) and the allocator settings -- mechanisms, not timings.
#include <set>
#include <thread>
#include <mutex>

#include <malloc.h>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/kernels.h"
#include "ml/nn.h"
#include "ml/runtime.h"

using namespace ainb::ml;

namespace {
// Restores the thread count a test changed.
struct ThreadsGuard {
  int before = Threads();
  ~ThreadsGuard() { SetThreads(before); }
};

void ExpectClose(const torch::Tensor& a, const torch::Tensor& b, double tol = 1e-5) {
  ASSERT_EQ(a.sizes(), b.sizes());
  EXPECT_LT((a - b).abs().max().item<double>(), tol) << "max |a - b|";
}
}  // namespace

TEST(Kernels, BatchedMatmulMatchesMatmulOnEveryLayout) {
  torch::manual_seed(1);
  const torch::Tensor a = torch::randn({2, 3, 5, 7}), b = torch::randn({2, 3, 7, 4});
  ExpectClose(BatchedMatmul(a, b), torch::matmul(a, b));
  ExpectClose(BatchedMatmul(a, b, 0.25), 0.25 * torch::matmul(a, b));
  // b stored transposed (column-major), a a strided head view of a fused buffer.
  const torch::Tensor bt = torch::randn({2, 3, 4, 7}).transpose(-2, -1);
  ExpectClose(BatchedMatmul(a, bt), torch::matmul(a, bt));
  const torch::Tensor fused = torch::randn({2, 5, 3, 3, 7});  // (B, T, qkv, heads, hd)
  const torch::Tensor head_view = fused.select(2, 1).permute({0, 2, 1, 3});
  ASSERT_FALSE(head_view.is_contiguous());
  ExpectClose(BatchedMatmul(head_view, b), torch::matmul(head_view, b));
  // Neither inner stride 1: copied first, same result.
  const torch::Tensor odd = torch::randn({2, 3, 10, 14}).slice(2, 0, 10, 2).slice(3, 0, 14, 2);
  ExpectClose(BatchedMatmul(odd, b), torch::matmul(odd, b));
  // heads_inner: the storage is (B, M, H, N), so merging the heads is a view.
  const torch::Tensor inner = BatchedMatmul(a, b, 1.0, true);
  ExpectClose(inner, torch::matmul(a, b));
  EXPECT_TRUE(inner.permute({0, 2, 1, 3}).is_contiguous());
  // Empty contraction gives zeros.
  EXPECT_EQ(BatchedMatmul(torch::randn({1, 1, 2, 0}), torch::randn({1, 1, 0, 3})).abs().sum().item<double>(), 0.0);
}

TEST(Kernels, BatchedMatmulGradientsMatchLibTorch) {
  torch::manual_seed(2);
  const torch::Tensor a0 = torch::randn({2, 2, 4, 6}), b0 = torch::randn({2, 2, 3, 6}), w = torch::randn({2, 2, 4, 3});
  auto grads = [&](bool ours) {
    const torch::Tensor a = a0.clone().requires_grad_(true), b = b0.clone().requires_grad_(true);
    const torch::Tensor bt = b.transpose(-2, -1);
    const torch::Tensor y = ours ? BatchedMatmul(a, bt, 0.5, true) : 0.5 * torch::matmul(a, bt);
    (y * w).sum().backward();
    return std::make_pair(a.grad(), b.grad());
  };
  const auto [ga, gb] = grads(true);
  const auto [ra, rb] = grads(false);
  ExpectClose(ga, ra);
  ExpectClose(gb, rb);
}

TEST(Kernels, LinearMatchesTorchLinearWithGradients) {
  torch::manual_seed(3);
  const torch::Tensor x0 = torch::randn({3, 5, 8}), w0 = torch::randn({6, 8}), b0 = torch::randn({6});
  auto run = [&](bool ours) {
    const torch::Tensor x = x0.clone().requires_grad_(true), w = w0.clone().requires_grad_(true),
                        b = b0.clone().requires_grad_(true);
    const torch::Tensor y = ours ? Linear(x, w, b) : torch::linear(x, w, b);
    (y * y).sum().backward();
    return std::vector<torch::Tensor>{y.detach(), x.grad(), w.grad(), b.grad()};
  };
  const auto ours = run(true), ref = run(false);
  for (size_t i = 0; i < ours.size(); ++i) ExpectClose(ours[i], ref[i], 1e-4);
  torch::NoGradGuard ng;
  ExpectClose(Linear(x0, w0, {}), torch::linear(x0, w0, {}));
  ExpectClose(Linear(x0.transpose(0, 1), w0, b0), torch::linear(x0.transpose(0, 1), w0, b0));
}

TEST(Kernels, FusedAttentionMatchesTheSeparateProjectionsAndKeepsTheirNames) {
  torch::manual_seed(4);
  MultiHeadAttention attn(16, 4, 0.0);
  std::set<std::string> names;
  for (const auto& p : attn->named_parameters()) names.insert(p.key());
  EXPECT_EQ(names, (std::set<std::string>{"q.weight", "q.bias", "k.weight", "k.bias", "v.weight", "v.bias", "o.weight",
                                          "o.bias"}));
  const torch::Tensor x = torch::randn({2, 5, 16}), c = torch::randn({2, 3, 16}), bias = torch::randn({4, 5, 5});
  auto reference = [&](const torch::Tensor& query, const torch::Tensor& kv, const torch::Tensor& b) {
    auto split = [&](const torch::Tensor& t) { return t.view({t.size(0), t.size(1), 4, 4}).transpose(1, 2); };
    torch::Tensor s = torch::matmul(split(attn->q(query)), split(attn->k(kv)).transpose(-2, -1)) / 2.0;
    if (b.defined()) s = s + b.unsqueeze(0);
    const torch::Tensor o = torch::matmul(torch::softmax(s, -1), split(attn->v(kv)));
    return attn->o(o.transpose(1, 2).reshape({query.size(0), query.size(1), 16}));
  };
  torch::NoGradGuard ng;
  ExpectClose(attn->forward(x, x, bias), reference(x, x, bias));
  ExpectClose(attn->forward(x, c), reference(x, c, {}));
}

TEST(Kernels, ParallelLoopsInMlReallyFork) {
  // The batched products' loop is compiled with OpenMP: with 2 threads set,
  // 2 threads run it. (Without -fopenmp at::parallel_for runs serially.)
  ThreadsGuard restore;
  SetThreads(2);
  EXPECT_EQ(ParallelForThreadsUsed(64), 2);
  SetThreads(1);
  EXPECT_EQ(ParallelForThreadsUsed(64), 1);
}

TEST(Kernels, ParallelRowsSplitsOverThreadsAndKeepsTheCallersGradMode) {
  ThreadsGuard restore;
  SetThreads(2);
  std::set<std::thread::id> ids;
  std::mutex m;
  std::vector<std::pair<int64_t, int64_t>> ranges;
  bool grad_seen = true;
  const torch::Tensor rows = torch::arange(10, torch::kFloat32).unsqueeze(1);
  torch::Tensor out;
  {
    torch::NoGradGuard ng;
    out = ParallelRows(10, [&](int64_t first, int64_t count) {
      std::lock_guard<std::mutex> lock(m);
      ids.insert(std::this_thread::get_id());
      ranges.push_back({first, count});
      grad_seen = grad_seen && torch::GradMode::is_enabled();
      return rows.narrow(0, first, count) * 2.0;
    });
  }
  EXPECT_EQ(ids.size(), 2u);
  EXPECT_FALSE(grad_seen);
  std::sort(ranges.begin(), ranges.end());
  EXPECT_EQ(ranges, (std::vector<std::pair<int64_t, int64_t>>{{0, 5}, {5, 5}}));
  ExpectClose(out, rows * 2.0);
  // Fewer rows than threads: one range per row; an exception propagates.
  EXPECT_EQ(ParallelRows(1, [&](int64_t f, int64_t n) { return rows.narrow(0, f, n); }).size(0), 1);
  EXPECT_THROW(ParallelRows(4, [&](int64_t, int64_t) -> torch::Tensor { throw std::runtime_error("x"); }), std::exception);
}

TEST(Kernels, FreedTensorMemoryStaysInTheHeap) {
  // The cliff past 11 samples: glibc unmapped or trimmed freed activations
  // and the next denoiser step page-faulted them back in. Configured, a
  // 24 MiB tensor comes from the heap (glibc's default maps anything over
  // 128 KiB on its own) and its memory stays there once freed (the default
  // trims the heap top past 128 KiB).
  ASSERT_TRUE(ConfigureAllocator());
  const struct mallinfo2 before = mallinfo2();
  {
    const torch::Tensor t = torch::empty({6 * 1024 * 1024}).fill_(1.0f);
    EXPECT_EQ(mallinfo2().hblks, before.hblks) << "the tensor was mmapped on its own";
  }
  EXPECT_GE(mallinfo2().fordblks, 24 * 1024 * 1024) << "the freed tensor's memory was trimmed from the heap";
}

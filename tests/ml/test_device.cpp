// --device: the names refused with one line, and the kernels' path off the
// CPU GEMM (checked on LibTorch's meta device: shapes and strides, no data;
// its 1.13 operator coverage lacks index_select and where, so the training
// steps themselves cannot run there).
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/device.h"
#include "ml/kernels.h"
#include "ml/runtime.h"
#include "motion/dataset.h"
#include "motion/error.h"

using namespace ainb;
using namespace ainb::ml;

namespace {

std::string CheckMessage(const std::string& name) {
  try {
    CheckDevice(name);
  } catch (const motion::Error& e) {
    return e.what();
  }
  return "";
}

const torch::Device kMeta(torch::kMeta);

}  // namespace

TEST(Device, NamesThisBuildCannotUseAreRefusedInOneLine) {
  EXPECT_EQ(CheckMessage("cpu"), "");
  EXPECT_NE(CheckMessage("gpu").find("--device gpu: unknown device"), std::string::npos) << CheckMessage("gpu");
  EXPECT_NE(CheckMessage("cuda:x").find("unknown device"), std::string::npos);
  EXPECT_NE(CheckMessage("cuda:").find("unknown device"), std::string::npos);
  if (!BuiltWithCuda()) {
    for (const char* name : {"cuda", "cuda:0", "cuda:3"}) {
      const std::string m = CheckMessage(name);
      EXPECT_NE(m.find(std::string("--device ") + name + ": this ainb's LibTorch"), std::string::npos) << m;
      EXPECT_NE(m.find("without CUDA"), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  EXPECT_THROW(TorchDevice("gpu"), motion::Error);
  EXPECT_EQ(TorchDevice("cpu"), torch::Device(torch::kCPU));
}

TEST(Device, BatchedMatmulOffTheCpuGemmIsTorchsProductInTheSameLayout) {
  torch::manual_seed(3);
  const torch::Tensor a = torch::randn({2, 3, 5, 4}, torch::kDouble), b = torch::randn({2, 3, 4, 6}, torch::kDouble);
  for (const bool heads_inner : {false, true}) {
    // double takes the fallback; float32 the CPU GEMM: both the same numbers and strides.
    const torch::Tensor fallback = BatchedMatmul(a, b, 0.5, heads_inner);
    const torch::Tensor gemm = BatchedMatmul(a.to(torch::kFloat32), b.to(torch::kFloat32), 0.5, heads_inner);
    EXPECT_TRUE(torch::allclose(fallback.to(torch::kFloat32), gemm, 1e-5, 1e-5));
    EXPECT_EQ(fallback.strides(), gemm.strides());
    EXPECT_TRUE(torch::allclose(fallback, torch::matmul(a, b) * 0.5));
    const torch::Tensor meta = BatchedMatmul(a.to(kMeta), b.to(kMeta), 0.5, heads_inner);
    EXPECT_EQ(meta.sizes(), gemm.sizes());
    EXPECT_EQ(meta.strides(), gemm.strides());
  }
}

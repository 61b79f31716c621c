// The safetensors reader and writer: round trips, F16, and malformed files.
#include <cmath>

#include <gtest/gtest.h>
#include <torch/torch.h>

#include "ml/ainb_vae.h"
#include "ml/checkpoint.h"
#include "ml/nn.h"
#include "ml/safetensors.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "test_support.h"

using namespace ainb;
using namespace ainb::ml;

TEST(Safetensors, RoundTripHalfAndErrors) {
  const std::string dir = test::ScratchDir("safetensors");
  SafetensorsFile f;
  f.tensors["a"] = {{2, 3}, {1, 2, 3, 4, 5, -6.5f}, false};
  f.tensors["b"] = {{3}, {0.1f, 1000.0f, -2.25f}, true};
  f.metadata["note"] = "hello";
  WriteSafetensors(dir + "/x.safetensors", f);
  const SafetensorsFile g = ReadSafetensors(dir + "/x.safetensors");
  EXPECT_EQ(g.tensors.at("a").data, f.tensors.at("a").data);
  EXPECT_NEAR(g.tensors.at("b").data[0], 0.1f, 1e-4f);
  EXPECT_EQ(g.tensors.at("b").data[1], 1000.0f);
  EXPECT_EQ(g.tensors.at("b").data[2], -2.25f);
  EXPECT_EQ(g.metadata.at("note"), "hello");
  const std::string bytes = motion::ReadFileBytes(dir + "/x.safetensors");
  EXPECT_THROW(ParseSafetensors(bytes.substr(0, bytes.size() - 4), "cut"), motion::Error);
  EXPECT_THROW(ParseSafetensors("xx", "short"), motion::Error);
  std::string bad = bytes;
  bad.replace(bad.find("F32"), 3, "I64");
  EXPECT_THROW(ParseSafetensors(bad, "dtype"), motion::Error);
  EXPECT_THROW(ReadSafetensors(dir + "/missing.safetensors"), motion::Error);
  // Found by fuzz_safetensors: a data offset too large for an integer (JSON
  // parses it as 1.7e60) was converted to uint64 (undefined behaviour).
  try {
    ParseSafetensors(motion::ReadFileBytes(std::string(AINB_SOURCE_DIR) + "/tests/fuzz/regressions/safetensors_offset_1e60.safetensors"), "fuzz");
    ADD_FAILURE() << "a 1e60 data offset was accepted";
  } catch (const motion::Error& e) {
    EXPECT_NE(std::string(e.what()).find("not an integer in range"), std::string::npos) << e.what();
  }
}

// ---- MDM ----

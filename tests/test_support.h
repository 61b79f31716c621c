// Helpers shared by the test suite.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace ainb::test {

// The shared Bandai-Namco data folder ($AINB_DATA_DIR or the repo's
// ../shared/data/bandai-namco), or "" when absent.
inline std::string SharedDataRoot() {
  if (const char* e = std::getenv("AINB_DATA_DIR"); e && *e) return e;
  const std::filesystem::path p = std::filesystem::path(AINB_SOURCE_DIR) / "../shared/data/bandai-namco";
  std::error_code ec;
  return std::filesystem::is_directory(p, ec) ? std::filesystem::weakly_canonical(p, ec).string() : "";
}

// A fresh, empty scratch folder for one test: test-scratch/<Suite.Test>/<name>.
// The running test's name is part of the path because CTest runs the tests
// of one file in parallel processes, so two tests asking for the same `name`
// must not remove each other's files.
inline std::string ScratchDir(const std::string& name) {
  std::string test = "no-test";
  if (const auto* info = ::testing::UnitTest::GetInstance()->current_test_info()) {
    test = std::string(info->test_suite_name()) + "." + info->name();
    for (char& c : test)
      if (c == '/') c = '_';  // parameterised tests are named Suite/Case.Test/0
  }
  const std::filesystem::path p = std::filesystem::path(AINB_BINARY_DIR) / "test-scratch" / test / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

// A short training run for tests: data folder, output file `out`, one
// epoch on at most `windows` windows, batch 32, 2 threads (the training
// option structs share these field names).
template <typename TrainOptions>
void ShortTrainingRun(TrainOptions& o, const std::string& data_root, const std::string& out, int windows = 128) {
  o.data_dir = data_root;
  o.out = out;
  o.epochs = 1;
  o.max_windows = windows;
  o.batch = 32;
  o.threads = 2;
}

}  // namespace ainb::test

// Skips a test that needs the shared data when it is absent, and fails it
// instead when CI is set (CI must always have the data).
#define AINB_REQUIRE_SHARED_DATA(root_var)                                                         \
  const std::string root_var = ::ainb::test::SharedDataRoot();                                     \
  if (root_var.empty()) {                                                                          \
    if (std::getenv("CI")) FAIL() << "shared data missing: expected ../shared/data/bandai-namco"; \
    GTEST_SKIP() << "shared data absent (../shared/data/bandai-namco): skipping";                 \
  }

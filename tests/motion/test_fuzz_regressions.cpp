// Replays the fuzz corpus and every input the fuzzers ever crashed on
// (tests/fuzz/regressions): each must parse or fail with a motion::Error.
#include <filesystem>

#include <gtest/gtest.h>

#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/npz.h"
#include "motion/retarget.h"

namespace fs = std::filesystem;
using namespace ainb::motion;

TEST(FuzzRegressions, EveryStoredInputFailsCleanlyOrParses) {
  int files = 0;
  for (const char* sub : {"tests/fuzz/regressions", "tests/fuzz/corpus/bvh", "tests/fuzz/corpus/npz"}) {
    const fs::path dir = fs::path(AINB_SOURCE_DIR) / sub;
    if (!fs::is_directory(dir)) continue;
    for (const auto& e : fs::directory_iterator(dir)) {
      if (!e.is_regular_file() || e.path().filename() == "README.md") continue;
      const std::string bytes = ReadFileBytes(e.path().string());
      try {
        const RawClip raw = ParseBvh(bytes, e.path().string());
        Retarget(raw, ResolveJointMap(raw));
      } catch (const Error&) {
      }
      try {
        ParseNpz(bytes, e.path().string());
      } catch (const Error&) {
      }
      try {
        ParseNpy(bytes, e.path().string());
      } catch (const Error&) {
      }
      ++files;
    }
  }
  EXPECT_GE(files, 3);
}

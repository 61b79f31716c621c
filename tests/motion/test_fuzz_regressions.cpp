// Replays the fuzz corpus and every input the fuzzers ever crashed on
// (tests/fuzz/regressions): each must parse or fail with a motion::Error.
#include <filesystem>

#include <gtest/gtest.h>

#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/gltf_import.h"
#include "motion/npz.h"
#include "motion/retarget.h"
#include "motion/training_data.h"

namespace fs = std::filesystem;
using namespace ainb::motion;

TEST(FuzzRegressions, EveryStoredInputFailsCleanlyOrParses) {
  int files = 0;
  for (const char* sub : {"tests/fuzz/regressions", "tests/fuzz/corpus/bvh", "tests/fuzz/corpus/npz", "tests/fuzz/corpus/training_data"}) {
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
      try {
        ParseTrainingData(bytes, e.path().string());
      } catch (const Error&) {
      }
      const std::string ext = FileExtension(e.path().string());
      if (ext == ".glb" || ext == ".gltf") {
        try {
          ReadGltfAnimations(e.path().string());
        } catch (const Error&) {
        }
      }
      ++files;
    }
  }
  EXPECT_GE(files, 3);
}

// The hostile-input campaign's files (../shared/repro, copied here): each one
// clean error naming the file, no crash, no huge allocation.
TEST(FuzzRegressions, ReproFilesGiveOneCleanError) {
  const fs::path dir = fs::path(AINB_SOURCE_DIR) / "tests/fuzz/regressions";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"glb_in_400k_out_181.glb", "output keys"},
      {"glb_out_shorter_than_in.glb", "output keys"},
      {"gl_deep_json.gltf", "nests deeper"},
  };
  for (const auto& [file, why] : cases) {
    const std::string path = (dir / file).string();
    try {
      ReadGltfAnimations(path);
      ADD_FAILURE() << file << " was accepted";
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_NE(m.find(path), std::string::npos) << m;
      EXPECT_NE(m.find(why), std::string::npos) << m;
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    }
  }
  const std::string bomb = (dir / "bomb_u1.npz").string();
  try {
    ReadAmassNpz(bomb);
    ADD_FAILURE() << "bomb_u1.npz was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(bomb), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("cap of this reader"), std::string::npos) << e.what();
  }
}

// motion/gltf_import.h: the tool's own .glb round trip (frame rate
// included) and refusals of inconsistent files.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "motion/builtin_clip.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/gltf_export.h"
#include "motion/gltf_import.h"
#include "motion/kinematics.h"
#include "test_support.h"

using namespace ainb::motion;

namespace {
// The built-in walk at `fps` as .glb bytes, with segments or without.
std::string WalkGlb(float fps, bool segments) {
  const Clip clip = Resample(MakeBuiltinWalk(), fps);
  GltfAnimation a;
  a.name = "walk";
  a.clip = &clip;
  if (segments) a.segments = {{SegmentKind::kHistory, 0, 10}};
  return WriteGlb({a});
}

std::string Write(const std::string& name, const std::string& bytes) {
  const std::string path = ainb::test::ScratchDir("gltf_import") + "/" + name;
  WriteFileAtomic(path, bytes);
  return path;
}

// Replaces `from` by `to` (same length, so the GLB chunk sizes stay right).
std::string Patch(std::string bytes, const std::string& from, const std::string& to) {
  EXPECT_EQ(from.size(), to.size());
  const size_t at = bytes.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) bytes.replace(at, from.size(), to);
  return bytes;
}
}  // namespace

TEST(GltfImport, FrameRateSurvivesTheRoundTripWithOrWithoutSegments) {
  for (bool segments : {false, true}) {
    const Clip walk = Resample(MakeBuiltinWalk(), 120.0f);
    const auto anims = ReadGltfAnimations(Write("walk120.glb", WalkGlb(120.0f, segments)));
    ASSERT_EQ(anims.size(), 1u);
    EXPECT_NEAR(anims[0].clip.Fps(), 120.0f, 1e-3f) << "segments " << segments;
    EXPECT_EQ(anims[0].clip.FrameCount(), walk.FrameCount());
    EXPECT_NEAR(anims[0].clip.DurationS(), walk.DurationS(), 1e-3f);
  }
}

TEST(GltfImport, WithoutAnFpsTheKeyTimesGiveIt) {
  const std::string bytes = Patch(WalkGlb(60.0f, false), "\"fps\"", "\"fpz\"");
  const auto anims = ReadGltfAnimations(Write("walk60_nofps.glb", bytes));
  EXPECT_NEAR(anims[0].clip.Fps(), 60.0f, 0.01f);
}

TEST(GltfImport, DeepJsonIsRefusedBeforeParsing) {
  std::string doc = "{\"asset\":{\"version\":\"2.0\"},\"extras\":";
  doc += std::string(100000, '[') + std::string(100000, ']') + "}";
  const std::string path = Write("deep.gltf", doc);
  try {
    ReadGltfAnimations(path);
    FAIL() << "accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("nests deeper"), std::string::npos) << e.what();
  }
  // Brackets inside strings do not count.
  std::string quoted = "{\"asset\":{\"version\":\"2.0\"},\"extras\":\"" + std::string(1000, '[') + "\"}";
  try {
    ReadGltfAnimations(Write("quoted.gltf", quoted));
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find("nests deeper"), std::string::npos) << e.what();
  }
}

// A .gltf whose buffer is an external file: read relative to the .gltf's
// folder from any working folder; a missing or non-regular buffer is one
// error naming the file.
TEST(GltfImport, ExternalBuffersAreReadBesideTheFile) {
  const std::string glb = WalkGlb(30.0f, false);
  uint32_t json_len = 0, bin_len = 0;
  std::memcpy(&json_len, glb.data() + 12, 4);
  std::memcpy(&bin_len, glb.data() + 20 + json_len, 4);
  nlohmann::json j = nlohmann::json::parse(glb.substr(20, json_len));
  const std::string dir = ainb::test::ScratchDir("gltf_external");
  std::filesystem::create_directories(dir + "/sub");
  WriteFileAtomic(dir + "/sub/walk.bin", glb.substr(20 + json_len + 8, bin_len));
  j["buffers"][0]["uri"] = "walk.bin";
  WriteFileAtomic(dir + "/sub/walk.gltf", j.dump());
  const std::filesystem::path cwd = std::filesystem::current_path();
  std::filesystem::current_path(dir);  // the buffer is not in the working folder
  std::vector<ImportedAnimation> a;
  EXPECT_NO_THROW(a = ReadGltfAnimations("sub/walk.gltf"));
  ASSERT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0].clip.FrameCount(), Resample(MakeBuiltinWalk(), 30.0f).FrameCount());
  for (const char* uri : {"missing.bin", "/dev/zero", "."}) {
    j["buffers"][0]["uri"] = uri;
    WriteFileAtomic(dir + "/sub/bad.gltf", j.dump());
    try {
      ReadGltfAnimations("sub/bad.gltf");
      ADD_FAILURE() << uri << " was read";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("sub/bad.gltf"), std::string::npos) << e.what();
    }
  }
  std::filesystem::current_path(cwd);
}

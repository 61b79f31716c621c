// motion/gltf_import.h: the tool's own .glb round trip (frame rate
// included) and refusals of inconsistent files.
#include <gtest/gtest.h>

#include <cstring>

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
  if (segments) a.segments = {{"history", 0, 10}};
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

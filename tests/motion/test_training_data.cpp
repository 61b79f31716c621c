// The exported training-data file (motion/training_data.h): what comes back
// is the dataset that went in, within the stored precision; every damaged
// or hostile file is one clear error.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>

#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/dataset.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/training_data.h"
#include "test_support.h"

using namespace ainb::motion;

namespace {

Dataset SmallDataset() {
  Dataset d;
  d.root = "memory";
  BuiltinWalkParams p;
  p.duration_s = 2.0f;
  const char* contents[] = {"walk", "kick", "walk-turn-left"};
  const char* styles[] = {"normal", "proud", "angry"};
  for (int i = 0; i < 3; ++i) {
    p.turn_deg = 30.0f * i;
    const std::string path = std::string("dataset-1/data/dataset-1_") + contents[i] + "_" + styles[i] + "_00" + std::to_string(i + 1) + ".bvh";
    d.clips.push_back(DatasetClip{path, "dataset-1", contents[i], styles[i], GaitForContent(contents[i]),
                                  SplitForClip("dataset-1", styles[i], i + 1), MakeBuiltinWalk(p)});
  }
  return d;
}

std::string Bytes(const Dataset& d, const std::string& name) {
  const std::string path = ainb::test::ScratchDir("training_data_" + name) + "/d.ainbtd";
  WriteTrainingData(path, d);
  return ReadFileBytes(path);
}

// Largest joint position difference (m) between two clips of the same length.
float MaxPositionError(const Clip& a, const Clip& b) {
  const std::vector<glm::vec3> pa = GlobalPositions(a), pb = GlobalPositions(b);
  EXPECT_EQ(pa.size(), pb.size());
  float worst = 0.0f;
  for (size_t i = 0; i < std::min(pa.size(), pb.size()); ++i) worst = std::max(worst, glm::length(pa[i] - pb[i]));
  return worst;
}

std::string ErrorOf(const std::string& bytes) {
  try {
    ParseTrainingData(bytes, "t.ainbtd");
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

void PutU64(std::string& bytes, size_t at, uint64_t v) { std::memcpy(bytes.data() + at, &v, 8); }

}  // namespace

TEST(TrainingData, RoundTripKeepsLabelsSplitsAndPosesWithinHalfAMillimetre) {
  const Dataset d = SmallDataset();
  const std::string bytes = Bytes(d, "roundtrip");
  const Dataset back = ParseTrainingData(bytes, "t.ainbtd");
  EXPECT_EQ(back.root, "t.ainbtd");
  ASSERT_EQ(back.clips.size(), d.clips.size());
  for (size_t i = 0; i < d.clips.size(); ++i) {
    const DatasetClip &a = d.clips[i], &b = back.clips[i];
    EXPECT_EQ(b.path, a.path);
    EXPECT_EQ(b.dataset, a.dataset);
    EXPECT_EQ(b.content, a.content);
    EXPECT_EQ(b.style, a.style);
    EXPECT_EQ(b.gait, a.gait);
    EXPECT_EQ(b.split, a.split);
    EXPECT_EQ(b.clip.Fps(), a.clip.Fps());
    ASSERT_EQ(b.clip.FrameCount(), a.clip.FrameCount());
    for (int f = 0; f < a.clip.FrameCount(); ++f) EXPECT_EQ(b.clip.RootTranslation(f), a.clip.RootTranslation(f));  // F32
    EXPECT_LT(MaxPositionError(a.clip, b.clip), 5e-4f) << a.path;
  }
  EXPECT_EQ(back.Contents(), d.Contents());
}

TEST(TrainingData, DamagedAndHostileFilesAreOneLineErrors) {
  const std::string good = Bytes(SmallDataset(), "hostile");
  EXPECT_NE(ErrorOf("").find("not an ainb training-data file"), std::string::npos);
  EXPECT_NE(ErrorOf("BVH HIERARCHY and more bytes here").find("not an ainb training-data file"), std::string::npos);
  // Truncated anywhere: header, stream, last byte.
  for (const size_t keep : {size_t{10}, size_t{24}, size_t{100}, good.size() / 2, good.size() - 1}) {
    const std::string e = ErrorOf(good.substr(0, keep));
    EXPECT_NE(e.find("t.ainbtd"), std::string::npos) << keep << ": " << e;
  }
  EXPECT_NE(ErrorOf(good + "x").find("truncated or appended"), std::string::npos);
  // A flipped byte in the stream fails xz's check (or the format's own).
  for (const size_t at : {size_t{40}, good.size() / 2, good.size() - 8}) {
    std::string bad = good;
    bad[at] = static_cast<char>(bad[at] ^ 0x5a);
    EXPECT_NE(ErrorOf(bad).find("t.ainbtd"), std::string::npos) << at;
  }
  // Declared sizes: a bomb is refused before anything is allocated; a
  // payload size that does not match the stream is an error.
  std::string bomb = good;
  PutU64(bomb, 8, uint64_t{1} << 40);
  EXPECT_NE(ErrorOf(bomb).find("refused"), std::string::npos) << ErrorOf(bomb);
  std::string ratio = good;
  PutU64(ratio, 8, (good.size() - 24) * (kTrainingDataMaxRatio + 1));
  EXPECT_NE(ErrorOf(ratio).find("refused"), std::string::npos);
  uint64_t payload = 0;
  std::memcpy(&payload, good.data() + 8, 8);
  for (const uint64_t wrong : {payload - 1, payload + 1}) {
    std::string bad = good;
    PutU64(bad, 8, wrong);
    const std::string e = ErrorOf(bad);
    EXPECT_FALSE(e.empty()) << wrong;
    EXPECT_EQ(e.find('\n'), std::string::npos);
  }
  EXPECT_EQ(ErrorOf(good), "");
}

TEST(TrainingData, WriterRefusesWhatItCannotStore) {
  Dataset d = SmallDataset();
  EXPECT_THROW(WriteTrainingData(ainb::test::ScratchDir("training_data_refuse") + "/x", d, 12), Error);
  EXPECT_THROW(WriteTrainingData("/nonexistent-folder/x.ainbtd", d), Error);
  EXPECT_FALSE(IsTrainingDataFile("/nonexistent-folder/x.ainbtd"));
}

// The real data through the file: the same clips, labels and splits, and
// poses within the stored precision.
TEST(TrainingData, SharedDataRoundTrips) {
  AINB_REQUIRE_SHARED_DATA(root);
  DatasetOptions o;
  o.root = root;
  const Dataset d = LoadDataset(o);
  const std::string path = ainb::test::ScratchDir("training_data_shared") + "/bandai.ainbtd";
  WriteTrainingData(path, d, 1);  // a fast preset: the format, not the ratio, is under test
  EXPECT_TRUE(IsTrainingDataFile(path));
  const Dataset back = ReadTrainingData(path);
  ASSERT_EQ(back.clips.size(), d.clips.size());
  float worst = 0.0f;
  for (size_t i = 0; i < d.clips.size(); ++i) {
    ASSERT_EQ(back.clips[i].path, d.clips[i].path);
    EXPECT_EQ(back.clips[i].split, d.clips[i].split);
    EXPECT_EQ(back.clips[i].gait, d.clips[i].gait);
    worst = std::max(worst, MaxPositionError(d.clips[i].clip, back.clips[i].clip));
  }
  EXPECT_LT(worst, 2e-3f);
  std::printf("worst joint position error over %zu clips: %.3f mm; file %.1f MB\n", d.clips.size(), 1000.0f * worst,
              std::filesystem::file_size(path) / 1e6);
}

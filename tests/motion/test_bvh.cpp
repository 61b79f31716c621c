#include <cstdio>
#include <sstream>
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/retarget.h"
#include "test_support.h"

using namespace ainb::motion;

namespace {
// A two-joint chain with configurable channel lines.
std::string TinyBvh(const std::string& root_channels, const std::string& child_channels, const std::string& frames,
                    int frame_count) {
  return "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS " + root_channels + "\n  JOINT Chest\n  {\n    OFFSET 0 10 0\n" +
         "    CHANNELS " + child_channels + "\n    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\nMOTION\nFrames: " +
         std::to_string(frame_count) + "\nFrame Time: 0.0333333\n" + frames;
}

std::string ExpectParseError(const std::string& text) {
  try {
    ParseBvh(text, "bad.bvh");
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("bad.bvh", 0), 0u) << msg;
    EXPECT_EQ(msg.find('\n'), std::string::npos) << "one line: " << msg;
    return msg;
  }
  ADD_FAILURE() << "no error for:\n" << text.substr(0, 200);
  return "";
}

float MaxPositionDifference(const Clip& a, const Clip& b) {
  const auto pa = GlobalPositions(a), pb = GlobalPositions(b);
  float worst = 0.0f;
  for (size_t i = 0; i < pa.size(); ++i) worst = std::max(worst, glm::length(pa[i] - pb[i]));
  return worst;
}
}  // namespace

TEST(Bvh, ParsesChannelOrdersAndEndSite) {
  const std::string text = TinyBvh("6 Xposition Yposition Zposition Yrotation Xrotation Zrotation",
                                   "3 Xrotation Zrotation Yrotation", "1 2 3 90 0 0 0 0 0\n4 5 6 0 0 0 0 90 0\n", 2);
  const RawClip raw = ParseBvh(text, "t.bvh", {0.01f});
  ASSERT_EQ(raw.joints.size(), 2u);
  EXPECT_EQ(raw.frame_count, 2);
  EXPECT_EQ(raw.channels_per_frame, 9);
  EXPECT_FLOAT_EQ(raw.fps, 30.0f);
  EXPECT_TRUE(raw.joints[1].has_end_site);
  std::vector<glm::vec3> pos;
  std::vector<glm::quat> rot;
  raw.GlobalPose(0, pos, rot);
  EXPECT_NEAR(pos[0].x, 0.01f, 1e-6f);
  // Root yawed 90 deg about Y: the chest offset (0, 10, 0) stays vertical.
  EXPECT_NEAR(pos[1].y, 0.02f + 0.1f, 1e-6f);
  raw.GlobalPose(1, pos, rot);
  // Child rotated 90 about Z: End Site would point -X; the chest itself is at +Y.
  const glm::vec3 end = rot[1] * glm::vec3(0, 1, 0);
  EXPECT_NEAR(end.x, -1.0f, 1e-5f);
}

TEST(Bvh, AcceptsCrlfTabsAndScientificNotation) {
  std::string text = TinyBvh("6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
                             "3 Zrotation Xrotation Yrotation", "1e0\t+2.0E+00 3\t0 0 0 0 -1.5e-3 0\n", 1);
  std::string crlf;
  for (char c : text) {
    if (c == '\n') crlf += "\r\n";
    else if (c == ' ') crlf += '\t';
    else crlf += c;
  }
  const RawClip raw = ParseBvh(crlf, "crlf.bvh");
  EXPECT_FLOAT_EQ(raw.values[1], 2.0f);
  EXPECT_FLOAT_EQ(raw.values[7], -1.5e-3f);
}

// A placement root far from the body (Bandai-Namco's joint_Root holds the
// Hips 4.6 m away in the rest pose) is not body size: the body's 110 cm
// stay centimetres.
TEST(Bvh, UnitGuessMeasuresTheBodyNotItsPlacement) {
  const std::string text =
      "HIERARCHY\nROOT joint_Root\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"
      "  JOINT Hips\n  {\n    OFFSET 0.8 94 -452\n    CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "    JOINT Spine\n    {\n      OFFSET 0 60 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "      End Site\n      {\n        OFFSET 0 20 0\n      }\n    }\n"
      "    JOINT LeftLeg\n    {\n      OFFSET 10 -45 0\n      CHANNELS 3 Zrotation Xrotation Yrotation\n"
      "      End Site\n      {\n        OFFSET 0 -45 0\n      }\n    }\n  }\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.0333333\n0 0 0 0 0 0 0 0 0 0 0 0 0 0 0\n";
  EXPECT_FLOAT_EQ(ParseBvh(text, "placed.bvh").unit_scale_m, 0.01f);
}

TEST(Bvh, ThreeChannelRootAndUnitGuess) {
  const RawClip raw = ParseBvh(TinyBvh("3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation Yrotation", "0 0 0 0 0 0\n", 1), "r.bvh");
  EXPECT_EQ(raw.channels_per_frame, 6);
  EXPECT_FLOAT_EQ(raw.unit_scale_m, 0.0254f) << "a 15-unit figure is guessed to be in inches";
}

TEST(Bvh, MalformedInputGivesOneReadableLine) {
  EXPECT_NE(ExpectParseError("").find("empty"), std::string::npos);
  EXPECT_NE(ExpectParseError("   \n\r\n").find("empty"), std::string::npos);
  const std::string good = TinyBvh("6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
                                   "3 Zrotation Xrotation Yrotation", "0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n", 2);
  // Truncated file: cut in the middle of the data.
  EXPECT_NE(ExpectParseError(good.substr(0, good.size() - 10)).find("truncated"), std::string::npos);
  // Truncated in the hierarchy.
  EXPECT_NE(ExpectParseError(good.substr(0, 60)).find("end of file"), std::string::npos);
  // Wrong channel count.
  EXPECT_NE(ExpectParseError(TinyBvh("5 Xposition Yposition Zposition Zrotation Xrotation", "3 Zrotation Xrotation Yrotation", "", 1))
                .find("3 or 6"),
            std::string::npos);
  // Data with more values per frame than the channels declare.
  EXPECT_NE(ExpectParseError(TinyBvh("3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation Yrotation", "0 0 0 0 0 0 0\n", 1))
                .find("more values"),
            std::string::npos);
  // Unknown channel name, duplicated channel.
  EXPECT_NE(ExpectParseError(TinyBvh("3 Zrotation Xrotation Wrotation", "3 Zrotation Xrotation Yrotation", "", 1)).find("unknown channel"),
            std::string::npos);
  EXPECT_NE(ExpectParseError(TinyBvh("3 Zrotation Zrotation Yrotation", "3 Zrotation Xrotation Yrotation", "", 1)).find("twice"),
            std::string::npos);
  // NaN and infinity in the data.
  EXPECT_NE(ExpectParseError(TinyBvh("3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation Yrotation", "0 nan 0 0 0 0\n", 1))
                .find("not finite"),
            std::string::npos);
  EXPECT_NE(ExpectParseError(TinyBvh("3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation Yrotation", "0 1e99 0 0 0 0\n", 1))
                .find("not finite"),
            std::string::npos);
  // Garbage token in the data.
  EXPECT_NE(ExpectParseError(TinyBvh("3 Zrotation Xrotation Yrotation", "3 Zrotation Xrotation Yrotation", "0 abc 0 0 0 0\n", 1))
                .find("expected a number"),
            std::string::npos);
  // Bad Frame Time, negative frames.
  std::string bad_time = good;
  bad_time.replace(bad_time.find("0.0333333"), 9, "0");
  EXPECT_NE(ExpectParseError(bad_time).find("Frame Time"), std::string::npos);
  std::string neg = good;
  neg.replace(neg.find("Frames: 2"), 9, "Frames: -2");
  EXPECT_NE(ExpectParseError(neg).find("Frames"), std::string::npos);
}

TEST(Bvh, HugeFrameCountWithoutDataDoesNotAllocate) {
  const std::string text = TinyBvh("6 Xposition Yposition Zposition Zrotation Xrotation Yrotation",
                                   "3 Zrotation Xrotation Yrotation", "0 0 0\n", 10000000);
  const std::string msg = ExpectParseError(text);
  EXPECT_NE(msg.find("truncated"), std::string::npos);
  EXPECT_NE(msg.find("10000000 frames"), std::string::npos);
}

TEST(Bvh, DeepNestingIsRejectedNotOverflowed) {
  std::string text = "HIERARCHY\nROOT a\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  for (int i = 0; i < 400; ++i) text += "JOINT j" + std::to_string(i) + "\n{\nOFFSET 0 1 0\nCHANNELS 3 Xrotation Yrotation Zrotation\n";
  EXPECT_NE(ExpectParseError(text).find("deeper"), std::string::npos);
}

TEST(Bvh, WriteReadRoundTripWithin0_1mm) {
  const Clip walk = MakeBuiltinWalk();
  const std::string text = WriteBvh(walk);
  const RawClip raw = ParseBvh(text, "walk.bvh");
  EXPECT_FLOAT_EQ(raw.unit_scale_m, 0.01f);
  const Clip back = RawToClip(raw);
  ASSERT_EQ(back.FrameCount(), walk.FrameCount());
  // RawToClip keeps the file's (depth-first) joint order; compare by name.
  const auto pw = GlobalPositions(walk), pr = GlobalPositions(back);
  float worst_by_name = 0.0f;
  for (int f = 0; f < walk.FrameCount(); ++f)
    for (int j = 0; j < kCanonicalJointCount; ++j)
      worst_by_name = std::max(worst_by_name, glm::length(pw[f * 24 + j] - pr[f * 24 + back.GetSkeleton().Find(CanonicalJointNames()[j])]));
  EXPECT_LT(worst_by_name, 1e-4f);
  EXPECT_FLOAT_EQ(back.Fps(), 30.0f);
  // And through the canonical retargeting (names match the canonical map).
  const Clip retargeted = Retarget(raw, ResolveJointMap(raw)).clip;
  EXPECT_LT(MaxPositionDifference(walk, retargeted), 1e-3f);
}

TEST(Bvh, RealClipRoundTrip) {
  AINB_REQUIRE_SHARED_DATA(root);
  const std::string path = root + "/dataset-1/data/dataset-1_kick_normal_001.bvh";
  const RawClip raw = ReadBvhFile(path);
  EXPECT_EQ(raw.joints.size(), 22u);  // joint_Root + 21 body joints
  EXPECT_FLOAT_EQ(raw.unit_scale_m, 0.01f);
  const Clip clip = Retarget(raw, ResolveJointMap(raw)).clip;
  const RawClip again = ParseBvh(WriteBvh(clip), "again.bvh");
  EXPECT_LT(MaxPositionDifference(clip, Retarget(again, ResolveJointMap(again)).clip), 1e-4f);
}

TEST(Bvh, FileErrorsNameThePath) {
  const std::string dir = ainb::test::ScratchDir("bvh_files");
  try {
    ReadBvhFile(dir + "/missing.bvh");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.bvh"), std::string::npos);
  }
  // Unwritable output: the folder does not exist; nothing is left behind.
  EXPECT_THROW(WriteBvhFile(MakeBuiltinWalk(), dir + "/no/such/dir/out.bvh"), Error);
  // An existing file is replaced only when the write completes.
  const std::string out = dir + "/out.bvh";
  WriteFileAtomic(out, "old");
  WriteBvhFile(MakeBuiltinWalk(), out);
  EXPECT_GT(std::filesystem::file_size(out), 1000u);
  for (const auto& e : std::filesystem::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp-"), std::string::npos) << e.path();
}

// The same motion written in millimetres (offsets and root positions x10 of
// the writer's centimetres) is recognised as millimetres, and --unit's names
// map to their scales.
TEST(Bvh, MillimetreFilesAreGuessedAndUnitsNamed) {
  const std::string cm = WriteBvh(MakeBuiltinWalk());
  std::istringstream in(cm);
  std::string line, mm;
  bool motion = false;
  int row = 0;
  auto scaled = [](const std::string& l, size_t first, size_t count) {
    std::istringstream ls(l);
    std::string tok, out;
    size_t i = 0;
    while (ls >> tok) {
      if (i >= first && i < first + count) {
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.6g", std::stod(tok) * 10.0);
        tok = buf;
      }
      out += (i ? " " : "") + tok;
      ++i;
    }
    return out;
  };
  while (std::getline(in, line)) {
    const size_t at = line.find("OFFSET");
    if (at != std::string::npos) line = line.substr(0, at) + scaled(line.substr(at), 1, 3);
    else if (motion && ++row > 2) line = scaled(line, 0, 3);  // after "Frames:" and "Frame Time:"
    if (line == "MOTION") motion = true;
    mm += line + "\n";
  }
  const RawClip a = ParseBvh(cm, "cm.bvh"), b = ParseBvh(mm, "mm.bvh");
  EXPECT_FLOAT_EQ(a.unit_scale_m, 0.01f);
  EXPECT_FLOAT_EQ(b.unit_scale_m, 0.001f);
  const Clip ca = RawToClip(a), cb = RawToClip(b);
  for (int f : {0, 90, 180}) EXPECT_NEAR(glm::length(ca.RootTranslation(f) - cb.RootTranslation(f)), 0.0f, 1e-4f);
  BvhImportOptions forced;
  forced.unit_scale_m = BvhUnitScaleM("cm");
  EXPECT_FLOAT_EQ(ParseBvh(mm, "mm.bvh", forced).unit_scale_m, 0.01f) << "--unit overrides the guess";
  EXPECT_FLOAT_EQ(BvhUnitScaleM("mm"), 0.001f);
  EXPECT_FLOAT_EQ(BvhUnitScaleM("in"), 0.0254f);
  EXPECT_FLOAT_EQ(BvhUnitScaleM("m"), 1.0f);
  EXPECT_FLOAT_EQ(BvhUnitScaleM("auto"), 0.0f);
  EXPECT_THROW(BvhUnitScaleM("furlong"), Error);
}

// A BVH saved with a UTF-8 byte-order mark reads like the same file without.
TEST(Bvh, ByteOrderMarkIsAccepted) {
  const std::string text = WriteBvh(MakeBuiltinWalk());
  const RawClip a = ParseBvh(text, "plain.bvh"), b = ParseBvh("\xEF\xBB\xBF" + text, "bom.bvh");
  EXPECT_EQ(a.joints.size(), b.joints.size());
  EXPECT_EQ(a.values, b.values);
}

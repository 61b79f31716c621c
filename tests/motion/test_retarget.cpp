#include <algorithm>
#include <filesystem>
#include <map>
#include <regex>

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
// The built-in walk as BVH with its joints renamed.
std::string RenamedWalkBvh(const std::map<std::string, std::string>& names) {
  std::string text = WriteBvh(MakeBuiltinWalk());
  for (const auto& [from, to] : names)
    text = std::regex_replace(text, std::regex("(JOINT|ROOT) " + from + "\n"), "$1 " + to + "\n");
  return text;
}

std::map<std::string, std::string> BipedRename(const std::string& prefix, const std::string& toe, bool cmu) {
  std::map<std::string, std::string> m = {
      {"pelvis", "Hips"}, {"left_hip", "LeftUpLeg"}, {"right_hip", "RightUpLeg"}, {"left_knee", "LeftLeg"},
      {"right_knee", "RightLeg"}, {"left_ankle", "LeftFoot"}, {"right_ankle", "RightFoot"},
      {"left_foot", "Left" + toe}, {"right_foot", "Right" + toe}, {"neck", "Neck"}, {"head", "Head"},
      {"left_collar", "LeftShoulder"}, {"right_collar", "RightShoulder"}, {"left_shoulder", "LeftArm"},
      {"right_shoulder", "RightArm"}, {"left_elbow", "LeftForeArm"}, {"right_elbow", "RightForeArm"},
      {"left_wrist", "LeftHand"}, {"right_wrist", "RightHand"}, {"left_hand", "LeftHandEnd"},
      {"right_hand", "RightHandEnd"}};
  m["spine1"] = cmu ? "LowerBack" : "Spine";
  m["spine2"] = cmu ? "Spine" : "Spine1";
  m["spine3"] = cmu ? "Spine1" : "Spine2";
  for (auto& [k, v] : m) v = prefix + v;
  return m;
}

void ExpectRetargetsExactly(const std::string& text, const std::string& expected_map) {
  const RawClip raw = ParseBvh(text, "renamed.bvh");
  const JointMap map = ResolveJointMap(raw);
  EXPECT_EQ(map.name, expected_map);
  const RetargetResult r = Retarget(raw, map);
  EXPECT_LT(r.mean_position_error_m, 1e-4f);
  EXPECT_TRUE(IsCanonicalTopology(r.clip.GetSkeleton()));
}
}  // namespace

TEST(Retarget, BuiltinTablesResolveByName) {
  ExpectRetargetsExactly(WriteBvh(MakeBuiltinWalk()), "smpl");
  ExpectRetargetsExactly(RenamedWalkBvh(BipedRename("mixamorig:", "ToeBase", false)), "mixamo");
  ExpectRetargetsExactly(RenamedWalkBvh(BipedRename("", "Toe", false)), "lafan1");
  ExpectRetargetsExactly(RenamedWalkBvh(BipedRename("", "ToeBase", true)), "cmu");
}

TEST(Retarget, NameGuessingForOtherConventions) {
  std::map<std::string, std::string> m = {
      {"pelvis", "pelvis"}, {"left_hip", "thigh_l"}, {"right_hip", "thigh_r"}, {"left_knee", "calf_l"},
      {"right_knee", "calf_r"}, {"left_ankle", "foot_l"}, {"right_ankle", "foot_r"}, {"left_foot", "ball_l"},
      {"right_foot", "ball_r"}, {"spine1", "spine_01"}, {"spine2", "spine_02x"}, {"spine3", "chest"},
      {"neck", "neck"}, {"head", "head"}, {"left_collar", "clavicle_l"}, {"right_collar", "clavicle_r"},
      {"left_shoulder", "upperarm_l"}, {"right_shoulder", "upperarm_r"}, {"left_elbow", "lowerarm_l"},
      {"right_elbow", "lowerarm_r"}, {"left_wrist", "hand_l"}, {"right_wrist", "hand_r"},
      {"left_hand", "finger_l"}, {"right_hand", "finger_r"}};
  const RawClip raw = ParseBvh(RenamedWalkBvh(m), "unreal.bvh");
  const JointMap map = ResolveJointMap(raw);
  EXPECT_EQ(map.name, "guessed");
  EXPECT_EQ(map.source[kLeftHip], "thigh_l");
  EXPECT_EQ(map.source[kSpine3], "chest");
  const RetargetResult r = Retarget(raw, map);
  EXPECT_LT(r.mean_position_error_m, 0.01f);
}

TEST(Retarget, UnknownSkeletonErrorListsJointsAndHowToMap) {
  std::map<std::string, std::string> m;
  for (const std::string& n : CanonicalJointNames()) m[n] = "bone" + std::to_string(m.size());
  const RawClip raw = ParseBvh(RenamedWalkBvh(m), "weird.bvh");
  try {
    ResolveJointMap(raw);
    FAIL();
  } catch (const Error& e) {
    const std::string msg = e.what();
    EXPECT_EQ(msg.rfind("weird.bvh: ", 0), 0u);
    EXPECT_NE(msg.find("bone0"), std::string::npos);
    EXPECT_NE(msg.find("--joint-map"), std::string::npos);
  }
  // A user map fixes it.
  const std::string dir = ainb::test::ScratchDir("jointmap");
  std::string json = "{";
  for (const auto& [canon, bone] : m) json += (json.size() > 1 ? "," : "") + std::string("\"") + canon + "\":\"" + bone + "\"";
  json += "}";
  WriteFileAtomic(dir + "/map.json", json);
  const JointMap user = ReadJointMapFile(dir + "/map.json");
  const RetargetResult r = Retarget(raw, ResolveJointMap(raw, &user));
  EXPECT_LT(r.mean_position_error_m, 1e-4f);
  // A user map that names missing joints is refused with the reason.
  WriteFileAtomic(dir + "/bad.json", "{\"pelvis\": \"nope\"}");
  const JointMap bad = ReadJointMapFile(dir + "/bad.json");
  EXPECT_THROW(ResolveJointMap(raw, &bad), Error);
  WriteFileAtomic(dir + "/typo.json", "{\"pelviss\": \"bone0\"}");
  EXPECT_THROW(ReadJointMapFile(dir + "/typo.json"), Error);
  WriteFileAtomic(dir + "/broken.json", "{");
  EXPECT_THROW(ReadJointMapFile(dir + "/broken.json"), Error);
}

// The foundation's retargeting check on every clip of the shared data:
// mapped joints within 3 cm mean (no scaling needed: bone lengths are the
// source's), and no foot more than 3 cm under the floor.
TEST(Retarget, EverySharedClipMatchesTheSource) {
  AINB_REQUIRE_SHARED_DATA(root);
  int clips = 0;
  float worst_mean = 0.0f, lowest_foot = 1e9f;
  for (const auto& ds : std::filesystem::directory_iterator(root)) {
    if (!std::filesystem::is_directory(ds.path() / "data")) continue;
    for (const auto& f : std::filesystem::directory_iterator(ds.path() / "data")) {
      if (f.path().extension() != ".bvh") continue;
      const RawClip raw = ReadBvhFile(f.path().string());
      // Centimetres (a placement root 4.6 m from the body once made them millimetres).
      ASSERT_FLOAT_EQ(raw.unit_scale_m, 0.01f) << f.path();
      const JointMap map = ResolveJointMap(raw);
      ASSERT_EQ(map.name, "bandai-namco") << f.path();
      const RetargetResult r = Retarget(raw, map);
      // The body stands at a human's size: the pelvis 0.5-1.3 m up in frame 0
      // (the retarget error alone is blind to a wrong unit).
      const float pelvis = r.clip.RootTranslation(0).y;
      EXPECT_TRUE(pelvis > 0.5f && pelvis < 1.3f) << f.path() << ": pelvis at " << pelvis << " m";
      EXPECT_LT(r.mean_position_error_m, 0.03f) << f.path();
      EXPECT_GT(r.min_foot_height_m, -0.03f) << f.path();
      worst_mean = std::max(worst_mean, r.mean_position_error_m);
      lowest_foot = std::min(lowest_foot, r.min_foot_height_m);
      ++clips;
    }
  }
  EXPECT_GT(clips, 800);
  std::printf("retargeted %d clips: worst mean error %.4f cm, lowest foot %.2f cm\n", clips, worst_mean * 100.0f,
              lowest_foot * 100.0f);
}

TEST(Retarget, RealClipFacesWhereItWalks) {
  AINB_REQUIRE_SHARED_DATA(root);
  const RawClip raw = ReadBvhFile(root + "/dataset-2/data/dataset-2_walk_active_001.bvh");
  const Clip c = Retarget(raw, ResolveJointMap(raw)).clip;
  const int mid = c.FrameCount() / 2;
  const glm::vec3 v = c.RootTranslation(mid + 15) - c.RootTranslation(mid - 15);
  const float travel = std::atan2(v.x, v.z);
  EXPECT_LT(std::fabs(std::remainder(travel - RootHeadingRad(c, mid), 6.2831853f)), 0.5f)
      << "a forward walk must face its direction of travel (left/right not mirrored)";
  const float speed = std::sqrt(v.x * v.x + v.z * v.z) / (30.0f / c.Fps());
  EXPECT_TRUE(speed > 0.6f && speed < 2.5f) << "a walk moves at walking speed, not " << speed << " m/s";
}

#include <sstream>

#include "motion/import.h"

// Garbage that parses (every motion value of a real Bandai-Namco file shifted
// one channel along: 14 cm off) is refused by the importer for its retarget
// error, naming the file and the way to read it anyway; the real file imports
// (its joints match within a micrometre).
TEST(Retarget, ImportRefusesALargeRetargetErrorUnlessAccepted) {
  AINB_REQUIRE_SHARED_DATA(root);
  const std::string dir = ainb::test::ScratchDir("retarget_error");
  const std::string real = root + "/dataset-1/data/dataset-1_walk_active_001.bvh";
  const std::string text = ReadFileBytes(real);
  const size_t rows = text.find('\n', text.find("Frame Time:")) + 1;
  const size_t per_row = [&] {
    std::istringstream first(text.substr(rows, text.find('\n', rows) - rows));
    size_t n = 0;
    for (std::string v; first >> v;) ++n;
    return n;
  }();
  std::istringstream values(text.substr(rows));
  std::string v, shifted;
  values >> v;  // drop the first value: every row takes its successor's first
  size_t k = 0;
  while (values >> v) shifted += v + (++k % per_row ? " " : "\n");
  shifted += "0\n";
  WriteFileAtomic(dir + "/shifted.bvh", text.substr(0, rows) + shifted);
  EXPECT_LT(ImportClip(real).retarget_mean_error_m, 0.01f);
  try {
    ImportClip(dir + "/shifted.bvh");
    FAIL() << "a shifted file imported";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("shifted.bvh"), std::string::npos) << m;
    EXPECT_NE(m.find("--accept-retarget-error"), std::string::npos) << m;
  }
  ImportOptions accept;
  accept.accept_retarget_error = true;
  EXPECT_GT(ImportClip(dir + "/shifted.bvh", accept).retarget_mean_error_m, kMaxRetargetMeanErrorM);
}

namespace {
// `raw` without its toe joints (left_foot/right_foot): their channels leave
// every frame; with end_sites the ankles get End Sites where the toes were.
RawClip WithoutToes(RawClip raw, bool end_sites) {
  for (const char* name : {"left_foot", "right_foot"}) {
    const int t = raw.Find(name);
    EXPECT_GE(t, 0) << name;
    const RawJoint toe = raw.joints[t];
    EXPECT_EQ(std::count_if(raw.joints.begin(), raw.joints.end(), [&](const RawJoint& j) { return j.parent == t; }), 0);
    raw.joints[toe.parent].has_end_site = end_sites;
    raw.joints[toe.parent].end_site_offset = end_sites ? toe.offset : glm::vec3(0.0f);
    const int n = static_cast<int>(toe.channels.size()), stride = raw.channels_per_frame;
    std::vector<float> values;
    for (int f = 0; f < raw.frame_count; ++f)
      for (int c = 0; c < stride; ++c)
        if (c < toe.first_channel || c >= toe.first_channel + n) values.push_back(raw.values[static_cast<size_t>(f) * stride + c]);
    raw.values = values;
    raw.channels_per_frame -= n;
    raw.joints.erase(raw.joints.begin() + t);
    for (RawJoint& j : raw.joints) {
      if (j.parent > t) --j.parent;
      if (j.first_channel > toe.first_channel) j.first_channel -= n;
    }
  }
  return raw;
}

// Mean distance (m) of the retargeted toes from the original walk's.
float ToeError(const RetargetResult& r, const Clip& walk) {
  const std::vector<glm::vec3> a = GlobalPositions(r.clip), b = GlobalPositions(walk);
  double sum = 0.0;
  for (int f = 0; f < walk.FrameCount(); ++f)
    for (int j : {kLeftFoot, kRightFoot}) sum += glm::length(a[f * kCanonicalJointCount + j] - b[f * kCanonicalJointCount + j]);
  return static_cast<float>(sum / (2.0 * walk.FrameCount()));
}
}  // namespace

// Older libraries stop the leg at the ankle: the toe is placed from the
// ankle (along its End Site, else forward-down as on the canonical
// skeleton), for a built-in table and for guessed names (3ds Max Biped's
// "Bip01 L Thigh" with Spine/Spine1/Spine2 among them).
TEST(Retarget, ToelessSkeletonsGetTheirToesFromTheAnkle) {
  const Clip walk = MakeBuiltinWalk();
  const RawClip full = ParseBvh(WriteBvh(walk), "walk.bvh");
  for (const bool end_sites : {true, false}) {
    const RawClip raw = WithoutToes(full, end_sites);
    const JointMap map = ResolveJointMap(raw);
    EXPECT_EQ(map.source[kLeftFoot], "");
    const RetargetResult r = Retarget(raw, map);
    EXPECT_LT(ToeError(r, walk), 0.005f) << "end sites " << end_sites;
    EXPECT_LT(r.mean_position_error_m, 0.005f);
  }
  const std::map<std::string, std::string> biped = {
      {"pelvis", "Bip01 Pelvis"},        {"left_hip", "Bip01 L Thigh"},     {"right_hip", "Bip01 R Thigh"},
      {"left_knee", "Bip01 L Calf"},     {"right_knee", "Bip01 R Calf"},    {"left_ankle", "Bip01 L Foot"},
      {"right_ankle", "Bip01 R Foot"},   {"spine1", "Bip01 Spine"},         {"spine2", "Bip01 Spine1"},
      {"spine3", "Bip01 Spine2"},        {"neck", "Bip01 Neck"},            {"head", "Bip01 Head"},
      {"left_collar", "Bip01 L Clavicle"}, {"right_collar", "Bip01 R Clavicle"}, {"left_shoulder", "Bip01 L UpperArm"},
      {"right_shoulder", "Bip01 R UpperArm"}, {"left_elbow", "Bip01 L Forearm"}, {"right_elbow", "Bip01 R Forearm"},
      {"left_wrist", "Bip01 L Hand"},    {"right_wrist", "Bip01 R Hand"},   {"left_hand", "Bip01 L Finger0"},
      {"right_hand", "Bip01 R Finger0"}};
  RawClip raw = WithoutToes(full, true);
  for (RawJoint& j : raw.joints) j.name = biped.at(j.name);
  const JointMap map = ResolveJointMap(raw);
  EXPECT_EQ(map.name, "guessed");
  EXPECT_EQ(map.source[kLeftHip], "Bip01 L Thigh");
  EXPECT_EQ(map.source[kSpine1], "Bip01 Spine");
  EXPECT_EQ(map.source[kSpine2], "Bip01 Spine1");
  EXPECT_EQ(map.source[kSpine3], "Bip01 Spine2");
  const RetargetResult r = Retarget(raw, map);
  EXPECT_LT(ToeError(r, walk), 0.005f);
  EXPECT_LT(r.mean_position_error_m, 0.01f);
}

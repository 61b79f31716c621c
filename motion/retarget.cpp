#include "motion/retarget.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <map>

#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/kinematics.h"
#include "motion/rotation.h"

namespace ainb::motion {
namespace {

JointMap MakeMap(const std::string& name, const std::map<int, std::string>& entries) {
  JointMap m;
  m.name = name;
  for (const auto& [joint, src] : entries) m.source[joint] = src;
  return m;
}

// Mixamo, LaFAN1 and CMU share most of the Biped names; prefix is
// "mixamorig:" for Mixamo.
std::map<int, std::string> BipedNames(const std::string& prefix, const std::string& toe, const std::string& left_hand,
                                      const std::string& right_hand, bool cmu) {
  std::map<int, std::string> m = {
      {kPelvis, "Hips"},          {kLeftHip, "LeftUpLeg"},     {kRightHip, "RightUpLeg"},
      {kLeftKnee, "LeftLeg"},     {kRightKnee, "RightLeg"},    {kLeftAnkle, "LeftFoot"},
      {kRightAnkle, "RightFoot"}, {kLeftFoot, "Left" + toe},   {kRightFoot, "Right" + toe},
      {kNeck, "Neck"},            {kHead, "Head"},             {kLeftCollar, "LeftShoulder"},
      {kRightCollar, "RightShoulder"}, {kLeftShoulder, "LeftArm"}, {kRightShoulder, "RightArm"},
      {kLeftElbow, "LeftForeArm"}, {kRightElbow, "RightForeArm"}, {kLeftWrist, "LeftHand"},
      {kRightWrist, "RightHand"}};
  if (cmu) {
    m[kSpine1] = "LowerBack";
    m[kSpine2] = "Spine";
    m[kSpine3] = "Spine1";
  } else {
    m[kSpine1] = "Spine";
    m[kSpine2] = "Spine1";
    m[kSpine3] = "Spine2";
  }
  if (!left_hand.empty()) m[kLeftHand] = left_hand;
  if (!right_hand.empty()) m[kRightHand] = right_hand;
  for (auto& [joint, name] : m) name = prefix + name;
  return m;
}

std::string Lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Lists the source's joint names for messages.
std::string JointList(const RawClip& raw) {
  std::string s;
  for (size_t i = 0; i < raw.joints.size(); ++i) s += (i ? ", " : "") + raw.joints[i].name;
  return s;
}

std::vector<std::string> MissingJoints(const RawClip& raw, const JointMap& map) {
  std::vector<std::string> missing;
  for (int j = 0; j < kCanonicalJointCount; ++j) {
    const std::string& src = map.source[j];
    if (src.empty()) {
      if (IsRequiredCanonicalJoint(j)) missing.push_back(CanonicalJointNames()[j] + " (unmapped)");
    } else if (raw.Find(src) < 0) {
      missing.push_back(CanonicalJointNames()[j] + " -> '" + src + "' (not in file)");
    }
  }
  return missing;
}

// Name-based guess for common conventions; returns false when unsure.
bool GuessMap(const RawClip& raw, JointMap& out) {
  out = JointMap{};
  out.name = "guessed";
  std::array<int, kCanonicalJointCount> hits{};
  for (const RawJoint& j : raw.joints) {
    std::string n = Lower(j.name);
    if (size_t colon = n.rfind(':'); colon != std::string::npos) n = n.substr(colon + 1);
    std::string flat;
    for (char c : n)
      if (std::isalnum(static_cast<unsigned char>(c))) flat += c;
    int side = 0;  // -1 left, +1 right
    auto strip = [&](const std::string& a) {
      if (flat.rfind(a, 0) == 0) { flat = flat.substr(a.size()); return true; }
      if (flat.size() > a.size() && flat.compare(flat.size() - a.size(), a.size(), a) == 0) {
        flat = flat.substr(0, flat.size() - a.size());
        return true;
      }
      return false;
    };
    if (strip("left")) side = -1;
    else if (strip("right")) side = 1;
    else if ((n.size() > 2 && (n.rfind("l_", 0) == 0 || n.compare(n.size() - 2, 2, "_l") == 0 ||
                               n.compare(n.size() - 2, 2, ".l") == 0)))
      side = -1, flat = (n.rfind("l_", 0) == 0) ? flat.substr(1) : flat.substr(0, flat.size() - 1);
    else if ((n.size() > 2 && (n.rfind("r_", 0) == 0 || n.compare(n.size() - 2, 2, "_r") == 0 ||
                               n.compare(n.size() - 2, 2, ".r") == 0)))
      side = 1, flat = (n.rfind("r_", 0) == 0) ? flat.substr(1) : flat.substr(0, flat.size() - 1);
    int joint = -1;
    auto is = [&](std::initializer_list<const char*> words) {
      return std::any_of(words.begin(), words.end(), [&](const char* w) { return flat == w; });
    };
    if (side == 0) {
      if (is({"hips", "pelvis", "hip"})) joint = kPelvis;
      else if (is({"neck"})) joint = kNeck;
      else if (is({"head"})) joint = kHead;
      else if (is({"chest", "spine2", "upperchest", "spine03"})) joint = kSpine3;
      else if (is({"spine02"})) joint = kSpine2;
      else if (is({"spine", "spine1", "spine01"})) joint = kSpine1;
    } else {
      const bool left = side < 0;
      if (is({"upleg", "upperleg", "thigh", "hip"})) joint = left ? kLeftHip : kRightHip;
      else if (is({"leg", "lowerleg", "knee", "shin", "calf"})) joint = left ? kLeftKnee : kRightKnee;
      else if (is({"foot", "ankle"})) joint = left ? kLeftAnkle : kRightAnkle;
      else if (is({"toe", "toes", "toebase", "ball"})) joint = left ? kLeftFoot : kRightFoot;
      else if (is({"shoulder", "clavicle", "collar"})) joint = left ? kLeftCollar : kRightCollar;
      else if (is({"arm", "upperarm"})) joint = left ? kLeftShoulder : kRightShoulder;
      else if (is({"forearm", "lowerarm", "elbow"})) joint = left ? kLeftElbow : kRightElbow;
      else if (is({"hand", "wrist"})) joint = left ? kLeftWrist : kRightWrist;
    }
    if (joint >= 0) {
      ++hits[joint];
      out.source[joint] = j.name;
    }
  }
  for (int j = 0; j < kCanonicalJointCount; ++j) {
    if (hits[j] > 1) return false;  // ambiguous: refuse to guess
    if (IsRequiredCanonicalJoint(j) && hits[j] != 1) return false;
  }
  return true;
}

// Orthonormal frame with x along `lateral`, y along `up` (orthogonalised),
// z = x cross y (forward for a body whose left is +x and up is +y).
glm::quat FrameFromVectors(const glm::vec3& lateral, const glm::vec3& up) {
  glm::vec3 x = lateral;
  if (glm::dot(x, x) < 1e-12f) x = glm::vec3(1, 0, 0);
  x = glm::normalize(x);
  glm::vec3 y = up - glm::dot(up, x) * x;
  if (glm::dot(y, y) < 1e-12f) y = std::fabs(x.y) < 0.9f ? glm::vec3(0, 1, 0) - x.y * x : glm::vec3(0, 0, 1);
  y = glm::normalize(y);
  return QuatFromMat(glm::mat3(x, y, glm::cross(x, y)));
}

glm::vec3 SafeDirection(const glm::vec3& v, const glm::vec3& fallback) {
  const float l = glm::length(v);
  return l > 1e-8f ? v / l : fallback;
}

struct Retargeter {
  const RawClip& raw;
  const JointMap& map;
  std::array<int, kCanonicalJointCount> src{};  // source index or -1

  // Target world positions of the canonical joints (metres) and the
  // "virtual child" directions used for leaves, for one source pose.
  void Targets(const std::vector<glm::vec3>& sp, const std::vector<glm::quat>& sr,
               std::array<glm::vec3, kCanonicalJointCount>& t,
               std::array<glm::vec3, kCanonicalJointCount>& leaf_dir, int frame) const {
    const auto& canon = CanonicalSkeleton();
    for (int j = 0; j < kCanonicalJointCount; ++j)
      if (src[j] >= 0) t[j] = sp[src[j]];
    // Spine chain: interpolate missing joints between mapped neighbours.
    const int chain[] = {kPelvis, kSpine1, kSpine2, kSpine3};
    for (int i = 1; i < 3; ++i) {
      if (src[chain[i]] >= 0) continue;
      int lo = i - 1;
      while (src[chain[lo]] < 0) --lo;
      int hi = i + 1;
      while (src[chain[hi]] < 0) ++hi;
      const float a = static_cast<float>(i - lo) / (hi - lo);
      t[chain[i]] = glm::mix(t[chain[lo]], t[chain[hi]], a);
    }
    // Leaves: the bone into the leaf, turned by the leaf's own rotation.
    for (int leaf : {kHead, kLeftFoot, kRightFoot, kLeftWrist, kRightWrist, kLeftHand, kRightHand}) {
      const int s = src[leaf];
      if (s < 0) continue;
      const glm::vec3 local = raw.LocalTranslation(frame, s);
      const glm::vec3 fallback = t[leaf] - t[canon.parents[leaf]];
      leaf_dir[leaf] = SafeDirection(sr[s] * SafeDirection(local, glm::vec3(0, 1, 0)), SafeDirection(fallback, glm::vec3(0, 1, 0)));
    }
    for (int hand : {kLeftHand, kRightHand}) {
      const int wrist = canon.parents[hand], elbow = canon.parents[wrist];
      if (src[hand] >= 0) continue;
      const float forearm = glm::length(t[wrist] - t[elbow]);
      const float len = canon.rest_offsets_m[hand].x != 0.0f
                            ? std::fabs(canon.rest_offsets_m[hand].x) * forearm / std::fabs(canon.rest_offsets_m[wrist].x)
                            : 0.08f;
      t[hand] = t[wrist] + leaf_dir[wrist] * len;
      leaf_dir[hand] = leaf_dir[wrist];
    }
  }

  glm::vec3 SpineUp(const std::array<glm::vec3, kCanonicalJointCount>& t) const {
    return t[kSpine1] - t[kPelvis];
  }

  // Canonical global rotations reproducing the target bone directions.
  void GlobalRotations(const std::array<glm::vec3, kCanonicalJointCount>& t,
                       const std::array<glm::vec3, kCanonicalJointCount>& leaf_dir,
                       std::array<glm::quat, kCanonicalJointCount>& g) const {
    const auto& canon = CanonicalSkeleton();
    std::array<int, kCanonicalJointCount> only_child;
    only_child.fill(-1);
    std::array<int, kCanonicalJointCount> child_count{};
    for (int j = 1; j < kCanonicalJointCount; ++j) {
      ++child_count[canon.parents[j]];
      only_child[canon.parents[j]] = j;
    }
    for (int j = 0; j < kCanonicalJointCount; ++j) {
      if (j == kPelvis) {
        g[j] = FrameFromVectors(t[kLeftHip] - t[kRightHip], SpineUp(t));
        continue;
      }
      const glm::quat& gp = g[canon.parents[j]];
      if (j == kSpine3) {
        g[j] = FrameFromVectors(t[kLeftCollar] - t[kRightCollar], t[kNeck] - t[kSpine3]);
        continue;
      }
      glm::vec3 rest_dir, want;
      if (child_count[j] == 1) {
        const int c = only_child[j];
        rest_dir = CanonicalBoneDirection(c);
        want = t[c] - t[j];
      } else {  // leaf: continue the incoming bone
        rest_dir = CanonicalBoneDirection(j);
        want = leaf_dir[j];
      }
      const glm::vec3 now = gp * rest_dir;
      g[j] = glm::normalize(RotationBetween(now, SafeDirection(want, now)) * gp);
    }
  }
};

}  // namespace

bool IsRequiredCanonicalJoint(int joint) {
  return joint != kSpine1 && joint != kSpine2 && joint != kLeftHand && joint != kRightHand;
}

const std::vector<JointMap>& BuiltinJointMaps() {
  static const std::vector<JointMap> maps = {
      [] {  // our own exports (and any SMPL-named skeleton)
        JointMap m;
        m.name = "smpl";
        for (int j = 0; j < kCanonicalJointCount; ++j) m.source[j] = CanonicalJointNames()[j];
        return m;
      }(),
      MakeMap("bandai-namco",
              {{kPelvis, "Hips"},           {kLeftHip, "UpperLeg_L"},    {kRightHip, "UpperLeg_R"},
               {kSpine1, "Spine"},          {kLeftKnee, "LowerLeg_L"},   {kRightKnee, "LowerLeg_R"},
               {kLeftAnkle, "Foot_L"},      {kRightAnkle, "Foot_R"},     {kSpine3, "Chest"},
               {kLeftFoot, "Toes_L"},       {kRightFoot, "Toes_R"},      {kNeck, "Neck"},
               {kLeftCollar, "Shoulder_L"}, {kRightCollar, "Shoulder_R"}, {kHead, "Head"},
               {kLeftShoulder, "UpperArm_L"}, {kRightShoulder, "UpperArm_R"}, {kLeftElbow, "LowerArm_L"},
               {kRightElbow, "LowerArm_R"}, {kLeftWrist, "Hand_L"},      {kRightWrist, "Hand_R"}}),
      MakeMap("mixamo", BipedNames("mixamorig:", "ToeBase", "LeftHandMiddle1", "RightHandMiddle1", false)),
      MakeMap("lafan1", BipedNames("", "Toe", "", "", false)),
      MakeMap("cmu", BipedNames("", "ToeBase", "LeftFingerBase", "RightFingerBase", true)),
  };
  return maps;
}

JointMap ReadJointMapFile(const std::string& path) { return ParseJointMap(ReadFileBytes(path), path); }

JointMap ParseJointMap(const std::string& text, const std::string& path) {
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const std::exception& e) {
    throw FileError(path, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!j.is_object()) throw FileError(path, "a joint map must be a JSON object {\"pelvis\": \"Hips\", ...}");
  JointMap m;
  m.name = path;
  for (const auto& [key, value] : j.items()) {
    const auto& names = CanonicalJointNames();
    auto it = std::find(names.begin(), names.end(), key);
    if (it == names.end()) throw FileError(path, "unknown canonical joint '" + key + "' (valid: pelvis, left_hip, ...)");
    if (!value.is_string()) throw FileError(path, "value of '" + key + "' must be a joint name string");
    m.source[it - names.begin()] = value.get<std::string>();
  }
  return m;
}

JointMap ResolveJointMap(const RawClip& raw, const JointMap* user_map) {
  if (user_map) {
    const auto missing = MissingJoints(raw, *user_map);
    if (!missing.empty()) {
      std::string s;
      for (const auto& m : missing) s += (s.empty() ? "" : "; ") + m;
      throw Error(raw.source + ": joint map '" + user_map->name + "' does not fit: " + s + ". Joints in the file: " +
                  JointList(raw));
    }
    return *user_map;
  }
  for (JointMap m : BuiltinJointMaps()) {
    // Optional joints the file lacks are placed by rule instead.
    for (int j = 0; j < kCanonicalJointCount; ++j)
      if (!IsRequiredCanonicalJoint(j) && !m.source[j].empty() && raw.Find(m.source[j]) < 0) m.source[j].clear();
    if (MissingJoints(raw, m).empty()) return m;
  }
  JointMap guessed;
  if (GuessMap(raw, guessed)) return guessed;
  throw Error(raw.source + ": unknown skeleton (no built-in joint map fits and the names are ambiguous). Joints found: " +
              JointList(raw) +
              ". Write a JSON joint map from canonical names to these, e.g. {\"pelvis\": \"Hips\", \"left_hip\": "
              "\"LeftUpLeg\", ...} covering pelvis, both hips, knees, ankles, toes (left_foot/right_foot), spine3, "
              "neck, head, collars, shoulders, elbows and wrists, and pass it with --joint-map FILE");
}

RetargetResult Retarget(const RawClip& raw, const JointMap& map) {
  Retargeter rt{raw, map, {}};
  for (int j = 0; j < kCanonicalJointCount; ++j) {
    rt.src[j] = map.source[j].empty() ? -1 : raw.Find(map.source[j]);
    if (!map.source[j].empty() && rt.src[j] < 0)
      throw Error(raw.source + ": joint map '" + map.name + "' names '" + map.source[j] + "' for " +
                  CanonicalJointNames()[j] + ", which the file lacks");
    if (map.source[j].empty() && IsRequiredCanonicalJoint(j))
      throw Error(raw.source + ": joint map '" + map.name + "' leaves required joint " + CanonicalJointNames()[j] +
                  " unmapped");
  }
  const auto& canon = CanonicalSkeleton();

  // Rest pose: bone lengths, and pelvis/spine3 child offsets in their frames.
  std::vector<glm::vec3> sp;
  std::vector<glm::quat> sr;
  std::array<glm::vec3, kCanonicalJointCount> t{}, leaf{};
  std::array<glm::quat, kCanonicalJointCount> g{};
  raw.GlobalPose(-1, sp, sr);
  rt.Targets(sp, sr, t, leaf, -1);
  rt.GlobalRotations(t, leaf, g);
  ClipData d;
  d.fps = raw.fps;
  d.skeleton = canon;
  for (int j = 1; j < kCanonicalJointCount; ++j) {
    const int p = canon.parents[j];
    if (p == kPelvis || p == kSpine3) {
      d.skeleton.rest_offsets_m[j] = glm::inverse(g[p]) * (t[j] - t[p]);
    } else {
      d.skeleton.rest_offsets_m[j] = CanonicalBoneDirection(j) * glm::length(t[j] - t[p]);
    }
  }
  d.skeleton.rest_offsets_m[0] = glm::vec3(0.0f, t[kPelvis].y - std::min(t[kLeftFoot].y, t[kRightFoot].y), 0.0f);

  const int frames = raw.frame_count;
  d.root_translation_m.resize(frames);
  d.local_rotations.resize(static_cast<size_t>(frames) * kCanonicalJointCount);
  std::vector<std::array<glm::vec3, kCanonicalJointCount>> targets(frames);
  for (int f = 0; f < frames; ++f) {
    raw.GlobalPose(f, sp, sr);
    rt.Targets(sp, sr, t, leaf, f);
    rt.GlobalRotations(t, leaf, g);
    targets[f] = t;
    d.root_translation_m[f] = t[kPelvis];
    for (int j = 0; j < kCanonicalJointCount; ++j) {
      const glm::quat local = j == 0 ? g[0] : glm::inverse(g[canon.parents[j]]) * g[j];
      d.local_rotations[static_cast<size_t>(f) * kCanonicalJointCount + j] = glm::normalize(local);
    }
  }
  RetargetResult result{Clip::Create(std::move(d), raw.source), map, 0.0f, 0.0f, 0.0f};

  // Check: mapped joints' positions against the source's.
  double sum = 0.0;
  long count = 0;
  float min_foot = 1e9f;
  std::vector<glm::vec3> pos(kCanonicalJointCount);
  for (int f = 0; f < frames; ++f) {
    ForwardKinematicsJob fk;
    fk.skeleton = &result.clip.GetSkeleton();
    fk.root_translation_m = result.clip.RootTranslation(f);
    fk.local_rotations = result.clip.FrameRotations(f);
    fk.global_positions_m = pos;
    fk.Run();
    for (int j = 0; j < kCanonicalJointCount; ++j) {
      if (rt.src[j] < 0) continue;
      const float e = glm::length(pos[j] - targets[f][j]);
      sum += e;
      ++count;
      result.max_position_error_m = std::max(result.max_position_error_m, e);
    }
    for (int j : {kLeftAnkle, kRightAnkle, kLeftFoot, kRightFoot}) min_foot = std::min(min_foot, pos[j].y);
  }
  result.mean_position_error_m = count ? static_cast<float>(sum / count) : 0.0f;
  result.min_foot_height_m = min_foot;
  return result;
}

}  // namespace ainb::motion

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
// A name is split into lower-case words at separators (space, '_', '.',
// '-', ':'; a namespace before the last ':' is dropped), and a word "l",
// "left", "r" or "right", or a "left"/"right" at either end of a word,
// gives the side ("LeftUpLeg", "Bip01 L Thigh", "thigh.L", "L_Knee"); "bip01"
// and "bip001" words (3ds Max Biped) are dropped. The spine joints ("spine",
// "spineN", "chest", "upperchest") are ordered along the hierarchy: the
// first is spine1, the last spine3, one between them spine2.
bool GuessMap(const RawClip& raw, JointMap& out) {
  out = JointMap{};
  out.name = "guessed";
  std::array<int, kCanonicalJointCount> hits{};
  std::vector<int> spine;  // source joints, in file (topological) order
  for (size_t index = 0; index < raw.joints.size(); ++index) {
    const RawJoint& j = raw.joints[index];
    std::string n = Lower(j.name);
    if (size_t colon = n.rfind(':'); colon != std::string::npos) n = n.substr(colon + 1);
    std::vector<std::string> words(1);
    for (char c : n) {
      if (std::isalnum(static_cast<unsigned char>(c))) words.back() += c;
      else if (!words.back().empty()) words.emplace_back();
    }
    int side = 0;  // -1 left, +1 right
    std::string flat;
    for (std::string& w : words) {
      if (w == "l" || w == "left") side = -1;
      else if (w == "r" || w == "right") side = 1;
      else if (w != "bip01" && w != "bip001") flat += w;
    }
    auto strip = [&](const std::string& a) {
      if (flat.size() > a.size() && flat.rfind(a, 0) == 0) { flat = flat.substr(a.size()); return true; }
      if (flat.size() > a.size() && flat.compare(flat.size() - a.size(), a.size(), a) == 0) {
        flat = flat.substr(0, flat.size() - a.size());
        return true;
      }
      return false;
    };
    if (side == 0) {
      if (strip("left")) side = -1;
      else if (strip("right")) side = 1;
    }
    int joint = -1;
    auto is = [&](std::initializer_list<const char*> names) {
      return std::any_of(names.begin(), names.end(), [&](const char* w) { return flat == w; });
    };
    if (side == 0) {
      if (is({"hips", "pelvis", "hip"})) joint = kPelvis;
      else if (is({"neck"})) joint = kNeck;
      else if (is({"head"})) joint = kHead;
      else if (is({"chest", "upperchest"}) || (flat.rfind("spine", 0) == 0 &&
                                                 flat.find_first_not_of("0123456789", 5) == std::string::npos))
        spine.push_back(static_cast<int>(index));
    } else {
      const bool left = side < 0;
      if (is({"upleg", "upperleg", "thigh", "hip"})) joint = left ? kLeftHip : kRightHip;
      else if (is({"leg", "lowerleg", "knee", "shin", "calf"})) joint = left ? kLeftKnee : kRightKnee;
      else if (is({"foot", "ankle"})) joint = left ? kLeftAnkle : kRightAnkle;
      else if (is({"toe", "toes", "toebase", "ball", "toe0"})) joint = left ? kLeftFoot : kRightFoot;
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
  // The spine joints must form one chain (each a descendant of the one before).
  for (size_t i = 1; i < spine.size(); ++i) {
    int p = raw.joints[spine[i]].parent;
    while (p >= 0 && p != spine[i - 1]) p = raw.joints[p].parent;
    if (p < 0) return false;
  }
  if (!spine.empty()) {
    out.source[kSpine3] = raw.joints[spine.back()].name, hits[kSpine3] = 1;
    if (spine.size() >= 2) out.source[kSpine1] = raw.joints[spine.front()].name, hits[kSpine1] = 1;
    if (spine.size() >= 3) out.source[kSpine2] = raw.joints[spine[spine.size() / 2]].name, hits[kSpine2] = 1;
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
  // A toe the file lacks (older mocap stops at the ankle): its offset from
  // the ankle in the rest pose (metres, world axes), carried by the ankle's
  // rotation every frame. Set by PlaceMissingToes.
  std::array<glm::vec3, 2> toe_rest_offset{};

  // The missing toes' rest offsets: along the ankle's End Site when it has
  // one (the foot's direction in the file), else forward and down as on the
  // canonical skeleton, facing where the rest pose faces (left hip minus
  // right hip, crossed with up); the length is the canonical foot's, scaled
  // by the leg length of the file to the canonical one.
  void PlaceMissingToes() {
    const auto& canon = CanonicalSkeleton();
    std::vector<glm::vec3> sp;
    std::vector<glm::quat> sr;
    raw.GlobalPose(-1, sp, sr);
    const glm::vec3 up(0, 1, 0);
    const glm::vec3 lateral = SafeDirection(sp[src[kLeftHip]] - sp[src[kRightHip]], glm::vec3(1, 0, 0));
    const glm::vec3 forward = SafeDirection(glm::cross(lateral, up), glm::vec3(0, 0, 1));
    for (int side = 0; side < 2; ++side) {
      const int toe = side == 0 ? kLeftFoot : kRightFoot, ankle = canon.parents[toe], knee = canon.parents[ankle],
                hip = canon.parents[knee];
      if (src[toe] >= 0) continue;
      const float leg = glm::length(sp[src[knee]] - sp[src[hip]]) + glm::length(sp[src[ankle]] - sp[src[knee]]);
      const float canon_leg = glm::length(canon.rest_offsets_m[knee]) + glm::length(canon.rest_offsets_m[ankle]);
      const glm::vec3 o = canon.rest_offsets_m[toe];  // x lateral, y up, z forward
      const glm::vec3 guess = o.x * lateral + o.y * up + o.z * forward;
      const RawJoint& a = raw.joints[src[ankle]];
      const glm::vec3 end = a.end_site_offset * raw.unit_scale_m;
      const glm::vec3 dir = a.has_end_site && glm::length(end) > 0.02f ? glm::normalize(end) : glm::normalize(guess);
      toe_rest_offset[side] = dir * glm::length(o) * (canon_leg > 0.0f ? leg / canon_leg : 1.0f);
    }
  }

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
    for (int side = 0; side < 2; ++side) {
      const int toe = side == 0 ? kLeftFoot : kRightFoot, ankle = canon.parents[toe];
      if (src[toe] >= 0) continue;
      t[toe] = t[ankle] + sr[src[ankle]] * toe_rest_offset[side];
      leaf_dir[toe] = SafeDirection(sr[src[ankle]] * toe_rest_offset[side], glm::vec3(0, 0, 1));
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
  return joint != kSpine1 && joint != kSpine2 && joint != kLeftHand && joint != kRightHand && joint != kLeftFoot &&
         joint != kRightFoot;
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
              "\"LeftUpLeg\", ...} covering pelvis, both hips, knees, ankles, spine3, "
              "neck, head, collars, shoulders, elbows and wrists (toes left_foot/right_foot, spine1/spine2 and hands "
              "when the file has them), and pass it with --joint-map FILE");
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
  rt.PlaceMissingToes();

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

// Retargeting a RawClip (any skeleton) onto the canonical 24-joint skeleton
// by joint-name mapping.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "motion/bvh.h"
#include "motion/clip.h"

namespace ainb::motion {

// For each canonical joint, the source joint's name, or "" when the source
// has no such joint (then it is placed by a rule: spine joints interpolated
// along the spine, hands continued from the wrist).
struct JointMap {
  std::string name;  // "smpl", "bandai-namco", "cmu", "mixamo", "lafan1", "guessed", or a file path
  std::array<std::string, kCanonicalJointCount> source{};
};

// Canonical joints every map must provide (all but spine1, spine2, the
// toes and the hands: a missing spine joint is interpolated, a missing toe
// is placed from its ankle along the ankle's End Site or forward-down as on
// the canonical skeleton, a missing hand continues the forearm).
bool IsRequiredCanonicalJoint(int joint);

// The built-in tables.
const std::vector<JointMap>& BuiltinJointMaps();
// Reads a JSON joint map: {"pelvis": "Hips", "left_hip": "LeftUpLeg", ...}
// with canonical names as keys. Throws Error naming the file.
JointMap ReadJointMapFile(const std::string& path);
// The same from the file's text (`path` names it in errors).
JointMap ParseJointMap(const std::string& text, const std::string& path);

// Chooses the map for a source skeleton: `user_map` when given (checked),
// else the first built-in table whose required joints all exist, else a
// name-based guess when it is unambiguous. Throws Error listing the joints
// found and how to write a map when none fits.
JointMap ResolveJointMap(const RawClip& raw, const JointMap* user_map = nullptr);

struct RetargetResult {
  Clip clip;              // canonical skeleton, rest offsets scaled to the source's bone lengths
  JointMap map;           // the map used
  // Mean and max distance between mapped joints' positions in the source and
  // in the retargeted clip, over all frames, metres.
  float mean_position_error_m = 0.0f;
  float max_position_error_m = 0.0f;
  // Lowest height of any foot joint (ankles, toes) over the clip, metres.
  float min_foot_height_m = 0.0f;
};

// Retargets. Method: source world positions per frame -> canonical global
// rotations that reproduce the source's bone directions (pelvis and spine3
// from two-vector frames, other joints by the shortest swing from their
// parent's frame, so no twist is added), with bone lengths from the source's
// rest pose. Throws Error when the map does not fit the source.
RetargetResult Retarget(const RawClip& raw, const JointMap& map);

}  // namespace ainb::motion

#include "motion/skeleton.h"

#include <cmath>

namespace ainb::motion {

int Skeleton::Find(const std::string& name) const {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] == name) return static_cast<int>(i);
  return -1;
}

std::string Skeleton::Validate() const {
  if (names.empty()) return "skeleton has no joints";
  if (parents.size() != names.size() || rest_offsets_m.size() != names.size())
    return "skeleton arrays differ in length (names " + std::to_string(names.size()) +
           ", parents " + std::to_string(parents.size()) + ", offsets " +
           std::to_string(rest_offsets_m.size()) + ")";
  if (parents[0] != -1) return "first joint '" + names[0] + "' must be the root (parent -1)";
  for (size_t i = 1; i < names.size(); ++i) {
    if (parents[i] < 0 || parents[i] >= static_cast<int>(i))
      return "joint '" + names[i] + "' has parent index " + std::to_string(parents[i]) +
             " (must be an earlier joint)";
  }
  for (size_t i = 0; i < names.size(); ++i) {
    const glm::vec3& o = rest_offsets_m[i];
    if (!std::isfinite(o.x) || !std::isfinite(o.y) || !std::isfinite(o.z))
      return "joint '" + names[i] + "' has a non-finite rest offset";
  }
  return {};
}

const std::vector<std::string>& CanonicalJointNames() {
  static const std::vector<std::string> names = {
      "pelvis",     "left_hip",       "right_hip",      "spine1",     "left_knee",
      "right_knee", "spine2",         "left_ankle",     "right_ankle", "spine3",
      "left_foot",  "right_foot",     "neck",           "left_collar", "right_collar",
      "head",       "left_shoulder",  "right_shoulder", "left_elbow", "right_elbow",
      "left_wrist", "right_wrist",    "left_hand",      "right_hand"};
  return names;
}

const std::vector<int>& CanonicalParents() {
  static const std::vector<int> parents = {-1, 0,  0,  0,  1,  2,  3,  4,  5,  6,  7,  8,
                                           9,  9,  9,  12, 13, 14, 16, 17, 18, 19, 20, 21};
  return parents;
}

const Skeleton& CanonicalSkeleton() {
  // Offsets are symmetric, rounded SMPL-like proportions (our own numbers):
  // pelvis 0.93 m above the floor in rest, ankle 0.08 m, total ~1.7 m.
  static const Skeleton skel = [] {
    Skeleton s;
    s.names = CanonicalJointNames();
    s.parents = CanonicalParents();
    s.rest_offsets_m = {
        {0.0f, 0.93f, 0.0f},      // pelvis (root rest position)
        {0.09f, -0.08f, 0.0f},    // left_hip
        {-0.09f, -0.08f, 0.0f},   // right_hip
        {0.0f, 0.11f, -0.01f},    // spine1
        {0.0f, -0.39f, 0.0f},     // left_knee
        {0.0f, -0.39f, 0.0f},     // right_knee
        {0.0f, 0.13f, 0.0f},      // spine2
        {0.0f, -0.38f, 0.0f},     // left_ankle
        {0.0f, -0.38f, 0.0f},     // right_ankle
        {0.0f, 0.06f, 0.0f},      // spine3
        {0.0f, -0.06f, 0.12f},    // left_foot (toe base)
        {0.0f, -0.06f, 0.12f},    // right_foot
        {0.0f, 0.21f, -0.04f},    // neck
        {0.07f, 0.12f, -0.03f},   // left_collar
        {-0.07f, 0.12f, -0.03f},  // right_collar
        {0.0f, 0.09f, 0.05f},     // head
        {0.10f, 0.03f, 0.0f},     // left_shoulder
        {-0.10f, 0.03f, 0.0f},    // right_shoulder
        {0.26f, 0.0f, 0.0f},      // left_elbow
        {-0.26f, 0.0f, 0.0f},     // right_elbow
        {0.25f, 0.0f, 0.0f},      // left_wrist
        {-0.25f, 0.0f, 0.0f},     // right_wrist
        {0.08f, 0.0f, 0.0f},      // left_hand
        {-0.08f, 0.0f, 0.0f},     // right_hand
    };
    return s;
  }();
  return skel;
}

bool IsCanonicalTopology(const Skeleton& skel) {
  return skel.names == CanonicalJointNames() && skel.parents == CanonicalParents();
}

glm::vec3 CanonicalBoneDirection(int joint) {
  const glm::vec3 o = CanonicalSkeleton().rest_offsets_m[joint];
  return glm::normalize(o);
}

float RestAnkleDropM(const Skeleton& s) {
  float drop = 0.0f;
  for (int ankle : {kLeftAnkle, kRightAnkle})
    for (int j = ankle; j > 0; j = s.parents[j]) drop -= 0.5f * s.rest_offsets_m[j].y;
  return drop;
}

float LegScaleFromSharedMocap(const Skeleton& s) {
  const float r = RestAnkleDropM(s) / kSharedMocapAnkleDropM;
  return std::fabs(r - 1.0f) < 1e-3f ? 1.0f : r;
}

}  // namespace ainb::motion

// Skeletons: joint names, parent indices and rest offsets.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>

namespace ainb::motion {

// A joint hierarchy in topological order (every parent index is smaller than
// its child's; the root's parent is -1). Rest offsets are the child joint's
// position in its parent's frame when every local rotation is identity, in
// metres.
struct Skeleton {
  std::vector<std::string> names;
  std::vector<int> parents;
  std::vector<glm::vec3> rest_offsets_m;

  int JointCount() const { return static_cast<int>(names.size()); }
  // Index of the joint with this exact name, or -1.
  int Find(const std::string& name) const;
  // Empty when the skeleton is consistent; otherwise the first problem found.
  std::string Validate() const;
};

// Indices of the canonical SMPL 24-joint skeleton.
enum CanonicalJoint : int {
  kPelvis = 0, kLeftHip, kRightHip, kSpine1, kLeftKnee, kRightKnee, kSpine2,
  kLeftAnkle, kRightAnkle, kSpine3, kLeftFoot, kRightFoot, kNeck,
  kLeftCollar, kRightCollar, kHead, kLeftShoulder, kRightShoulder,
  kLeftElbow, kRightElbow, kLeftWrist, kRightWrist, kLeftHand, kRightHand,
  kCanonicalJointCount
};

// SMPL's joint names in index order.
const std::vector<std::string>& CanonicalJointNames();
// SMPL's parent table.
const std::vector<int>& CanonicalParents();

// The canonical skeleton: SMPL topology, Y up, metres, facing +Z with the
// character's left on +X, T-pose rest (arms along +-X, legs and spine
// along +-Y), proportions of a 1.7 m adult. Each call returns the same values.
const Skeleton& CanonicalSkeleton();

// True when skel has the canonical names and parents (offsets may differ).
bool IsCanonicalTopology(const Skeleton& skel);

// Unit T-pose direction of the bone from joint's parent to joint (the rest
// offset's direction) on the canonical skeleton. Undefined for the root.
glm::vec3 CanonicalBoneDirection(int joint);

// How far the ankles hang below the root in the rest pose (m, the mean of
// both legs; canonical topology): the leg length that sets how high a body
// is carried over the floor.
float RestAnkleDropM(const Skeleton& skel);
// ... of the skeleton every clip of the shared mocap is retargeted onto
// (../shared/data; a data test checks it): the proportions the models
// learned, so their root heights are for legs this long.
inline constexpr float kSharedMocapAnkleDropM = 0.8226f;
// How many times as long `skel`'s legs are as the shared mocap's (the
// RestAnkleDropM ratio): the factor for motion the models made, carried by
// `skel` (motion::ScaleRootTranslation). Exactly 1 within 0.1% (the shared
// clips themselves).
float LegScaleFromSharedMocap(const Skeleton& skel);

}  // namespace ainb::motion

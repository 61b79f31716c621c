// Clips: a skeleton and, per frame, a root translation and local joint
// rotations. A Clip is valid by construction.
#pragma once

#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "motion/skeleton.h"
#include "motion/span.h"

namespace ainb::motion {

// Unchecked clip contents, for building a Clip.
struct ClipData {
  float fps = 30.0f;  // frames per second, > 0
  Skeleton skeleton;
  // World position of the root joint per frame, metres (replaces the root's
  // rest offset).
  std::vector<glm::vec3> root_translation_m;
  // Local rotation of every joint per frame, frame-major:
  // local_rotations[frame * joint_count + joint]. Unit quaternions.
  std::vector<glm::quat> local_rotations;
};

// Immutable, validated clip. Quaternions are renormalised on construction.
class Clip {
 public:
  // Tolerance on |q| - 1 accepted by validation (before renormalising).
  static constexpr float kUnitTolerance = 1e-3f;

  // Returns an empty string when data is a valid clip, else the first reason
  // it is not (one line).
  static std::string Validate(const ClipData& data);
  // Validates and builds; throws Error("<what>: <reason>") when invalid, with
  // what = `source` (a file name, say) or "clip".
  static Clip Create(ClipData data, const std::string& source = "");

  int FrameCount() const { return static_cast<int>(data_.root_translation_m.size()); }
  int JointCount() const { return data_.skeleton.JointCount(); }
  float Fps() const { return data_.fps; }
  // (frames - 1) / fps: the time between the first and last frame.
  float DurationS() const { return FrameCount() > 1 ? (FrameCount() - 1) / data_.fps : 0.0f; }
  const Skeleton& GetSkeleton() const { return data_.skeleton; }
  const glm::vec3& RootTranslation(int frame) const { return data_.root_translation_m[frame]; }
  const glm::quat& Rotation(int frame, int joint) const {
    return data_.local_rotations[static_cast<size_t>(frame) * JointCount() + joint];
  }
  // The local rotations of one frame (JointCount() entries).
  Span<const glm::quat> FrameRotations(int frame) const {
    return Span<const glm::quat>(data_.local_rotations.data() + static_cast<size_t>(frame) * JointCount(),
                                 JointCount());
  }
  const ClipData& Data() const { return data_; }

  // Frames [first, first + count) as a new clip. Requires a valid range.
  Clip Slice(int first, int count) const;
  // The same motion on another skeleton of the same topology (its offsets
  // are used). Throws Error when the joint count differs.
  Clip WithSkeleton(const Skeleton& skeleton) const;

 private:
  explicit Clip(ClipData data) : data_(std::move(data)) {}
  ClipData data_;
};

}  // namespace ainb::motion

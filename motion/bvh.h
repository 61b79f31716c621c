// BVH import (to a RawClip on the file's own skeleton) and export.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "motion/clip.h"

namespace ainb::motion {

enum class Channel : uint8_t { kXpos, kYpos, kZpos, kXrot, kYrot, kZrot };

// One joint as the file declares it. Offsets are in file units.
struct RawJoint {
  std::string name;
  int parent = -1;                 // index into RawClip::joints, -1 for the root
  glm::vec3 offset{0.0f};          // OFFSET, file units
  std::vector<Channel> channels;   // 3 or 6, in file order
  bool has_end_site = false;
  glm::vec3 end_site_offset{0.0f}; // End Site OFFSET, file units
  int first_channel = 0;           // index of this joint's first value in a frame
};

// A clip exactly as imported: the source skeleton, per-frame channel values,
// and the scale that turns file units into metres. Validated by the importer
// (finite values, consistent counts), immutable afterwards by convention.
struct RawClip {
  std::string source;              // file name, for messages
  std::vector<RawJoint> joints;    // topological order (parents first)
  float fps = 30.0f;
  int frame_count = 0;
  int channels_per_frame = 0;
  std::vector<float> values;       // frame_count * channels_per_frame
  float unit_scale_m = 1.0f;       // metres per file unit
  // Up axis of the file: 1 = Y (BVH), 2 = Z (AMASS).
  int up_axis = 1;

  int Find(const std::string& name) const;
  // Channel value of a joint in a frame; 0 when the joint lacks it.
  float Value(int frame, int joint, Channel channel) const;
  // Local translation (file units, replacing OFFSET when position channels
  // exist) and local rotation of a joint in a frame; frame = -1 is the rest
  // pose (offsets, identity rotations).
  glm::vec3 LocalTranslation(int frame, int joint) const;
  glm::quat LocalRotation(int frame, int joint) const;
  // World positions (metres, Y up) and rotations of all joints in a frame
  // (-1: rest pose). Outputs are resized to joints.size().
  void GlobalPose(int frame, std::vector<glm::vec3>& positions_m, std::vector<glm::quat>& rotations) const;
};

// Import options.
struct BvhImportOptions {
  // Metres per file unit; <= 0 means guess from the skeleton's size
  // (millimetres, centimetres, inches or metres).
  float unit_scale_m = 0.0f;
};

// The length units a BVH may be in, by name: "m", "cm", "mm", "in" -> metres
// per unit; "auto" -> 0 (guess). Throws Error naming the valid names.
float BvhUnitScaleM(const std::string& name);
// "auto, m, cm, mm, in": the names BvhUnitScaleM accepts.
const std::vector<std::string>& BvhUnitNames();

// Parses BVH text. Accepts any channel order, 3 or 6 channels per joint, End
// Site, CRLF, tabs and scientific notation. Throws Error("SOURCE: ...") for
// malformed input; never allocates more than the text can hold.
RawClip ParseBvh(std::string_view text, const std::string& source, const BvhImportOptions& options = {});
// Reads and parses a file (throws Error naming the path).
RawClip ReadBvhFile(const std::string& path, const BvhImportOptions& options = {});

// Writes a clip as BVH text: root with 6 channels, others with 3 (Euler
// order ZXY), offsets in centimetres, leaf joints with an End Site.
std::string WriteBvh(const Clip& clip);
// Writes to path atomically (temp file + rename); throws Error on failure.
void WriteBvhFile(const Clip& clip, const std::string& path);

// Converts a RawClip to a Clip on its own skeleton (metres, Y up). Joints'
// translation channels other than the root's are taken from frame 0 as rest
// offsets (Clip has no per-joint translation).
Clip RawToClip(const RawClip& raw);

}  // namespace ainb::motion

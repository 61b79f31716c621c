// One entry point for reading any supported clip file onto the canonical
// skeleton: BVH (retargeted), AMASS .npz, and the tool's own glTF exports
// (first animation).
#pragma once

#include <string>

#include "motion/clip.h"

namespace ainb::motion {

struct ImportOptions {
  std::string joint_map_path;  // JSON joint map for unknown BVH skeletons ("" = built-in tables / guessing)
  float unit_scale_m = 0.0f;   // BVH metres per unit; <= 0 guesses
  float target_fps = 0.0f;     // resample to this rate; <= 0 keeps the file's
  // BVH: read the clip even when retargeting misses the file's own joints
  // by more than kMaxRetargetMeanErrorM (a wrong skeleton or joint map).
  bool accept_retarget_error = false;
};

// The mean distance (metres, over the mapped joints and all frames) between
// a BVH's joints and the retargeted clip's above which ImportClip refuses the
// file: well-formed mocap retargets within millimetres; a skeleton with
// duplicate names, shifted values, degenerate offsets or a joint map onto one
// bone misses by 30 cm to metres.
inline constexpr float kMaxRetargetMeanErrorM = 0.10f;

struct ImportedClip {
  Clip clip;                   // canonical skeleton
  std::string format;          // "bvh" or "amass-npz"
  std::string mapping;         // joint map name ("smpl" for AMASS)
  float source_fps = 0.0f;
  float retarget_mean_error_m = 0.0f;  // BVH only
};

// Reads path by its extension (.bvh, .npz). Throws Error naming the file,
// also when a BVH's retarget error exceeds kMaxRetargetMeanErrorM (or is not
// finite) unless options.accept_retarget_error.
ImportedClip ImportClip(const std::string& path, const ImportOptions& options = {});

}  // namespace ainb::motion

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
};

struct ImportedClip {
  Clip clip;                   // canonical skeleton
  std::string format;          // "bvh" or "amass-npz"
  std::string mapping;         // joint map name ("smpl" for AMASS)
  float source_fps = 0.0f;
  float retarget_mean_error_m = 0.0f;  // BVH only
};

// Reads path by its extension (.bvh, .npz). Throws Error naming the file.
ImportedClip ImportClip(const std::string& path, const ImportOptions& options = {});

}  // namespace ainb::motion

// Reading the tool's own glTF exports (and any glTF whose node names are
// the canonical joint names) back into clips.
#pragma once

#include <string>
#include <vector>

#include "motion/clip.h"
#include "motion/gltf_export.h"

namespace ainb::motion {

struct ImportedAnimation {
  std::string name;
  Clip clip;
  std::vector<GltfAnimation::Segment> segments;  // from the animation's extras
};

// Reads .glb/.gltf; every animation becomes a clip sampled at its keyframe
// times (the extras' fps, else 30). Throws Error naming the file when it is
// not a glTF, lacks the canonical joints, or has no animation.
std::vector<ImportedAnimation> ReadGltfAnimations(const std::string& path);
// The same from the file's bytes (`path` names it in errors). External
// buffers are not resolved (only the tool's self-contained files are read).
std::vector<ImportedAnimation> ParseGltfAnimations(const std::string& bytes, const std::string& path);

}  // namespace ainb::motion

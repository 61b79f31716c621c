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
// times (the extras' fps, else 30). A .gltf's external buffers (uri
// "name.bin") are read relative to the file's folder, whatever the working
// folder; each must be a regular file of at most 1 GiB. Throws Error naming
// the file when it is not a glTF, lacks the canonical joints, has no
// animation or names a buffer that cannot be read.
std::vector<ImportedAnimation> ReadGltfAnimations(const std::string& path);
// The same from the file's bytes: `path` names it in errors, and its folder
// is where external buffers are looked for.
std::vector<ImportedAnimation> ParseGltfAnimations(const std::string& bytes, const std::string& path);

}  // namespace ainb::motion

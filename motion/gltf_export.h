// glTF 2.0 binary (.glb) export of clips on one skeleton: the skeleton as a
// node hierarchy and one animation per clip.
#pragma once

#include <string>
#include <vector>

#include "motion/clip.h"

namespace ainb::motion {

// One animation to write. All clips must share the skeleton topology of the
// first (offsets are taken from the first clip).
struct GltfAnimation {
  std::string name;  // e.g. "sample_0"
  const Clip* clip = nullptr;
  // Frame ranges to record in the animation's extras as
  // {"segments": [{"name":..., "first":..., "count":...}, ...]}.
  struct Segment {
    std::string name;
    int first = 0;
    int count = 0;
  };
  std::vector<Segment> segments;
};

// Serialises to .glb bytes: nodes named after joints (Y up, metres), each
// animation sampled at its clip's fps with LINEAR interpolation
// (translation of the root, rotation of every joint). Throws Error when
// there is nothing to write or skeletons differ.
std::string WriteGlb(const std::vector<GltfAnimation>& animations);
// Writes atomically (temp + rename).
void WriteGlbFile(const std::string& path, const std::vector<GltfAnimation>& animations);

}  // namespace ainb::motion

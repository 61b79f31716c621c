// glTF 2.0 binary (.glb) export of clips on one skeleton: the skeleton as a
// node hierarchy and one animation per clip.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "motion/clip.h"
#include "motion/segment.h"

namespace ainb::motion {

// One animation to write. All clips must share the skeleton topology of the
// first (offsets are taken from the first clip).
struct GltfAnimation {
  std::string name;  // e.g. "sample_0"
  const Clip* clip = nullptr;
  // Frame ranges to record in the animation's extras as
  // {"segments": [{"name": SegmentName(kind), "first":..., "count":...}, ...]}.
  using Segment = motion::Segment;
  std::vector<Segment> segments;
};

// A body mesh bound to a skeleton (linear blend skinning, <= 4 influences),
// in its rest pose: every joint frame is the identity rotation at the
// joint's rest position (the sum of rest offsets, root included).
struct GltfSkinnedMesh {
  Skeleton skeleton;                        // bind skeleton; same joint names/parents as the clips
  std::vector<glm::vec3> positions_m;       // per vertex, rest pose
  std::vector<glm::vec3> normals;           // per vertex, unit
  std::vector<uint32_t> indices;            // 3 per triangle, counter-clockwise from outside
  std::vector<std::array<uint8_t, 4>> joints;  // per vertex joint indices
  std::vector<std::array<float, 4>> weights;   // per vertex, sum to 1
};

struct GltfExportOptions {
  // Not owned; may be null (skeleton and animations only). With a mesh, the
  // joint nodes take the mesh skeleton's offsets so the body fits them.
  const GltfSkinnedMesh* mesh = nullptr;
};

// Serialises to .glb bytes: nodes named after joints (Y up, metres), each
// animation sampled at its clip's fps with LINEAR interpolation
// (translation of the root, rotation of every joint), and with a mesh a
// skinned "body" node beside the skeleton. Throws Error when there is
// nothing to write, skeletons differ or the mesh is inconsistent.
std::string WriteGlb(const std::vector<GltfAnimation>& animations, const GltfExportOptions& options = {});
// Writes atomically (temp + rename).
void WriteGlbFile(const std::string& path, const std::vector<GltfAnimation>& animations,
                  const GltfExportOptions& options = {});

}  // namespace ainb::motion

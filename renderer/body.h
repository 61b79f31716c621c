// Body meshes on the canonical skeleton and linear blend skinning. Plain
// CPU code (no GL): the built-in procedural body, the SMPL model loaded from
// a user-provided .npz, and the skinning job both use.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "motion/gltf_export.h"
#include "motion/skeleton.h"
#include "motion/span.h"

namespace ainb::renderer {

constexpr int kMaxInfluences = 4;

// A skinned triangle mesh in the rest pose of `skeleton` (metres).
struct BodyMesh {
  motion::Skeleton skeleton;                 // rest pose the mesh is bound to
  std::vector<glm::vec3> rest_positions_m;   // per vertex
  std::vector<glm::vec3> rest_normals;       // per vertex, unit
  std::vector<uint32_t> indices;             // 3 per triangle, counter-clockwise seen from outside
  std::vector<std::array<uint8_t, kMaxInfluences>> joints;  // per vertex joint indices
  std::vector<std::array<float, kMaxInfluences>> weights;   // per vertex, sum to 1
  // Identifies this topology for GPU caching: unique per generated mesh
  // (NewTopologyId), 0 = unknown (the renderer then uploads indices on every
  // draw). Whoever changes `indices` after generation must reset it to 0.
  uint64_t topology_id = 0;
  int TriangleCount() const { return static_cast<int>(indices.size() / 3); }
  // Empty when consistent, else the first problem.
  std::string Validate() const;
};

// A process-wide unique, non-zero topology id. Thread-safe.
uint64_t NewTopologyId();

// The mesh as the glTF exporter takes it (same rest pose and weights).
motion::GltfSkinnedMesh ToGltfMesh(const BodyMesh& mesh);

// Resolution of the built-in body: grid cell size of the implicit surface.
struct BuiltinBodyParams {
  float cell_m = 0.014f;  // ~23k triangles for the canonical skeleton
};
// The most grid cells MakeBuiltinBody samples (~350k for a proportioned
// body; 4M = 32 MB of field values): beyond it the cell grows.
inline constexpr double kMaxBodyGridCells = 4.0e6;

// The built-in body: a smooth closed surface (smooth union of tapered
// capsules and ellipsoids along the rest skeleton, polygonised with surface
// nets), with normals from the field's gradient and skinning weights from
// distances to the bones (at most 4 influences, smoothly falling off).
// Throws motion::Error for a skeleton without height or a non-finite pose.
BodyMesh MakeBuiltinBody(const motion::Skeleton& skeleton, const BuiltinBodyParams& params = {});

// The skeleton the built-in body is made on for a clip's skeleton: the same
// bone lengths, with hips and shoulders at least as wide as the canonical
// skeleton's (scaled to the leg length), since some mocap skeletons put
// those joints so close to the midline that the legs would fuse.
motion::Skeleton BodySkeletonFor(const motion::Skeleton& clip_skeleton);

// Rest-pose global joint positions of a skeleton (identity rotations).
std::vector<glm::vec3> RestJointPositions(const motion::Skeleton& skeleton);

// Linear blend skinning of one pose. Allocates nothing.
struct SkinningJob {
  const BodyMesh* mesh = nullptr;
  // Per joint: global rotation and position of the posed skeleton, and the
  // rest-pose global position (joint frames are identity in the rest pose).
  motion::Span<const glm::quat> joint_rotations;
  motion::Span<const glm::vec3> joint_positions_m;
  motion::Span<const glm::vec3> rest_joint_positions_m;
  // Optional per-vertex offsets added before skinning (SMPL blend shapes);
  // empty = none.
  motion::Span<const glm::vec3> rest_offsets_m;
  motion::Span<glm::vec3> out_positions_m;  // per vertex
  motion::Span<glm::vec3> out_normals;      // per vertex (may be empty)

  bool Validate() const;
  bool Run() const;
};

// The SMPL body model (arrays of the official model, converted to .npz by
// scripts/smpl_pkl_to_npz.py). Shape and pose blend shapes, joint regressor.
struct SmplModel {
  int vertex_count = 0;
  int shape_count = 0;                      // betas used
  std::vector<glm::vec3> v_template;        // V
  std::vector<float> shapedirs;             // V*3*shape_count, [v][xyz][k]
  std::vector<float> posedirs;              // V*3*207, [v][xyz][k]
  std::vector<float> j_regressor;           // 24*V, row-major
  std::vector<float> weights;               // V*24
  std::vector<uint32_t> faces;              // F*3
  std::vector<int> parents;                 // 24 (kintree_table row 0)

  // Reads the .npz; throws motion::Error naming the file and the array at
  // fault (missing, wrong shape, non-finite, bad kintree).
  static SmplModel Load(const std::string& path);
  // Shaped rest mesh for betas (size <= shape_count; missing = 0): a
  // BodyMesh on the canonical topology with the regressed joints as rest
  // offsets and the 4 largest skinning weights.
  BodyMesh ShapedMesh(const std::vector<float>& betas) const;
  // Pose-corrective offsets (posedirs) for local joint rotations of one
  // frame (24), added to the shaped rest mesh before skinning.
  void PoseOffsets(motion::Span<const glm::quat> local_rotations, std::vector<glm::vec3>& out) const;
};

}  // namespace ainb::renderer

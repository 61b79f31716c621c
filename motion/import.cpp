#include "motion/import.h"

#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/gltf_import.h"
#include "motion/kinematics.h"
#include "motion/npz.h"
#include "motion/retarget.h"

namespace ainb::motion {

namespace {
// Resampling errors (an absurd frame rate) name the file.
Clip ResampleOf(const Clip& c, float fps, const std::string& path) {
  try {
    return Resample(c, fps);
  } catch (const Error& e) {
    throw FileError(path, e.what());
  }
}
}  // namespace

ImportedClip ImportClip(const std::string& path, const ImportOptions& options) {
  const std::string ext = FileExtension(path);
  if (ext == ".bvh") {
    BvhImportOptions bo;
    bo.unit_scale_m = options.unit_scale_m;
    const RawClip raw = ReadBvhFile(path, bo);
    JointMap user;
    if (!options.joint_map_path.empty()) user = ReadJointMapFile(options.joint_map_path);
    const JointMap map = ResolveJointMap(raw, options.joint_map_path.empty() ? nullptr : &user);
    RetargetResult r = Retarget(raw, map);
    Clip c = options.target_fps > 0.0f ? ResampleOf(r.clip, options.target_fps, path) : r.clip;
    return ImportedClip{std::move(c), "bvh", map.name, raw.fps, r.mean_position_error_m};
  }
  if (ext == ".npz") {
    Clip c = ReadAmassNpz(path);
    const float fps = c.Fps();
    if (options.target_fps > 0.0f) c = ResampleOf(c, options.target_fps, path);
    return ImportedClip{std::move(c), "amass-npz", "smpl", fps, 0.0f};
  }
  if (ext == ".glb" || ext == ".gltf") {
    auto anims = ReadGltfAnimations(path);
    Clip c = std::move(anims.front().clip);
    const float fps = c.Fps();
    if (options.target_fps > 0.0f) c = ResampleOf(c, options.target_fps, path);
    return ImportedClip{std::move(c), "gltf", "smpl", fps, 0.0f};
  }
  throw FileError(path, "unsupported file type '" + ext + "' (supported: .bvh, .npz, .glb, .gltf)");
}

}  // namespace ainb::motion

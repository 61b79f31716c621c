#include "motion/import.h"

#include <cstdio>

#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/file_util.h"
#if !defined(AINB_TRAINING_ONLY)
#include "motion/gltf_import.h"
#include "motion/npz.h"
#endif
#include "motion/kinematics.h"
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
    if (!options.accept_retarget_error && !(r.mean_position_error_m <= kMaxRetargetMeanErrorM)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "%.1f cm", 100.0 * r.mean_position_error_m);
      throw FileError(path, std::string("retargeting misses the file's joints by ") + buf +
                                " on average (mapped joints; limit " + std::to_string(static_cast<int>(100 * kMaxRetargetMeanErrorM)) +
                                " cm): the skeleton or its joint map looks wrong (--accept-retarget-error reads it anyway)");
    }
    Clip c = options.target_fps > 0.0f ? ResampleOf(r.clip, options.target_fps, path) : r.clip;
    return ImportedClip{std::move(c), "bvh", map.name, raw.fps, r.mean_position_error_m};
  }
#if defined(AINB_TRAINING_ONLY)
  if (ext == ".npz" || ext == ".glb" || ext == ".gltf")
    throw FileError(path, "this training-only ainb reads BVH clips only (the full build reads .npz, .glb and .gltf)");
  throw FileError(path, "unsupported file type '" + ext + "' (supported: .bvh)");
#else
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
#endif
}

}  // namespace ainb::motion

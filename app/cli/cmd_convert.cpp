// `ainb convert IN OUT`: between BVH, AMASS-style .npz and glTF binary.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "app/cli/commands.h"
#include "motion/bvh.h"
#include "motion/contacts.h"
#include "motion/error.h"
#include "motion/file_util.h"
#include "motion/foot_lock.h"
#include "motion/gltf_export.h"
#include "motion/kinematics.h"
#include "motion/npz.h"
#include "motion/rotation.h"

namespace ainb::cli {
namespace {

struct ConvertArgs {
  std::string in, out;
  ClipReadArgs read;
  float fps = 0.0f;
  bool foot_lock = false;
  bool heel_pivot = false;  // motion::FootLockParams::heel_pivot
};

// SMPL-style .npz: poses N x 72 axis-angle (Z-up world as AMASS), trans N x 3,
// mocap_framerate; readable by motion::ReadAmassNpz.
void WriteSmplNpz(const motion::Clip& c, const std::string& path) {
  const glm::quat y_to_z = glm::angleAxis(1.57079632679f, glm::vec3(1, 0, 0));
  motion::NpyArray poses, trans, fps;
  poses.shape = {c.FrameCount(), 72};
  trans.shape = {c.FrameCount(), 3};
  fps.shape = {};
  fps.data = {c.Fps()};
  for (int f = 0; f < c.FrameCount(); ++f) {
    const glm::vec3 t = y_to_z * c.RootTranslation(f);
    trans.data.insert(trans.data.end(), {t.x, t.y, t.z});
    for (int j = 0; j < motion::kCanonicalJointCount; ++j) {
      glm::quat q = c.Rotation(f, j);
      if (j == 0) q = y_to_z * q;
      const glm::vec3 aa = motion::AxisAngleFromQuat(q);
      poses.data.insert(poses.data.end(), {aa.x, aa.y, aa.z});
    }
  }
  motion::WriteNpz(path, {{"poses", poses}, {"trans", trans}, {"mocap_framerate", fps}});
}

void RunConvert(const ConvertArgs& a) {
  const std::string ext = motion::FileExtension(a.out);
  if (ext != ".bvh" && ext != ".glb" && ext != ".npz")
    throw motion::FileError(a.out, "unsupported output type '" + ext + "' (use .bvh, .glb or .npz)");
  RefuseOverwritingInput(a.out, a.in);
  motion::ImportedClip in = LoadClipArg(a.in, a.read, false);
  motion::Clip clip = a.fps > 0.0f ? motion::Resample(in.clip, a.fps) : in.clip;
  if (a.foot_lock) {
    const float before = motion::AnalyzeContacts(clip).stats.mean_sliding_cm_s;
    motion::FootLockParams params;
    params.heel_pivot = a.heel_pivot;
    motion::FootLockResult r = motion::LockFeet(clip, 0, {}, params);
    clip = std::move(r.clip);
    std::printf("foot lock: sliding in contact %.1f -> %.1f cm/s, %d frame(s) out of the legs' reach\n", before,
                motion::AnalyzeContacts(clip).stats.mean_sliding_cm_s, r.unreachable_frames);
  }
  if (ext == ".bvh") motion::WriteBvhFile(clip, a.out);
  else if (ext == ".glb") motion::WriteGlbFile(a.out, {motion::GltfAnimation{"clip", &clip, {}}});
  else WriteSmplNpz(clip, a.out);
  std::printf("wrote %s (%d frames at %.3g fps, canonical skeleton)\n", a.out.c_str(), clip.FrameCount(), clip.Fps());
}

}  // namespace

void AddConvertCommand(CLI::App& app) {
  auto args = std::make_shared<ConvertArgs>();
  CLI::App* cmd = app.add_subcommand(
      "convert", "Convert a clip (BVH, AMASS .npz or 'builtin') to .bvh, .glb or SMPL-style .npz on the canonical "
                 "24-joint skeleton; the output is written atomically");
  cmd->add_option("IN", args->in, "Input clip")->required();
  cmd->add_option("OUT", args->out, "Output file (.bvh, .glb, .npz)")->required();
  AddClipReadOptions(cmd, &args->read);
  cmd->add_option("--fps", args->fps, "Resample to this frame rate (default: keep)")->check(CLI::PositiveNumber);
  CLI::Option* lock = cmd->add_flag("--foot-lock", args->foot_lock,
                                    "Hold planted feet where they landed (leg IK; contacts by the height/speed rule), root kept");
  cmd->add_flag("--heel-pivot", args->heel_pivot,
                "With --foot-lock: hold a heel by the floor point below its ankle, the ankle rolling about it as the foot "
                "comes down (changes motion capture less; generated feet slide a little more)")
      ->needs(lock);
  cmd->callback([args] { RunConvert(*args); });
}

}  // namespace ainb::cli

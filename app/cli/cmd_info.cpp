// `ainb info CLIP`: what a clip holds and how its feet behave.
#include <cmath>
#include <cstdio>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "motion/file_util.h"
#include "motion/contact_heights.h"
#include "motion/contacts.h"
#include "motion/kinematics.h"

namespace ainb::cli {
namespace {

struct InfoArgs {
  std::vector<std::string> clips;
  ClipReadArgs read;
  bool json = false;
};

// Describes one clip: JSON object, or text on stdout when !json.
nlohmann::ordered_json Describe(const std::string& path, const InfoArgs& a) {
  const motion::ImportedClip in = LoadClipArg(path, a.read, false);
  const motion::Clip& c = in.clip;
  // Contacts at this clip's own planted-foot heights (the defaults on the
  // shared mocap and anything like it: motion/contact_heights.h).
  const motion::ContactParams params = motion::ContactParamsForClip(c);
  const motion::ContactParams defaults;
  const bool moved = params.toe_height_threshold_m != defaults.toe_height_threshold_m ||
                     params.ankle_height_threshold_m != defaults.ankle_height_threshold_m;
  const motion::ContactAnalysis ca = motion::AnalyzeContacts(c, params);
  const float turn_deg = motion::TotalHeadingChangeRad(c) * 57.2957795f;
  nlohmann::ordered_json j;
  j["file"] = path;
  j["format"] = in.format;
  j["frames"] = c.FrameCount();
  j["fps"] = c.Fps();
  j["duration_s"] = c.DurationS();
  j["joint_mapping"] = in.mapping;
  j["retarget_mean_error_cm"] = in.retarget_mean_error_m * 100.0f;
  j["heading_change_deg"] = turn_deg;
  j["mean_root_speed_m_s"] = motion::MeanRootSpeedMS(c);
  j["contact_frames"] = {{"left", ca.stats.contact_frames_left}, {"right", ca.stats.contact_frames_right}};
  j["mean_sliding_cm_s"] = ca.stats.mean_sliding_cm_s;
  j["skating_ratio"] = ca.stats.skating_ratio;
  j["contact_heights_m"] = {{"toe", params.toe_height_threshold_m}, {"ankle", params.ankle_height_threshold_m},
                            {"skate", params.skate_height_threshold_m}, {"from_clip", moved}};
  if (a.json) return j;
  std::printf("file                %s\n", path.c_str());
  std::printf("format              %s (joint map: %s)\n", in.format.c_str(), in.mapping.c_str());
  std::printf("frames              %d at %.3g fps (%.2f s)\n", c.FrameCount(), c.Fps(), c.DurationS());
  if (in.format == "bvh") std::printf("retarget error      %.3f cm mean over mapped joints\n", in.retarget_mean_error_m * 100.0f);
  std::printf("heading change      %.1f deg (+ = left)\n", turn_deg);
  std::printf("mean root speed     %.2f m/s (horizontal)\n", motion::MeanRootSpeedMS(c));
  std::printf("foot contact        left %d frames, right %d frames\n", ca.stats.contact_frames_left,
              ca.stats.contact_frames_right);
  std::printf("sliding in contact  %.2f cm/s mean\n", ca.stats.mean_sliding_cm_s);
  std::printf("skating ratio       %.3f (GMD: toe < %.1f cm in both frames, > 0.5 m/s)\n", ca.stats.skating_ratio,
              100.0f * params.skate_height_threshold_m);
  if (moved)
    std::printf("contact heights     toe %.1f cm, ankle %.1f cm (this clip's planted feet stand apart from the shared "
                "mocap's, whose are %.0f / %.0f cm)\n",
                100.0f * params.toe_height_threshold_m, 100.0f * params.ankle_height_threshold_m,
                100.0f * defaults.toe_height_threshold_m, 100.0f * defaults.ankle_height_threshold_m);
  return j;
}

void RunInfo(const InfoArgs& a) {
  nlohmann::ordered_json all = nlohmann::ordered_json::array();
  for (size_t i = 0; i < a.clips.size(); ++i) {
    if (!a.json && i) std::printf("\n");
    all.push_back(Describe(a.clips[i], a));
  }
  if (a.json) std::printf("%s\n", motion::JsonText(a.clips.size() == 1 ? all[0] : all).c_str());
}

}  // namespace

void AddInfoCommand(CLI::App& app) {
  auto args = std::make_shared<InfoArgs>();
  CLI::App* cmd = app.add_subcommand("info", "Print frames, fps, duration, joint mapping, heading change, root speed, "
                                             "foot contacts and sliding of a clip");
  cmd->add_option("CLIP", args->clips, "BVH or AMASS .npz file(s), or 'builtin'; several give a JSON array")->required();
  AddClipReadOptions(cmd, &args->read);
  cmd->add_flag("--json", args->json, "Print one JSON object instead of text");
  cmd->callback([args] { RunInfo(*args); });
}

}  // namespace ainb::cli

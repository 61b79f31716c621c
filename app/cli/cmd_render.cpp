// `ainb render`: images of clips and predictions, offscreen (no display).
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/cli/commands.h"
#include "motion/error.h"
#include "motion/contact_heights.h"
#include "motion/file_util.h"
#include "motion/gltf_import.h"
#include "renderer/render_job.h"
#include "renderer/surface.h"

namespace ainb::cli {
namespace {

struct RenderArgs {
  std::string clip, prediction, out, out_dir, frames, overlays = "contacts,slide", smpl;
  ClipReadArgs read;
  int frame = -1;
  int filmstrip = 0;
  int width = 1280, height = 720;
  int msaa = 4;
  bool no_legend = false;
};

void RunRender(const RenderArgs& a) {
  if (a.clip.empty() == a.prediction.empty()) throw motion::Error("render: give exactly one of --clip or --prediction");
  const int modes = (a.frame >= 0) + (a.filmstrip > 0) + (!a.frames.empty());
  if (modes > 1) throw motion::Error("render: --frame, --filmstrip and --frames are exclusive");
  if (!a.frames.empty() && a.out_dir.empty()) throw motion::Error("render: --frames needs --out-dir");
  if (a.frames.empty() && a.out.empty()) throw motion::Error("render: --out OUT.png is required");
  if (!a.out.empty() && motion::FileExtension(a.out) != ".png") throw motion::FileError(a.out, "output must be a .png");
  std::string smpl = a.smpl;
  if (smpl.empty())
    if (const char* e = std::getenv("AINB_SMPL_MODEL"); e && *e) smpl = e;

  // Clips to draw: one clip, or every sample of a prediction side by side.
  std::vector<motion::Clip> clips;
  std::vector<std::vector<renderer::ClipSegment>> segments;
  if (!a.clip.empty()) {
    clips.push_back(LoadClipArg(a.clip, a.read, true).clip);
    segments.emplace_back();
  } else {
    std::string glb = a.prediction;
    if (motion::FileExtension(glb) == ".json") {
      // A report from `ainb predict --json`: it names its .glb.
      try {
        const auto j = nlohmann::json::parse(motion::ReadFileBytes(glb));
        glb = j.at("glb").get<std::string>();
      } catch (const nlohmann::json::exception& e) {
        throw motion::FileError(a.prediction, std::string("not a prediction report with a \"glb\" entry (") + e.what() + ")");
      }
    }
    if (motion::FileExtension(glb) != ".glb" && motion::FileExtension(glb) != ".gltf")
      throw motion::FileError(a.prediction, "--prediction takes the .glb or the .json report that `ainb predict` writes");
    for (auto& anim : motion::ReadGltfAnimations(glb)) {
      clips.push_back(std::move(anim.clip));
      segments.push_back(std::move(anim.segments));
    }
  }
  renderer::RenderRequest req;
  req.width = a.width;
  req.height = a.height;
  req.overlays = renderer::ParseOverlays(a.overlays);
  req.filmstrip_every = a.filmstrip;
  req.legend = !a.no_legend;
  for (size_t i = 0; i < clips.size(); ++i) {
    req.clips.push_back({&clips[i], segments[i], glm::vec3(1.2f * static_cast<float>(i), 0.0f, 0.0f), 1.0f, {}});
    // A recorded clip's contacts at its own feet's heights; predictions keep the defaults.
    if (!a.clip.empty()) req.clips.back().contact_params = motion::ContactParamsForClip(clips[i]);
  }
  const int frame_count = clips[0].FrameCount();

  renderer::OffscreenRenderer r(a.width, a.height, smpl, a.msaa);
  if (!a.frames.empty()) {
    int first = 0, last = frame_count - 1;
    char end = 0;  // anything after B (as in "3:4x") is refused, not ignored
    if (std::sscanf(a.frames.c_str(), "%d:%d%c", &first, &last, &end) != 2 || first < 0 || last < first)
      throw motion::Error("render: --frames wants A:B with 0 <= A <= B");
    last = std::min(last, frame_count - 1);
    std::error_code ec;
    if (!std::filesystem::is_directory(a.out_dir, ec)) throw motion::FileError(a.out_dir, "output folder does not exist");
    for (int f = first; f <= last; ++f) {
      req.frame = f;
      char name[32];
      std::snprintf(name, sizeof name, "/frame_%05d.png", f);
      renderer::WritePng(a.out_dir + name, a.width, a.height, r.Render(req));
    }
    std::printf("wrote %d frames to %s\n", last - first + 1, a.out_dir.c_str());
    return;
  }
  req.frame = a.frame >= 0 ? std::min(a.frame, frame_count - 1) : frame_count / 2;
  renderer::WritePng(a.out, a.width, a.height, r.Render(req));
  std::printf("wrote %s\n", a.out.c_str());
}

}  // namespace

void AddRenderCommand(CLI::App& app) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Render a clip or a prediction offscreen to PNG (no display needed)");
  cmd->add_option("--clip", a->clip, "Clip to render (BVH, AMASS .npz, .glb, or 'builtin')");
  cmd->add_option("--prediction", a->prediction, "Prediction .glb (or its .json report) written by `ainb predict`: all samples side by side");
  cmd->add_option("--frame", a->frame, "Frame to render (default: the middle)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--filmstrip", a->filmstrip, "Draw every K-th pose along the path in one image")->check(CLI::PositiveNumber);
  cmd->add_option("--frames", a->frames, "Render frames A:B, one PNG each, into --out-dir");
  cmd->add_option("--out-dir", a->out_dir, "Folder for --frames");
  cmd->add_option("--overlays", a->overlays,
                  "Comma list: contacts, slide, trajectory, skeleton, ghosts, all, none (default contacts,slide)");
  cmd->add_option("--width", a->width, "Image width")->check(CLI::Range(64, 8192));
  cmd->add_option("--height", a->height, "Image height")->check(CLI::Range(64, 8192));
  cmd->add_option("--smpl", a->smpl, "SMPL model .npz (scripts/smpl_pkl_to_npz.py); default $AINB_SMPL_MODEL, else the built-in body");
  AddClipReadOptions(cmd, &a->read);
  cmd->add_option("--msaa", a->msaa, "Multisample anti-aliasing samples (0 = off)")->check(CLI::Range(0, 16));
  cmd->add_flag("--no-legend", a->no_legend, "No legend, colour bar or captions");
  cmd->add_option("--out", a->out, "Output PNG (written atomically)");
  cmd->callback([a] { RunRender(*a); });
}

}  // namespace ainb::cli

// `ainb`: the command-line face of AinB Studio.
#include <cstdio>
#include <exception>
#include <filesystem>

#include <CLI/CLI.hpp>

#include "app/cli/commands.h"
#include "motion/builtin_clip.h"
#include "motion/bvh.h"
#include "motion/temp_cleanup.h"
#include "motion/error.h"

namespace ainb::cli {

void AddClipReadOptions(CLI::App* cmd, ClipReadArgs* args) {
  cmd->add_option("--joint-map", args->joint_map, "JSON joint map from canonical joint names to the file's (unknown skeletons)");
  cmd->add_option("--unit", args->unit, "Length unit of a BVH file (auto guesses from the skeleton's size)")
      ->check(CLI::IsMember(motion::BvhUnitNames()));
  cmd->add_flag("--accept-retarget-error", args->accept_retarget_error,
                "Read a BVH even when retargeting misses its joints by more than " +
                    std::to_string(static_cast<int>(100 * motion::kMaxRetargetMeanErrorM)) +
                    " cm on average (a wrong skeleton or joint map)");
}

void RefuseOverwritingInput(const std::string& out, const std::string& in) {
  std::error_code ec;
  if (!out.empty() && in != "builtin" && in != "builtin:walk" && std::filesystem::equivalent(out, in, ec))
    throw motion::FileError(out, "is the input clip: refusing to overwrite it");
}

motion::ImportedClip LoadClipArg(const std::string& arg, const ClipReadArgs& read, bool resample_to_30) {
  if (arg == "builtin" || arg == "builtin:walk") {
    motion::Clip c = motion::MakeBuiltinWalk();
    const float fps = c.Fps();
    return motion::ImportedClip{std::move(c), "builtin", "canonical", fps, 0.0f};
  }
  motion::ImportOptions o;
  o.joint_map_path = read.joint_map;
  o.unit_scale_m = motion::BvhUnitScaleM(read.unit);
  o.accept_retarget_error = read.accept_retarget_error;
  o.target_fps = resample_to_30 ? 30.0f : 0.0f;
  return motion::ImportClip(arg, o);
}

}  // namespace ainb::cli

int main(int argc, char** argv) {
  ainb::motion::RemoveTempFilesOnSignals();  // no OUT.tmp-* left by Ctrl+C or kill
  CLI::App app{"AinB Studio CLI: action-driven human motion prediction tools.\n"
               "Clips are BVH (any skeleton the joint maps know, or --joint-map) or AMASS .npz;\n"
               "'builtin' names the built-in walk-with-a-turn history clip."};
  app.name("ainb");  // not argv[0], which is wherever the binary was built
  app.option_defaults()->always_capture_default();  // --help shows every default
  app.require_subcommand(1);
  app.set_version_flag("--version", "ainb 0.1.0");
  ainb::cli::AddInfoCommand(app);
  ainb::cli::AddTrainCommand(app, argc, argv);
#if !defined(AINB_TRAINING_ONLY)  // the training-only build (CMake AINB_TRAINING_ONLY): no renderer, glTF or plots
  ainb::cli::AddConvertCommand(app);
  ainb::cli::AddPredictCommand(app);
  ainb::cli::AddRenderCommand(app);
  ainb::cli::AddEvalCommand(app, argc, argv);
  ainb::cli::AddBenchCommand(app);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "ainb: error: %s\n", ainb::motion::PrintableText(e.what()).c_str());
    return 1;
  }
  return 0;
}
